// The shear-history tangential law of the peer codes, on one history ξ (the shear displacement
// ∫ v_t dt of the contact, kept in the current tangent plane):
//   F_t = −k_t·ξ − η_t·v_t,   |F_t| ≤ μ|F_n|; when capped, ξ is reset to −k_t·ξ = F_t + η_t·v_t
//   (Cundall & Strack 1979; Silbert et al., Phys. Rev. E 64 051302 (2001), eq. 4–5).
// shear_history: LAMMPS `pair gran/hooke/history` (k_t constant, η_t = m_eff·γ_t, γ_t = 0 when
//   dampflag = 0): ξ ← ξ + v_t·dt, then ξ ← ξ − (ξ·n)n (its order; the magnitude is not restored).
// Stored in TangentialHistory: `force` = the spring force −k_t·ξ (N).
// v: velocity of i's contact point relative to the other body's (only its in-plane part acts);
// dt = 0 evaluates without advancing the history (LAMMPS's setup force).
#pragma once
#include <cmath>
#include <optional>

#include "contact/contact.hpp"
#include "contact/material.hpp"

namespace sievedem {

struct ShearHistoryLaw {
  double kt = 0.0;        // k_t, N/m
  double gamma_t = 0.0;   // γ_t (1/s), η_t = m_eff·γ_t
  double friction = 0.0;  // μ (LAMMPS xmu)
};

namespace detail {
// The Coulomb cap on F_t = F_s − η_t v_t; resets the spring so that it sits on the cone.
SIEVEDEM_INLINE void cap_shear(double mu_fn, double eta_t, const Vec3& vt, Vec3& spring, TangentialResult& r) {
  Vec3 ft = spring - eta_t * vt;
  const double ft2 = ft.squaredNorm();
  if (ft2 > mu_fn * mu_fn) {
    r.sliding = true;
    if (spring.squaredNorm() != 0.0) {
      ft *= mu_fn / std::sqrt(ft2);
      spring = ft + eta_t * vt;
    } else {
      ft.setZero();
    }
  }
  r.force = ft;
}
}  // namespace detail

// kt: k_t (N/m); eta_t: η_t (kg/s); mu_fn: μ|F_n| (N); n: unit normal from i to j.
SIEVEDEM_INLINE TangentialResult shear_history(double kt, double eta_t, double mu_fn, const Vec3& n, const Vec3& v,
                                      double dt, TangentialHistory& h) {
  TangentialResult r;
  const Vec3 vt = v - v.dot(n) * n;
  Vec3 spring = h.force;
  if (dt > 0.0) {
    spring -= (kt * dt) * vt;
    spring -= spring.dot(n) * n;
  }
  detail::cap_shear(mu_fn, eta_t, vt, spring, r);
  h.force = spring;
  r.elastic_energy = kt > 0.0 ? 0.5 * spring.squaredNorm() / kt : 0.0;
  return r;
}

// The registry row (contact/registry.hpp); η_t = m_eff·γ_t.
struct ShearHistoryTangential : LawRow<ShearHistoryLaw, TangentialModel, kNeedsVelocity | kNeedsMass> {
  static constexpr Named<TangentialModel> kNames[] = {{"history", TangentialModel::history}};

  // k_t = ratio·k_n with the means; γ_t = 0 unless both materials damp (LAMMPS: dampflag 0).
  static std::optional<Params> mix(const Material& a, const Material& b) {
    const bool damped = a.tangential_damping && b.tangential_damping;
    const double ratk = 0.5 * (a.tangential_stiffness_ratio + b.tangential_stiffness_ratio);
    if (!(ratk > 0.0)) return std::nullopt;
    const double gamma_t = damped ? 0.5 * (a.gamma_t + b.gamma_t) : 0.0;
    return Params{ratk * (0.5 * (a.stiffness + b.stiffness)), gamma_t, 0.5 * (a.friction + b.friction)};
  }
  static constexpr const char* kStiffnessSpring = "tangential spring kt";
  static double stiffness_bound(const Params& p) { return p.kt; }
  SIEVEDEM_INLINE static TangentialResult evaluate(const Params& p, const NormalContact& nc, const ContactGeometry& g,
                                                   TangentialHistory& h) {
    return shear_history(p.kt, g.m_eff * p.gamma_t, p.friction * std::abs(nc.force), g.n, g.v, g.dt, h);
  }
};

}  // namespace sievedem
