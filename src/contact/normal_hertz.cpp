#include "contact/normal_hertz.hpp"

namespace sievedem {

double tsuji_alpha(double e) {
  const double e2 = e * e, e3 = e2 * e, e4 = e3 * e, e5 = e4 * e, e6 = e5 * e;
  return 1.2728 - 4.2783 * e + 11.087 * e2 - 22.348 * e3 + 27.467 * e4 - 18.022 * e5 + 4.8218 * e6;
}

double effective_modulus(double e1, double nu1, double e2, double nu2) {
  const double c1 = std::isfinite(e1) ? (1.0 - nu1 * nu1) / e1 : 0.0;
  const double c2 = std::isfinite(e2) ? (1.0 - nu2 * nu2) / e2 : 0.0;
  return 1.0 / (c1 + c2);
}

double effective_shear_modulus(double e1, double nu1, double e2, double nu2) {
  // (2 − ν)/G = 2(2 − ν)(1 + ν)/E
  const double c1 = std::isfinite(e1) ? 2.0 * (2.0 - nu1) * (1.0 + nu1) / e1 : 0.0;
  const double c2 = std::isfinite(e2) ? 2.0 * (2.0 - nu2) * (1.0 + nu2) / e2 : 0.0;
  return 1.0 / (c1 + c2);
}

double hertz_max_overlap(double e_eff, double r_eff, double m_eff, double v0) {
  return std::pow(15.0 * m_eff * v0 * v0 / (16.0 * e_eff * std::sqrt(r_eff)), 0.4);
}

double hertz_contact_time(double e_eff, double r_eff, double m_eff, double v0) {
  // ∫₀¹(1 − x^{5/2})^{-1/2} dx = (2/5)·B(2/5, 1/2)
  const double integral = 0.4 * std::tgamma(0.4) * std::tgamma(0.5) / std::tgamma(0.9);
  return 2.0 * integral * hertz_max_overlap(e_eff, r_eff, m_eff, v0) / v0;
}

HertzNormal::Params HertzNormal::mix(const Material& a, const Material& b) {
  const double e = 0.5 * (a.restitution + b.restitution);
  return {effective_modulus(a.youngs_modulus, a.poisson_ratio, b.youngs_modulus, b.poisson_ratio), tsuji_alpha(e),
          a.limit_damping || b.limit_damping};
}

}  // namespace sievedem
