#include "contact/normal_hooke.hpp"

namespace sievedem {

double hooke_contact_time(const HookeNormalLaw& law, double m_eff) {
  const double w2 = law.kn / m_eff - 0.25 * law.gamma_n * law.gamma_n;
  return w2 > 0.0 ? M_PI / std::sqrt(w2) : HUGE_VAL;
}

double hooke_restitution(const HookeNormalLaw& law, double m_eff) {
  const double tc = hooke_contact_time(law, m_eff);
  return std::isfinite(tc) ? std::exp(-0.5 * law.gamma_n * tc) : 0.0;
}

double hooke_gamma_n_for_restitution(double kn, double e, double m_eff) {
  const double w0 = std::sqrt(kn / m_eff);
  const double l = std::log(e);
  return -2.0 * l * w0 / std::sqrt(M_PI * M_PI + l * l);
}

}  // namespace sievedem
