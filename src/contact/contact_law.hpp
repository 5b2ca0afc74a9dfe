// One contact model = a normal law + a tangential law (each family has an explicit `none`), used
// alike for sphere–sphere, sphere–bump and sphere–wall contacts; a wall or bump is an infinite mass.
//   normal:     walton | walton_thesis_reset (thesis 2.2.1) | hooke | hertz (the peers' laws)
//   tangential: none | walton_braun (thesis 2.2.2) | history | mindlin (the peers' laws)
// Only the parameters of the chosen members are set; the others stay zero.
#pragma once
#include <string>
#include <type_traits>

#include "contact/normal_hertz.hpp"
#include "contact/normal_hooke.hpp"
#include "contact/tangential_shear_history.hpp"
#include "contact/tangential_walton_braun.hpp"
#include "contact/normal_walton.hpp"

namespace sievedem {

struct ContactLaw {
  NormalModel normal_model = NormalModel::walton;  // which normal law acts
  WaltonNormalLaw normal;                          // walton, walton_thesis_reset
  HookeNormalLaw hooke;                            // hooke
  HertzNormalLaw hertz;                            // hertz
  TangentialModel tangential_model = TangentialModel::none;
  WaltonBraunLaw tangential;                       // walton_braun
  ShearHistoryLaw shear;                           // history, mindlin

