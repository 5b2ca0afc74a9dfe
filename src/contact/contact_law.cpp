#include "contact/contact_law.hpp"

#include <cmath>

namespace sievedem {

ContactLaw mix_contact_law(const Material& a, const Material& b) {
  ContactLaw law;
  law.normal_model = a.normal_model;
  const double mean_k = 0.5 * (a.stiffness + b.stiffness);
  const double e = 0.5 * (a.restitution + b.restitution);
  const double mu = 0.5 * (a.friction + b.friction);
  const double ratk = 0.5 * (a.tangential_stiffness_ratio + b.tangential_stiffness_ratio);
  switch (a.normal_model) {
    case NormalModel::walton:
    case NormalModel::walton_thesis_reset:
      law.normal.k1 = mean_k;
      law.normal.k2 = mean_k / (e * e);
      law.normal.model = a.normal_model;
      break;
    case NormalModel::hooke:
      law.hooke.kn = mean_k;
      law.hooke.gamma_n = 0.5 * (a.gamma_n + b.gamma_n);
      law.hooke.limit_damping = a.limit_damping || b.limit_damping;
      law.normal.model = a.normal_model;
      break;
    case NormalModel::hertz:
      law.hertz.e_eff = effective_modulus(a.youngs_modulus, a.poisson_ratio, b.youngs_modulus, b.poisson_ratio);
      law.hertz.alpha = tsuji_alpha(e);
      law.hertz.limit_damping = a.limit_damping || b.limit_damping;
      law.normal.model = a.normal_model;
      break;
  }
  if (mu <= 0.0) return law;
  const TangentialModel tm = a.tangential_model;
  if (tm == TangentialModel::walton_braun && ratk > 0.0) {
    law.tangential_model = tm;
    law.tangential.k0 = ratk * mean_k;
    law.tangential.mu = mu;
  } else if (tm == TangentialModel::history && ratk > 0.0) {
    law.tangential_model = tm;
    law.shear.kt = ratk * mean_k;
    const bool damped = a.tangential_damping && b.tangential_damping;  // LAMMPS: dampflag 0 sets γ_t = 0
    law.shear.gamma_t = damped ? 0.5 * (a.gamma_t + b.gamma_t) : 0.0;
    law.shear.mu = mu;
  } else if (tm == TangentialModel::mindlin) {
    law.tangential_model = tm;
    law.shear.kt = 8.0 * effective_shear_modulus(a.youngs_modulus, a.poisson_ratio, b.youngs_modulus, b.poisson_ratio);
    law.shear.gamma_t = 0.5 * (a.tangential_damping_ratio + b.tangential_damping_ratio);
    law.shear.mu = mu;
  }
  return law;
}

double contact_duration(const ContactLaw& law, double m_eff) {
  if (law.walton()) return 0.5 * M_PI * (std::sqrt(m_eff / law.normal.k1) + std::sqrt(m_eff / law.normal.k2));
  if (law.normal_model == NormalModel::hooke) return hooke_contact_time(law.hooke, m_eff);
  return 0.0;
}

}  // namespace sievedem
