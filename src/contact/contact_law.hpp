// One contact model = a normal law + a tangential law (each family has an explicit `none`), used
// alike for sphere–sphere, sphere–bump and sphere–wall contacts; a wall or bump is an infinite mass.
#pragma once
#include <string>

#include "contact/walton_braun_tangential.hpp"
#include "contact/walton_normal.hpp"

namespace sievedem {

enum class TangentialModel { none, walton_braun };

struct ContactLaw {
  WaltonNormalLaw normal;
  TangentialModel tangential_model = TangentialModel::none;
  WaltonBraunLaw tangential;

  bool needs_rotation() const { return tangential_model != TangentialModel::none; }
};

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
// i's contact point relative to the other body's over the last step (m).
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

}  // namespace sievedem
