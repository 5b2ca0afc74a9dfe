// Mindlin's no-slip tangential law as LAMMPS `pair granular ... tangential mindlin` computes it
// (Mindlin 1949): the shear history of tangential_shear_history.hpp with the stiffness
//   k_t = 8G*·a,  a the Hertz contact radius,  η_t = ratio·η_n,
// G* = [(2−ν_i)/G_i + (2−ν_j)/G_j]⁻¹. The frame update: ξ ← ξ − (ξ·n)n rescaled to the old |ξ|
// (eq. 17 of Luding, Granul. Matter 10 (2008) 235), then ξ ← ξ + v_t·dt.
// Stored in TangentialHistory: `force` = the spring force −k_t·ξ (N) and `kt` = the k_t it was
// made with (N/m), so that ξ = −force/kt when k_t changes with a.
#pragma once
#include <optional>

#include "contact/normal_hertz.hpp"
#include "contact/tangential_shear_history.hpp"

namespace sievedem {

struct MindlinLaw {
  double k_per_a = 0.0;        // 8G*, Pa: k_t = 8G*·a
  double damping_ratio = 0.0;  // η_t/η_n, 1
  double friction = 0.0;       // μ (LAMMPS xmu)
};

// kt = 8G*·a now (N/m).
SIEVEDEM_INLINE TangentialResult mindlin_history(double kt, double eta_t, double mu_fn, const Vec3& n, const Vec3& v,
                                        double dt, TangentialHistory& h) {
  constexpr double kFrameEpsilon = 1e-10;  // LAMMPS's EPSILON for the frame update
  TangentialResult r;
  const Vec3 vt = v - v.dot(n) * n;
  Vec3 xi = h.kt > 0.0 ? Vec3(-h.force / h.kt) : Vec3::Zero();
  if (dt > 0.0) {
    const double rsht = xi.dot(n);
    if (std::abs(rsht) * kt > kFrameEpsilon * mu_fn) {
      const double mag = xi.norm();
      xi -= rsht * n;
      const double projected = xi.norm();
      xi *= projected > 0.0 ? mag / projected : 0.0;
    }
    xi += dt * vt;
  }
  Vec3 spring = -kt * xi;
  detail::cap_shear(mu_fn, eta_t, vt, spring, r);
  h.force = spring;
  h.kt = kt;
  r.elastic_energy = kt > 0.0 ? 0.5 * spring.squaredNorm() / kt : 0.0;
  return r;
}

// The registry row (contact/registry.hpp). It takes a and η_n from the normal law (hertz).
struct MindlinTangential : LawRow<MindlinLaw, TangentialModel, kNeedsVelocity> {
  static constexpr Named<TangentialModel> kNames[] = {{"mindlin", TangentialModel::mindlin}};

  static std::optional<Params> mix(const Material& a, const Material& b) {
    return Params{8.0 * effective_shear_modulus(a.youngs_modulus, a.poisson_ratio, b.youngs_modulus, b.poisson_ratio),
                  0.5 * (a.tangential_damping_ratio + b.tangential_damping_ratio), 0.5 * (a.friction + b.friction)};
  }
  // k_t grows with a: no bound without an impact speed.
  static constexpr const char* kStiffnessSpring = "tangential spring kt";
  static double stiffness_bound(const Params&) { return 0.0; }
  SIEVEDEM_INLINE static TangentialResult evaluate(const Params& p, const NormalContact& nc, const ContactGeometry& g,
                                                   TangentialHistory& h) {
    return mindlin_history(p.k_per_a * nc.contact_radius, p.damping_ratio * nc.damping, p.friction * std::abs(nc.force),
                           g.n, g.v, g.dt, h);
  }
};

}  // namespace sievedem
