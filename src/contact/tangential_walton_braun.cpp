#include "contact/tangential_walton_braun.hpp"

namespace sievedem {

double walton_braun_stiffness(const WaltonBraunLaw& law, double mu_n, double g, double t_star, double floor) {
  return law.k0 * std::cbrt(std::max(1.0 - walton_braun_slip_ratio(mu_n, g, t_star), floor));  // eq. 2-2-4, 2-2-5
}

TangentialRate tangential_rate(const WaltonBraunLaw& law, double normal_force, double normal_rate,
                               const Vec3& n, const Vec3& ndot, const Vec3& vrel, const Vec3& stored,
                               double t_star, bool sliding, double floor) {
  TangentialRate r;
  const Vec3 f = stored - stored.dot(n) * n;       // figure 2.2: the force in the current plane
  const Vec3 vt = vrel - vrel.dot(n) * n;
  const double speed = vt.norm();
  const double mu_n = law.mu * normal_force;
  const Vec3 frame = -f.dot(ndot) * n;             // d/dt of the projection: keeps F·n = 0
  const double mag = f.norm();
  const Vec3 e = mag > 0.0 ? Vec3(f / mag) : Vec3::Zero();
  auto stick_rate = [&](const Vec3& force) -> Vec3 {
    if (speed == 0.0) return Vec3::Zero();
    const double g = -force.dot(vt) / speed;
    // T* = τ*·μN: scaled with the normal force (Walton & Braun 1986), as in walton_braun().
    return -walton_braun_stiffness(law, mu_n, g, t_star * mu_n, floor) * vt;
  };
  const Vec3 at_cap = mu_n * e;
  const Vec3 cap_rate = stick_rate(at_cap);
  const double radial = cap_rate.dot(e);
  r.slide_margin = radial - law.mu * normal_rate;
  r.stored_norm = mag;
  if (!sliding) {
    r.force = mag > std::abs(mu_n) ? at_cap : f;  // Coulomb: an overshoot of the cap acts as μN
    r.rate = stick_rate(r.force) + frame;
    return r;
  }
  r.force = at_cap;
  r.rate = law.mu * normal_rate * e + (cap_rate - radial * e) + frame;
  return r;
}

bool decide_sliding(const WaltonBraunLaw& law, double normal_force, double normal_rate, const Vec3& n,
                    const Vec3& ndot, const Vec3& vrel, const Vec3& stored, double t_star, double floor) {
  const Vec3 f = stored - stored.dot(n) * n;
  const double mu_n = law.mu * normal_force;
  if (mu_n <= 0.0) return false;  // no normal force: the caller applies no tangential force
  if (f.norm() < mu_n) return false;
  return tangential_rate(law, normal_force, normal_rate, n, ndot, vrel, stored, t_star, true, floor).slide_margin >= 0.0;
}

}  // namespace sievedem
