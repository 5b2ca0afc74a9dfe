#include "contact/walton_braun_tangential.hpp"

#include <algorithm>
#include <cmath>

namespace sievedem {

TangentialResult walton_braun(const WaltonBraunLaw& law, double normal_force, const Vec3& n,
                              const Vec3& ds, TangentialHistory& h) {
  TangentialResult r;
  const double mu_n = law.mu * normal_force;
  // Figure 2.2: the previous force projected onto the current tangent plane.
  Vec3 f = h.force - h.force.dot(n) * n;
  const Vec3 ds_t = ds - ds.dot(n) * n;
  const double step = ds_t.norm();
  if (step > 0.0) {
    const Vec3 s = ds_t / step;
    const double g = -f.dot(s);  // resistance along the slip: > 0 when f opposes the motion
    if (h.slip_dir.dot(s) < 0.0) h.t_star = g;  // slip reversal (eq. 2-2-5: T* := T)
    const double span = mu_n - h.t_star;
    double ratio = span > 0.0 ? (g - h.t_star) / span : 1.0;
    ratio = std::clamp(ratio, 0.0, 1.0);
    const double kt = law.k0 * std::cbrt(1.0 - ratio);  // eq. 2-2-4, 2-2-5
    f -= kt * ds_t;
    h.slip_dir = s;
  }
  const double mag = f.norm();
  if (mag > mu_n) {
    f *= mag > 0.0 ? mu_n / mag : 0.0;
    r.sliding = true;
  }
  h.force = f;
  r.force = f;
  r.elastic_energy = law.k0 > 0.0 ? 0.5 * f.squaredNorm() / law.k0 : 0.0;
  return r;
}

}  // namespace sievedem
