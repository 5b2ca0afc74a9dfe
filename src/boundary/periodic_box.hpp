// The computational cell: bounds and which axes are periodic (thesis 2.4.1).
#pragma once
#include <array>
#include <cmath>

#include "core/state.hpp"

namespace sievedem {

struct PeriodicBox {
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // m
  std::array<bool, 3> periodic{false, false, false};

  bool any_periodic() const { return periodic[0] || periodic[1] || periodic[2]; }
  double length(int k) const { return hi[k] - lo[k]; }

  // Nearest image of a separation. The thesis's eq. 2-4-2, r − L·int(r/L), truncates toward zero
  // and so leaves |r| up to L (not L/2) for r in (L/2, L); rounding gives the nearest image.
  void min_image(Vec3& d) const {
    for (int k = 0; k < 3; ++k)
      if (periodic[k]) d[k] -= length(k) * std::nearbyint(d[k] / length(k));
  }
  // Maps a position into [lo, hi) along the periodic axes.
  void wrap(double* x) const {
    for (int k = 0; k < 3; ++k)
      if (periodic[k]) {
        const double L = length(k);
        double r = std::fmod(x[k] - lo[k], L);
        if (r < 0) r += L;
        if (r >= L) r = 0;  // fmod of a tiny negative number rounds up to L
        x[k] = lo[k] + r;
      }
  }
};

}  // namespace sievedem
