// ForceField::touching_contacts against the force loop: on a dense periodic bed over a vibrating
// sieve under a plane ceiling (pairs, bumps and walls all touching), the reported contact forces,
// summed onto the spheres with gravity, are the forces evaluate gives for the same state, and the
// pass leaves every history as it was.
#include "forces/force_field.hpp"

#include <gtest/gtest.h>

#include <random>

namespace sievedem {
namespace {

TEST(ContactVisitor, ReportedForcesSumToTheForceLoopsAndChangeNoHistory) {
  for (bool hooke : {false, true}) {
    Material m;
    m.name = "a";
    m.density = 1200;
    m.stiffness = 1.55e5;
    m.friction = 0.5;
    if (hooke) {
      m.normal_model = NormalModel::hooke;
      m.gamma_n = 1489.03;
      m.gamma_t = 744.5;
      m.tangential_model = TangentialModel::history;
      m.tangential_stiffness_ratio = 2.0 / 7.0;
    } else {
      m.restitution = 0.9;
      m.tangential_stiffness_ratio = 0.773;
    }
    Model model;
    model.materials = {m};
    model.gravity = Vec3(0, -9.81, 0);
    SieveMesh sv;
    sv.pitch = 0.01;
    sv.apertures = 5;
    sv.bump_diameter = 0.005;
    sv.motion.velocity_amplitude = {0, 0.3, 0};
    sv.motion.frequency = {0, 100, 0};
    model.sieve = sv;
    const int n = 200;
    const double top = 0.004 + n * 5.2e-4;
    PlaneWall ceiling;
    ceiling.point = Vec3(0, top, 0);
    ceiling.normal = Vec3(0, -1, 0);
    model.walls = {ceiling};
    model.box.periodic = {true, false, true};
    model.box.hi = Vec3(0.05, 0, 0.05);
    model.build_laws();
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    Particles p;
    State s(n);
    for (int i = 0; i < n; ++i) {
      p.add(i, 0, 0.01 * (0.9 + 0.2 * u(rng)), m.density);
      s.pos().col(i) = Vec3(0.05 * u(rng), 0.004 + (top - 0.004) * u(rng), 0.05 * u(rng));
      s.vel().col(i) = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * 2.0;
      s.omega().col(i) = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * 20.0;
    }
    ForceField dyn(model, p, NeighborSettings{});
    const double t = 0.0013;
    dyn.rebuild_neighbors(s, t);
    Forces f;
    // Two evaluations that advance the springs (tangential histories not zero), then the one compared.
    dyn.evaluate(t, t, 1e-6, s, f);
    dyn.evaluate(t, t, 1e-6, s, f);
    dyn.evaluate(t, t, 0.0, s, f);
    const auto pair_before = dyn.pair_history(), bump_before = dyn.bump_history(), wall_before = dyn.wall_history();
    const std::vector<ContactReport> c = dyn.touching_contacts(t, s);
    int kinds[3] = {0, 0, 0};
    std::vector<double> sum(3 * n, 0.0);
    double scale = 0;
    for (const ContactReport& r : c) {
      ++kinds[r.kind];
      for (int k = 0; k < 3; ++k) {
        sum[3 * r.i + k] += r.force[k];
        if (r.kind == ContactEvent::pair) sum[3 * r.j + k] -= r.force[k];
      }
      scale = std::max(scale, r.force.norm());
      // The branch: to the partner's centre (its periodic image), to the bump's centre (moved
      // with the mesh), to the ceiling's plane along its normal.
      Vec3 l;
      if (r.kind == ContactEvent::pair) l = s.pos().col(r.j) - s.pos().col(r.i);
      else if (r.kind == ContactEvent::bump) l = dyn.bump_centres()[r.j] + sv.motion.displacement(t) - s.pos().col(r.i);
      else l = Vec3(0, top - s.pos()(1, r.i), 0);
      model.box.min_image(l);
      EXPECT_LT((r.branch - l).norm(), 1e-15) << "contact kind " << r.kind;
    }
    EXPECT_GT(kinds[ContactEvent::pair], 50);
    EXPECT_GT(kinds[ContactEvent::bump], 2);
    EXPECT_GT(kinds[ContactEvent::wall], 2);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) {
        const double expected = f.force[3 * i + k] - p.mass[i] * (*model.gravity)[k];
        // The same law on the same geometry, summed in another order: rounding of a few forces.
        EXPECT_NEAR(sum[3 * i + k], expected, 1e-12 * scale) << "sphere " << i << " component " << k;
      }
    auto same = [](const std::vector<ContactHistory>& a, const std::vector<ContactHistory>& b) {
      if (a.size() != b.size()) return false;
      for (std::size_t k = 0; k < a.size(); ++k)
        if (a[k].alpha_max != b[k].alpha_max || a[k].touching != b[k].touching ||
            a[k].tangential.force != b[k].tangential.force || a[k].tangential.t_star != b[k].tangential.t_star)
          return false;
      return true;
    };
    EXPECT_TRUE(same(pair_before, dyn.pair_history()));
    EXPECT_TRUE(same(bump_before, dyn.bump_history()));
    EXPECT_TRUE(same(wall_before, dyn.wall_history()));
  }
}

}  // namespace
}  // namespace sievedem
