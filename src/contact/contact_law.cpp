#include "contact/contact_law.hpp"

namespace sievedem {

ContactLaw mix_contact_law(const Material& a, const Material& b) {
  ContactLaw law;
  const double k1 = 0.5 * (a.stiffness + b.stiffness);
  const double e = 0.5 * (a.restitution + b.restitution);
  law.normal.k1 = k1;
  law.normal.k2 = k1 / (e * e);
  law.normal.model = a.normal_model;
  const double mu = 0.5 * (a.friction + b.friction);
  const double ratk = 0.5 * (a.tangential_stiffness_ratio + b.tangential_stiffness_ratio);
  if (mu > 0.0 && ratk > 0.0) {
    law.tangential_model = TangentialModel::walton_braun;
    law.tangential.k0 = ratk * k1;
    law.tangential.mu = mu;
  }
  return law;
}

}  // namespace sievedem
