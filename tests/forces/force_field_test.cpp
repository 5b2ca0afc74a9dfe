// The force loop against a plain reference (every pair of the all-pairs list through the public
// evaluate_contact), for Walton–Braun and hooke/history on a dense periodic bed over a vibrating
// sieve; the bits of a run do not depend on the schedule (same thread count, same bits); and one
// thread and two give the same physics to rounding.
#include "forces/force_field.hpp"

#include <gtest/gtest.h>

#include <random>

#include "integrate/fixed_step.hpp"

namespace sievedem {
namespace {

struct Bed {
  Model model;
  Particles particles;
  State state;
};

Bed make_bed(bool hooke, int n = 400) {
  Bed b;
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
  b.model.materials = {m};
  b.model.gravity = Vec3(0, -9.81, 0);
  SieveMesh sv;
  sv.pitch = 0.01;
  sv.apertures = 5;
  sv.bump_diameter = 0.005;
  sv.motion.velocity_amplitude = {0, 0.3, 0};
  sv.motion.frequency = {0, 100, 0};
  b.model.sieve = sv;
  b.model.box.periodic = {true, false, true};
  b.model.box.hi = Vec3(0.05, 0, 0.05);
  b.model.build_laws();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  b.state = State(n);
  for (int i = 0; i < n; ++i) {
    b.particles.add(i, 0, 0.01 * (0.9 + 0.2 * u(rng)), m.density);
    // Solid fraction about 0.4 by volume (many contacts, few deep overlaps).
    b.state.pos().col(i) = Vec3(0.05 * u(rng), 0.004 + n * 5.2e-4 * u(rng), 0.05 * u(rng));
    b.state.vel().col(i) = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * 2.0;
    b.state.omega().col(i) = Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5) * 20.0;
  }
  return b;
}

// Forces from every candidate pair and bump through evaluate_contact, fresh histories, dt = 0.
Forces reference(const Bed& b, double t) {
  const int n = static_cast<int>(b.state.size());
  Forces f;
  f.force.assign(3 * n, 0.0);
  f.torque.assign(3 * n, 0.0);
  const auto x = b.state.pos();
  const auto v = b.state.vel();
  const auto w = b.state.omega();
  const ContactLaw& law = b.model.laws[0];
  const auto& R = b.particles.radius;
  const auto& m = b.particles.mass;
  auto add = [&](int i, const ContactGeometry& g, double arm_i, int j, double arm_j) {
    ContactHistory h;
    const ContactResult r = evaluate_contact(law, g, h);
    const Vec3 tq = g.n.cross(r.tangential);
    for (int c = 0; c < 3; ++c) {
      f.force[3 * i + c] += r.force[c];
      f.torque[3 * i + c] += arm_i * tq[c];
      if (j >= 0) f.force[3 * j + c] -= r.force[c], f.torque[3 * j + c] += arm_j * tq[c];
    }
  };
  for (const IndexPair& p : brute_force_pairs(b.state, b.particles, b.model.box, 0.0)) {
    Vec3 d = x.col(p.j) - x.col(p.i);
    b.model.box.min_image(d);
    ContactGeometry g;
    g.n = d.normalized();
    g.overlap = R[p.i] + R[p.j] - d.norm();
    g.v = v.col(p.i) - v.col(p.j) + (R[p.i] * w.col(p.i) + R[p.j] * w.col(p.j)).cross(g.n);
    g.m_eff = m[p.i] * m[p.j] / (m[p.i] + m[p.j]);
    add(p.i, g, R[p.i], p.j, R[p.j]);
  }
  const SieveMesh& sv = *b.model.sieve;
  const double rb = 0.5 * sv.bump_diameter;
  for (int i = 0; i < n; ++i)
    for (const Vec3& c : sv.centres()) {
      Vec3 d = c + sv.motion.displacement(t) - x.col(i);
      b.model.box.min_image(d);
      if (d.norm() >= R[i] + rb) continue;
      ContactGeometry g;
      g.n = d.normalized();
      g.overlap = R[i] + rb - d.norm();
      g.v = v.col(i) - sv.motion.velocity(t) + R[i] * w.col(i).cross(g.n);
      g.m_eff = m[i];
      add(i, g, R[i], -1, 0.0);
    }
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) f.force[3 * i + c] += m[i] * (*b.model.gravity)[c];
  return f;
}

void expect_close(const Forces& a, const Forces& b, double scale) {
  ASSERT_EQ(a.force.size(), b.force.size());
  for (std::size_t k = 0; k < a.force.size(); ++k) {
    EXPECT_NEAR(a.force[k], b.force[k], 1e-12 * scale) << k;
    EXPECT_NEAR(a.torque[k], b.torque[k], 1e-12 * scale * 0.01) << k;
  }
}

TEST(ForceField, ForceLoopEqualsThePlainReference) {
  for (bool hooke : {false, true})
    for (int threads : {1, 2}) {
      Bed b = make_bed(hooke);
      ForceField dyn(b.model, b.particles, NeighborSettings{});
      dyn.set_threads(threads);
      dyn.rebuild_neighbors(b.state, 0.0);
      Forces f;
      EvaluationStats st;
      dyn.evaluate(0.0, 0.0, 0.0, b.state, f, &st);
      EXPECT_GT(st.contacts, 100);
      expect_close(f, reference(b, 0.0), 100.0);
    }
}

std::vector<double> run(bool hooke, int threads, int steps) {
  Bed b = make_bed(hooke, 300);
  ForceField dyn(b.model, b.particles, NeighborSettings{});
  dyn.set_threads(threads);
  dyn.rebuild_neighbors(b.state, 0.0);
  FixedStep fs(Scheme::velocity_verlet, 1e-6);
  double t = 0;
  EvaluationStats st;
  for (int k = 0; k < steps; ++k) fs.step(dyn, b.state, t, st);
  EXPECT_GT(dyn.rebuilds(), 1) << "the thread plan of a rebuilt list is part of the claim";
  return b.state.data();
}

// Two threads twice: the same bits (the schedule is fixed by the plan of the last build, and the
// slots are summed in slot order). One thread against two: the same physics to rounding.
TEST(ForceField, SameThreadCountSameBits) {
#if !defined(SIEVEDEM_HAVE_OPENMP)
  GTEST_SKIP() << "built without OpenMP: every thread count runs one thread";
#endif
  constexpr int kSteps = 60;
  for (bool hooke : {false, true}) {
    const auto a = run(hooke, 2, kSteps), b = run(hooke, 2, kSteps);
    EXPECT_TRUE(a == b);
    const auto c = run(hooke, 1, kSteps);
    double worst = 0;
    for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, std::abs(a[k] - c[k]));
    EXPECT_LT(worst, 1e-6);  // summation order only, grown over the steps of a chaotic bed
  }
}

}  // namespace
}  // namespace sievedem
