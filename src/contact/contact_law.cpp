#include "contact/contact_law.hpp"

namespace sievedem {

ContactLaw mix_contact_law(const Material& a, const Material& b) {
  ContactLaw law;
  law.normal_model = a.normal_model;
  with_row(a.normal_model, [&](auto nl) { law.params<decltype(nl)>() = decltype(nl)::mix(a, b); }, NormalLaws{});
  if (0.5 * (a.friction + b.friction) <= 0.0) return law;
  with_row(a.tangential_model, [&](auto tl) {
    if (const auto p = decltype(tl)::mix(a, b)) {
      law.tangential_model = a.tangential_model;
      law.params<decltype(tl)>() = *p;
    }
  }, TangentialLaws{});
  return law;
}

double contact_duration(const ContactLaw& law, double m_eff) {
  return with_row(law.normal_model, [&](auto nl) { return decltype(nl)::duration(law.params<decltype(nl)>(), m_eff); },
                  NormalLaws{});
}

double loading_stiffness(const ContactLaw& law) {
  return with_row(law.normal_model, [&](auto nl) { return decltype(nl)::loading_stiffness(law.params<decltype(nl)>()); },
                  NormalLaws{});
}

StiffnessBound normal_stiffness_bound(const ContactLaw& law) {
  return with_row(law.normal_model, [&](auto nl) {
    using NL = decltype(nl);
    return StiffnessBound{NL::stiffness_bound(law.params<NL>()), NL::kStiffnessSpring};
  }, NormalLaws{});
}

StiffnessBound tangential_stiffness_bound(const ContactLaw& law) {
  return with_row(law.tangential_model, [&](auto tl) {
    using TL = decltype(tl);
    return StiffnessBound{TL::stiffness_bound(law.params<TL>()), TL::kStiffnessSpring};
  }, TangentialLaws{});
}

bool has_rate_form(const ContactLaw& law) {
  return dispatch_contact_law(law, [](auto nl, auto tl) { return decltype(nl)::kRateForm && decltype(tl)::kRateForm; });
}

}  // namespace sievedem
