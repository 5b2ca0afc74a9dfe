// One contact model = a normal law + a tangential law (rows of contact/registry.hpp; the
// tangential family has an explicit `none`), used alike for sphere–sphere, sphere–bump and
// sphere–wall contacts; a wall or bump is an infinite mass.
// Only the parameters of the chosen rows are set; the others stay zero.
#pragma once
#include <type_traits>

#include "contact/registry.hpp"

namespace sievedem {

struct ContactLaw {
  NormalModel normal_model = NormalModel::walton;  // which normal law acts
  TangentialModel tangential_model = TangentialModel::none;
  ParametersOf<NormalLaws> normal;          // every normal row's parameters (the chosen one set)
  ParametersOf<TangentialLaws> tangential;  // every tangential row's parameters

  template <class Row>
  SIEVEDEM_INLINE const typename Row::Params& params() const {
    if constexpr (std::is_same_v<typename Row::Model, NormalModel>) return normal;
    else return tangential;
  }
  template <class Row>
  typename Row::Params& params() {
    if constexpr (std::is_same_v<typename Row::Model, NormalModel>) return normal;
    else return tangential;
  }
  bool needs_rotation() const { return tangential_model != TangentialModel::none; }
};

// Exact head-on contact duration between bodies of effective mass m_eff (the normal row's:
// Walton (π/2)(1+e)√(m*/K1), hooke π/√(k_n/m* − γ_n²/4)); 0 where it depends on the impact speed.
double contact_duration(const ContactLaw& law, double m_eff);
// The linear loading stiffness (Walton K1, hooke k_n; 0 for hertz), N/m.
double loading_stiffness(const ContactLaw& law);

// The stiffest linear spring of each family, for the stability bound, with its label (0 where
// the stiffness grows with the overlap: hertz, mindlin; 0 for tangential `none`).
struct StiffnessBound {
  double k = 0.0;  // N/m
  const char* spring = "";
};
StiffnessBound normal_stiffness_bound(const ContactLaw& law);
StiffnessBound tangential_stiffness_bound(const ContactLaw& law);

// Whether both of the law's rows have a rate form for CVODE.
bool has_rate_form(const ContactLaw& law);

// Law between materials a and b (a's rows): each row's mix of the two materials' parameters;
// no tangential law where the mean friction is 0 or the row has no spring.
ContactLaw mix_contact_law(const Material& a, const Material& b);

// The contact force from the law's rows NL and TL, fixed at compile time: the normal force from
// NL, then TL's tangential force from it (μ|F_n|, and for mindlin a and η_n).
template <class NL, class TL>
SIEVEDEM_INLINE ContactResult evaluate_contact_as(const ContactLaw& law, const ContactGeometry& g, ContactHistory& h) {
  ContactResult r;
  if (g.overlap <= 0.0) {
    if (h.touching) h = ContactHistory{};
    return r;
  }
  r.started = !h.touching;
  h.touching = true;
  const NormalContact nc = NL::evaluate(law.params<NL>(), g, h);
  r.elastic_energy = nc.elastic_energy;
  r.normal_force = nc.force;
  r.force = -nc.force * g.n;
  if constexpr (!TL::kActive) {
    return r;
  } else {
    const TangentialResult tr = TL::evaluate(law.params<TL>(), nc, g, h.tangential);
    r.tangential = tr.force;
    r.force += tr.force;
    r.elastic_energy += tr.elastic_energy;
    return r;
  }
}

// Calls f(NL{}, TL{}) with the law's rows, so that a loop can be compiled for them.
template <class F>
decltype(auto) dispatch_contact_law(const ContactLaw& law, F&& f) {
  return with_row(law.normal_model, [&](auto nl) -> decltype(auto) {
    return with_row(law.tangential_model, [&](auto tl) -> decltype(auto) { return f(nl, tl); }, TangentialLaws{});
  }, NormalLaws{});
}

inline ContactResult evaluate_contact(const ContactLaw& law, const ContactGeometry& g, ContactHistory& h) {
  return dispatch_contact_law(law, [&](auto nl, auto tl) {
    return evaluate_contact_as<decltype(nl), decltype(tl)>(law, g, h);
  });
}

}  // namespace sievedem
