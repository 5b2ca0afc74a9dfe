// Shear-history tangential laws of the peer codes, on one history ξ (the shear displacement
// ∫ v_t dt of the contact, kept in the current tangent plane):
//   F_t = −k_t·ξ − η_t·v_t,   |F_t| ≤ μ|F_n|; when capped, ξ is reset to −k_t·ξ = F_t + η_t·v_t
//   (Cundall & Strack 1979; Silbert et al., Phys. Rev. E 64 051302 (2001), eq. 4–5).
// shear_history: LAMMPS `pair gran/hooke/history` (k_t constant, η_t = m_eff·γ_t, γ_t = 0 when
//   dampflag = 0): ξ ← ξ + v_t·dt, then ξ ← ξ − (ξ·n)n (its order; the magnitude is not restored).
// mindlin_history: LAMMPS `pair granular ... tangential mindlin` (Mindlin 1949: no-slip
//   stiffness k_t = 8G*·a, a the Hertz contact radius; η_t = ratio·η_n): ξ ← ξ − (ξ·n)n rescaled
//   to the old |ξ| (eq. 17 of Luding, Granul. Matter 10 (2008) 235), then ξ ← ξ + v_t·dt.
// Stored in TangentialHistory: `force` = the spring force −k_t·ξ (N) and, for mindlin, `t_star` =
// the k_t it was made with (N/m), so that ξ = −force/t_star when k_t changes with a.
// v: velocity of i's contact point relative to the other body's (only its in-plane part acts);
// dt = 0 evaluates without advancing the history (LAMMPS's setup force).
#pragma once
#include <cmath>

#include "contact/tangential_walton_braun.hpp"

namespace sievedem {

struct ShearHistoryLaw {
  double kt = 0.0;       // history: k_t (N/m); mindlin: 8G* (Pa), k_t = 8G*·a
  double gamma_t = 0.0;  // history: γ_t (1/s), η_t = m_eff·γ_t; mindlin: η_t/η_n (1)
  double mu = 0.0;       // friction coefficient (LAMMPS xmu)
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

// kt = 8G*·a now (N/m).
SIEVEDEM_INLINE TangentialResult mindlin_history(double kt, double eta_t, double mu_fn, const Vec3& n, const Vec3& v,
                                        double dt, TangentialHistory& h) {
  constexpr double kFrameEpsilon = 1e-10;  // LAMMPS's EPSILON for the frame update
  TangentialResult r;
  const Vec3 vt = v - v.dot(n) * n;
  Vec3 xi = h.t_star > 0.0 ? Vec3(-h.force / h.t_star) : Vec3::Zero();
  if (dt > 0.0) {
    const double rsht = xi.dot(n);
    if (std::abs(rsht) * kt > kFrameEpsilon * mu_fn) {
      const double mag = xi.norm();
      xi -= rsht * n;
      const double projected = xi.norm();
      xi *= projected > 0.0 ? mag / projected : 0.0;
    }
    xi += dt * vt;
  }
  Vec3 spring = -kt * xi;
  detail::cap_shear(mu_fn, eta_t, vt, spring, r);
  h.force = spring;
  h.t_star = kt;
  r.elastic_energy = kt > 0.0 ? 0.5 * spring.squaredNorm() / kt : 0.0;
  return r;
}

}  // namespace sievedem
