// Prescribed boundary motion (thesis eq. 2-6-1..2-6-3):
//   v_k(t) = vamp_k·cos(ω_k t + φ_k),  ω_k = 2π·frq_k,  per axis k = x, y, z.
// The displacement is its integral from t = 0, so a boundary sits at its scene position at t = 0:
//   u_k(t) = (vamp_k/ω_k)·(sin(ω_k t + φ_k) − sin φ_k)   (u_k = vamp_k·t when ω_k = 0).
// (LAMMPS's `wiggle` instead uses y = A(1 − cos ωt): start at rest, mean height +A.)
#pragma once
#include <array>
#include <cmath>

#include "core/state.hpp"

namespace sievedem {

struct BoundaryMotion {
  std::array<double, 3> velocity_amplitude{0, 0, 0};  // m/s
  std::array<double, 3> frequency{0, 0, 0};           // Hz
  std::array<double, 3> phase{0, 0, 0};               // rad

  bool moving() const {
    return velocity_amplitude[0] != 0 || velocity_amplitude[1] != 0 || velocity_amplitude[2] != 0;
  }
  Vec3 velocity(double t) const {
    Vec3 v;
    for (int k = 0; k < 3; ++k)
      v[k] = velocity_amplitude[k] * std::cos(2 * M_PI * frequency[k] * t + phase[k]);
    return v;
  }
  // a_k(t) = dv_k/dt = −vamp_k·ω_k·sin(ω_k t + φ_k).
  Vec3 acceleration(double t) const {
    Vec3 a;
    for (int k = 0; k < 3; ++k) {
      const double w = 2 * M_PI * frequency[k];
      a[k] = -velocity_amplitude[k] * w * std::sin(w * t + phase[k]);
    }
    return a;
  }
  Vec3 displacement(double t) const {
    Vec3 u;
    for (int k = 0; k < 3; ++k) {
      const double w = 2 * M_PI * frequency[k];
      u[k] = w == 0 ? velocity_amplitude[k] * std::cos(phase[k]) * t
                    : velocity_amplitude[k] / w * (std::sin(w * t + phase[k]) - std::sin(phase[k]));
    }
    return u;
  }
  // The largest |u_k(t)| over all t, for the neighbour search's margin (∞ if unbounded).
  double max_excursion() const {
    double s = 0;
    for (int k = 0; k < 3; ++k) {
      if (velocity_amplitude[k] == 0) continue;
      const double w = 2 * M_PI * frequency[k];
      if (w == 0) return HUGE_VAL;
      const double a = std::abs(velocity_amplitude[k]) / w;
      s += a * a * 4.0;  // |sin − sin φ| ≤ 2
    }
    return std::sqrt(s);
  }
};

}  // namespace sievedem
