// The sieve's hold-up (thesis 2.8, eq. 2-8-1/2-8-2): a sphere is on the sieve while its centre is
// above the floor by more than its radius;
//   m_t = Σ_on V_i/(A σ)   (= N π σ²/(6A) for equal spheres),
// and mass_holdup_remaining = Σ_all V_i/(A σ) over every sphere not yet removed (fallen a diameter
// below the floor), which only falls where m_t flickers with the floor's motion.
#pragma once
#include <cstddef>

#include "core/state.hpp"
#include "model/model.hpp"

namespace sievedem {

// The floor's height at time t: the sieve plane, else the first wall's, else 0 (m).
double floor_height(const Model& m, double t);

struct Holdup {
  std::size_t on_sieve = 0;  // spheres on the sieve
  double mass_on = 0.0;      // kg
  double volume_on = 0.0;    // m³
  double volume_all = 0.0;   // m³, every sphere present
};

Holdup count_holdup(const State& s, const Particles& p, double floor_y);

}  // namespace sievedem