  bool needs_rotation() const { return tangential_model != TangentialModel::none; }
  bool walton() const { return normal_model == NormalModel::walton || normal_model == NormalModel::walton_thesis_reset; }
  // The laws with a dashpot need velocities, effective masses and (hertz) effective radii.
  bool needs_velocity() const {
    return !walton() || tangential_model == TangentialModel::history || tangential_model == TangentialModel::mindlin;
  }
  // The stiffest linear springs, for the stability bound (0 where the stiffness grows with the
  // overlap: hertz, mindlin).
  double normal_stiffness_bound() const { return walton() ? normal.k2 : normal_model == NormalModel::hooke ? hooke.kn : 0.0; }
  double tangential_stiffness_bound() const {
    return tangential_model == TangentialModel::walton_braun ? tangential.k0
           : tangential_model == TangentialModel::history    ? shear.kt
                                                              : 0.0;
  }
};

// Exact head-on contact duration between bodies of effective mass m_eff (Walton: (π/2)(1+e)√(m*/K1);
// hooke: π/√(k_n/m* − γ_n²/4)); 0 for hertz, whose duration depends on the impact speed.
double contact_duration(const ContactLaw& law, double m_eff);

// Law between materials a and b: the mean of their parameters (exact when a == b, which is every
// case of the thesis); the thesis's own K2 = K1/e² relation is kept for the mixed pair.
ContactLaw mix_contact_law(const Material& a, const Material& b);

// Everything a contact remembers between evaluations; cleared when the bodies separate.
struct ContactHistory {
  double alpha_max = 0.0;  // m
  TangentialHistory tangential;
  bool touching = false;
};

struct ContactResult {
  Vec3 force = Vec3::Zero();    // on body i, N
  Vec3 tangential = Vec3::Zero();
  double normal_force = 0.0;    // N
  double elastic_energy = 0.0;  // J
  bool started = false;         // the contact began at this evaluation
};

// n: unit normal from i towards the other body; overlap α (m, > 0 in contact); ds: displacement of
// i's contact point relative to the other body's over the last step (m). Walton laws only (they
// need no velocity); the general form is the one below.
inline ContactResult evaluate_contact(const ContactLaw& law, const Vec3& n, double overlap,
                                      const Vec3& ds, ContactHistory& h) {
  ContactResult r;
  if (overlap <= 0.0) {
    if (h.touching) h = ContactHistory{};
    return r;
  }
  r.started = !h.touching;
  h.touching = true;
  const NormalResult nr = walton_normal(law.normal, overlap, h.alpha_max);
  h.alpha_max = nr.alpha_max;
  r.normal_force = nr.force;
  r.elastic_energy = nr.elastic_energy;
  r.force = -nr.force * n;
  if (law.tangential_model == TangentialModel::walton_braun) {
    const TangentialResult tr = walton_braun(law.tangential, nr.force, n, ds, h.tangential);
    r.tangential = tr.force;
    r.force += tr.force;
    r.elastic_energy += tr.elastic_energy;
  }
  return r;
}

// What a contact law may need of a contact: the general form of evaluate_contact.
struct ContactGeometry {
  Vec3 n = Vec3::Zero();     // unit normal from i towards the other body
  double overlap = 0.0;      // δ = α, m (> 0 in contact)
  Vec3 v = Vec3::Zero();     // velocity of i's contact point relative to the other body's, m/s
  double dt = 0.0;           // the tangential history advances by v·dt (0: evaluate only), s
  double m_eff = 0.0;        // m_i m_j/(m_i + m_j), or m_i against a wall or bump, kg
  double r_eff = 0.0;        // R_i R_j/(R_i + R_j), or R_i against a plane, m
};

// The contact force from the law's normal and tangential members, the families fixed at compile
// time (NM = walton stands for both Walton variants; the law's `normal.model` tells them apart).
// Walton's law needs only n, overlap and v·dt; the peers' laws use all of the geometry.
template <NormalModel NM, TangentialModel TM>
SIEVEDEM_INLINE ContactResult evaluate_contact_as(const ContactLaw& law, const ContactGeometry& g, ContactHistory& h) {
  ContactResult r;
  if (g.overlap <= 0.0) {
    if (h.touching) h = ContactHistory{};
    return r;
  }
  r.started = !h.touching;
  h.touching = true;
  double fn = 0.0, eta_n = 0.0, a = 0.0;
  if constexpr (NM == NormalModel::hooke) {
    const DampedNormalResult nr = hooke_normal(law.hooke, g.overlap, g.v.dot(g.n), g.m_eff);
    fn = nr.force, eta_n = nr.damping, r.elastic_energy = nr.elastic_energy;
  } else if constexpr (NM == NormalModel::hertz) {
    const DampedNormalResult nr = hertz_normal(law.hertz, g.overlap, g.v.dot(g.n), g.m_eff, g.r_eff);
    fn = nr.force, eta_n = nr.damping, a = nr.contact_radius, r.elastic_energy = nr.elastic_energy;
  } else {
    const NormalResult nr = walton_normal(law.normal, g.overlap, h.alpha_max);
    h.alpha_max = nr.alpha_max;
    fn = nr.force;
    r.elastic_energy = nr.elastic_energy;
  }
  (void)eta_n, (void)a;
  r.normal_force = fn;
  r.force = -fn * g.n;
  if constexpr (TM == TangentialModel::none) {
    return r;
  } else {
    TangentialResult tr;
    if constexpr (TM == TangentialModel::walton_braun)
      tr = walton_braun(law.tangential, std::abs(fn), g.n, g.v * g.dt, h.tangential);
    else if constexpr (TM == TangentialModel::history)
      tr = shear_history(law.shear.kt, g.m_eff * law.shear.gamma_t, law.shear.mu * std::abs(fn), g.n, g.v, g.dt,
                         h.tangential);
    else
      tr = mindlin_history(law.shear.kt * a, law.shear.gamma_t * eta_n, law.shear.mu * std::abs(fn), g.n, g.v, g.dt,
                           h.tangential);
    r.tangential = tr.force;
    r.force += tr.force;
    r.elastic_energy += tr.elastic_energy;
    return r;
  }
}

template <NormalModel NM>
using NormalTag = std::integral_constant<NormalModel, NM>;
template <TangentialModel TM>
using TangentialTag = std::integral_constant<TangentialModel, TM>;

// Calls f(NormalTag<NM>{}, TangentialTag<TM>{}) for the law's families (NM = walton for both
// Walton variants), so that a loop can be compiled for them.
template <class F>
decltype(auto) dispatch_contact_law(const ContactLaw& law, F&& f) {
  auto with_normal = [&](auto nm) -> decltype(auto) {
    switch (law.tangential_model) {
      case TangentialModel::walton_braun: return f(nm, TangentialTag<TangentialModel::walton_braun>{});
      case TangentialModel::history: return f(nm, TangentialTag<TangentialModel::history>{});
      case TangentialModel::mindlin: return f(nm, TangentialTag<TangentialModel::mindlin>{});
      case TangentialModel::none: break;
    }
    return f(nm, TangentialTag<TangentialModel::none>{});
  };
  switch (law.normal_model) {
    case NormalModel::hooke: return with_normal(NormalTag<NormalModel::hooke>{});
    case NormalModel::hertz: return with_normal(NormalTag<NormalModel::hertz>{});
    case NormalModel::walton:
    case NormalModel::walton_thesis_reset: break;
  }
  return with_normal(NormalTag<NormalModel::walton>{});
}

inline ContactResult evaluate_contact(const ContactLaw& law, const ContactGeometry& g, ContactHistory& h) {
  return dispatch_contact_law(law, [&](auto nm, auto tm) {
    return evaluate_contact_as<decltype(nm)::value, decltype(tm)::value>(law, g, h);
  });
}

}  // namespace sievedem
