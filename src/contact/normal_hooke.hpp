// Linear spring–dashpot normal law, as LAMMPS `pair gran/hooke/history` and `fix wall/gran
// hooke/history` compute it (Cundall & Strack 1979; Silbert et al., Phys. Rev. E 64 051302
// (2001), eq. 3; LAMMPS doc pair_gran):
//   F_n = k_n·δ + m_eff·γ_n·δ̇,   δ̇ = (v_i − v_j)·n (> 0 while the bodies approach)
// m_eff = m_i m_j/(m_i + m_j), or m_i against a wall or bump (infinite mass). γ_n (1/s) is LAMMPS's
// `gamman`. F_n is not clipped: near the end of a contact the dashpot pulls (F_n < 0), as in LAMMPS;
// `limit_damping` clips it at 0 (LAMMPS pair granular's keyword of that name).
// A head-on contact is a damped oscillator: with ω0² = k_n/m_eff and β = γ_n/2 it lasts
//   t_c = π/√(ω0² − β²)  and rebounds with  e = exp(−β·t_c)
// (γ_n = 2β, β = −ln(e)·ω0/√(π² + ln²e) gives a wanted e).
#pragma once
#include <cmath>

#include "contact/contact.hpp"
#include "contact/material.hpp"

namespace sievedem {

struct HookeNormalLaw {
  double kn = 0.0;       // N/m
  double gamma_n = 0.0;  // 1/s
  bool limit_damping = false;
};

// δ: overlap (m, > 0); delta_rate: δ̇ (m/s); m_eff (kg).
SIEVEDEM_INLINE NormalContact hooke_normal(const HookeNormalLaw& law, double delta, double delta_rate, double m_eff) {
  NormalContact r;
  r.damping = m_eff * law.gamma_n;
  r.force = law.kn * delta + r.damping * delta_rate;
  if (law.limit_damping && r.force < 0.0) r.force = 0.0;
  r.elastic_energy = 0.5 * law.kn * delta * delta;
  return r;
}

// Exact head-on duration and restitution of the law above for an effective mass m_eff (from δ = 0
// back to δ = 0, no clipping). t_c is ∞ (HUGE_VAL) and e = 0 when the dashpot is overdamped.
double hooke_contact_time(const HookeNormalLaw& law, double m_eff);
double hooke_restitution(const HookeNormalLaw& law, double m_eff);
// γ_n that gives restitution e for effective mass m_eff (the peer-comparison convention).
double hooke_gamma_n_for_restitution(double kn, double e, double m_eff);

// The registry row (contact/registry.hpp).
// Its dashpot m_eff·γ_n·δ̇ needs v and m_eff.
struct HookeNormal : LawRow<HookeNormalLaw, NormalModel, kNeedsVelocity | kNeedsMass> {
  static constexpr Named<NormalModel> kNames[] = {{"hooke", NormalModel::hooke}};
  static constexpr const char* kDescription = "hooke (linear spring-dashpot, LAMMPS gran/hooke/history)";

  // The means of k_n and γ_n; either material's limit_damping clips the pair.
  static Params mix(const Material& a, const Material& b) {
    return {0.5 * (a.stiffness + b.stiffness), 0.5 * (a.gamma_n + b.gamma_n), a.limit_damping || b.limit_damping};
  }
  static double loading_stiffness(const Params& p) { return p.kn; }
  static constexpr const char* kStiffnessSpring = "normal spring kn";
  static double stiffness_bound(const Params& p) { return p.kn; }
  static double duration(const Params& p, double m_eff) { return hooke_contact_time(p, m_eff); }
  SIEVEDEM_INLINE static NormalContact evaluate(const Params& p, const ContactGeometry& g, ContactHistory&) {
    return hooke_normal(p, g.overlap, g.v.dot(g.n), g.m_eff);
  }
};

}  // namespace sievedem
