#include "contact/time_step.hpp"

#include <cmath>

namespace sievedem {

double walton_contact_time(double k1, double k2, double m) {
  return 0.5 * M_PI * (std::sqrt(m / k1) + std::sqrt(m / k2));
}

double thesis_steps_per_collision(double dt, double e, double d, double rho, double k1) {
  return M_PI * e / dt * std::sqrt(M_PI * d * d * d * rho / (12.0 * k1));
}

double walton_restitution_error(double e, double n) {
  const double w1dt = M_PI * (1.0 + e) / (2.0 * n);
  return 0.25 * w1dt * w1dt * (1.0 + 1.0 / (e * e));
}

double walton_min_steps(double e, double rel) {
  // Bisection on log n: the error falls as 1/n², so [1e-3, 1e8] brackets any
  // e in (0, 1] and rel ≥ 1e-12; 200 halvings leave the bracket at one ulp.
  double lo = 1e-3, hi = 1e8;
  for (int k = 0; k < 200 && hi > std::nextafter(lo, hi); ++k) {
    const double mid = std::sqrt(lo * hi);
    (walton_restitution_error(e, mid) > rel ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace sievedem
