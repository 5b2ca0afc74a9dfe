// Hertz normal law with Tsuji's restitution-based dashpot, as LAMMPS `pair granular ...
// hertz/material E e ν damping tsuji` computes it (Hertz 1882; Tsuji, Tanaka & Ishida, Powder
// Technol. 71 (1992) 239, eq. 10–11; LAMMPS doc pair_granular, "tsuji" damping):
//   a = √(R*·δ)                      contact radius
//   k = (4/3)·E*·a                    LAMMPS's knfac: F_e = k·δ = (4/3)E*√R*·δ^{3/2}
//   η_n = α(e)·√(m_eff·k)            ∝ δ^{1/4}
//   F_n = k·δ + η_n·δ̇
//   α(e) = 1.2728 − 4.2783e + 11.087e² − 22.348e³ + 27.467e⁴ − 18.022e⁵ + 4.8218e⁶
// (LAMMPS's fit to Tsuji's curve; α(1) ≈ 3e-4, not 0). The fit does not give e back for this
// dashpot: a head-on impact rebounds at 0.343, 0.529, 0.699, 0.853, 0.9996 for e = 0.2, 0.4, 0.6,
// 0.8, 1 (LAMMPS and sievedem alike: verification/peers). E* = [(1−ν_i²)/E_i + (1−ν_j²)/E_j]⁻¹,
// R* = R_i R_j/(R_i + R_j), R* = R_i against a plane. With this dashpot the restitution depends on
// e only, not on the impact speed (Tsuji's reason for δ^{1/4}).
// Undamped head-on impact at relative speed v0 (Johnson 1985, §11.4):
//   δ_max = (15 m_eff v0²/(16 E* √R*))^{2/5},  t_c = 2·(δ_max/v0)·∫₀¹(1 − x^{5/2})^{-1/2} dx
//   = 2.9432·δ_max/v0.
#pragma once
#include <cmath>

#include "contact/normal_hooke.hpp"

namespace sievedem {

struct HertzNormalLaw {
  double e_eff = 0.0;  // E*, Pa
  double alpha = 0.0;  // Tsuji's damping coefficient α(e), 1
  bool limit_damping = false;
};

// δ: overlap (m, > 0); delta_rate: δ̇ (m/s); m_eff (kg); r_eff: R* (m).
SIEVEDEM_INLINE NormalContact hertz_normal(const HertzNormalLaw& law, double delta, double delta_rate, double m_eff,
                                           double r_eff) {
  NormalContact r;
  r.contact_radius = std::sqrt(r_eff * delta);
  const double k = (4.0 / 3.0) * law.e_eff * r.contact_radius;
  const double fe = k * delta;
  r.damping = law.alpha * std::sqrt(m_eff * k);
  r.force = fe + r.damping * delta_rate;
  if (law.limit_damping && r.force < 0.0) r.force = 0.0;
  r.elastic_energy = 0.4 * fe * delta;  // ∫ F_e dδ = (2/5)·F_e·δ
  return r;
}

// α(e) of the dashpot above.
double tsuji_alpha(double restitution);
// E* of two elastic bodies; a rigid body has E = ∞ (pass HUGE_VAL).
double effective_modulus(double e1, double nu1, double e2, double nu2);
// G* = [(2−ν_i)/G_i + (2−ν_j)/G_j]⁻¹, G = E/(2(1+ν)) (Mindlin's tangential stiffness 8G*·a).
double effective_shear_modulus(double e1, double nu1, double e2, double nu2);
// Undamped head-on impact at relative normal speed v0 (formulas above).
double hertz_max_overlap(double e_eff, double r_eff, double m_eff, double v0);
double hertz_contact_time(double e_eff, double r_eff, double m_eff, double v0);

// The registry row (contact/registry.hpp).
// a = √(R*δ) and η_n = α√(m_eff k) need r_eff and m_eff, the dashpot v.
struct HertzNormal : LawRow<HertzNormalLaw, NormalModel, kNeedsVelocity | kNeedsMass | kNeedsRadius> {
  static constexpr Named<NormalModel> kNames[] = {{"hertz", NormalModel::hertz}};
  static constexpr const char* kDescription = "hertz (Tsuji dashpot, LAMMPS granular hertz/material + tsuji)";

  // E* of the two materials, α(e) of the mean restitution.
  static Params mix(const Material& a, const Material& b);
  // The spring stiffens with the overlap and the contact time depends on the impact speed: no
  // linear stiffness, no bound without an impact speed, no duration.
  static double loading_stiffness(const Params&) { return 0.0; }
  static constexpr const char* kStiffnessSpring = "normal Hertz spring";
  static double stiffness_bound(const Params&) { return 0.0; }
  static double duration(const Params&, double) { return 0.0; }
  SIEVEDEM_INLINE static NormalContact evaluate(const Params& p, const ContactGeometry& g, ContactHistory&) {
    return hertz_normal(p, g.overlap, g.v.dot(g.n), g.m_eff, g.r_eff);
  }
};

}  // namespace sievedem
