// The force loop against a plain reference (every pair of the all-pairs list through the public
// evaluate_contact), for Walton–Braun and hooke/history on a dense periodic bed over a vibrating
// sieve; the bits of a run do not depend on the schedule (same thread count, same bits); and one
// thread and two give the same physics to rounding.
#include "forces/force_field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <tuple>

#include "integrate/fixed_step.hpp"
#include "procedure/packing.hpp"
#include "run/simulation.hpp"
#include "scene/scene.hpp"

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

// Forces from every touching pair and bump through evaluate_contact, fresh histories, dt = 0; with
// `pairs` and `bumps`, from those listed only (a list that misses a touching contact differs).
Forces reference(const Bed& b, double t, const std::vector<IndexPair>* pairs = nullptr,
                 const std::vector<IndexPair>* bumps = nullptr) {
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
  for (const IndexPair& p : pairs ? *pairs : brute_force_pairs(b.state, b.particles, b.model.box, 0.0)) {
    Vec3 d = x.col(p.j) - x.col(p.i);
    b.model.box.min_image(d);
    if (d.norm() >= R[p.i] + R[p.j]) continue;
    ContactGeometry g;
    g.n = d.normalized();
    g.overlap = R[p.i] + R[p.j] - d.norm();
    g.v = v.col(p.i) - v.col(p.j) + (R[p.i] * w.col(p.i) + R[p.j] * w.col(p.j)).cross(g.n);
    g.m_eff = m[p.i] * m[p.j] / (m[p.i] + m[p.j]);
    add(p.i, g, R[p.i], p.j, R[p.j]);
  }
  const SieveMesh sv = b.model.sieve ? *b.model.sieve : SieveMesh{};
  const double rb = 0.5 * sv.bump_diameter;
  const std::vector<Vec3> centres = b.model.sieve ? sv.centres() : std::vector<Vec3>{};
  std::vector<IndexPair> all_bumps;
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < static_cast<int>(centres.size()); ++c) all_bumps.push_back({i, c, 0});
  for (const IndexPair& ib : bumps ? *bumps : all_bumps) {
    const int i = ib.i;
    const Vec3& c = centres[ib.j];
    {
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

// The same forces bit for bit: a list that holds every touching pair sums them in key order, as
// the all-pairs reference does; a missed contact would be off by its whole force.
void expect_same(const Forces& a, const Forces& b) {
  ASSERT_EQ(a.force.size(), b.force.size());
  for (std::size_t k = 0; k < a.force.size(); ++k) {
    EXPECT_EQ(a.force[k], b.force[k]) << k;
    EXPECT_EQ(a.torque[k], b.torque[k]) << k;
  }
}

void translate(State& s, const Vec3& by) {
  for (std::size_t i = 0; i < s.size(); ++i) s.pos().col(i) += by;
}

// Issue 15, item 3: the force loop evaluates the law only for the pairs and bumps its first pass
// keeps. A contact that ends while still listed (within the skin) must have its history reset at
// once, as the one-pass loop did, and so must a touching history restored into a listed contact
// that no longer touches (a checkpoint's); a loop that kept only touching contacts would leave
// both histories touching, and the next contact would start from their α_max and spring.
TEST(ForceField, EndedContactWithinTheSkinIsReset) {
  Bed b = make_bed(true, 2);
  b.model.gravity.reset();
  ForceField dyn(b.model, b.particles, NeighborSettings{});
  const double r0 = b.particles.radius[0], r1 = b.particles.radius[1], rb = dyn.bump_radius();
  const Vec3 c = dyn.bump_centres()[0];
  // Sphere 0 on bump 0 and sphere 1 on sphere 0, each 1 % of r0 deep; the skin is 0.2·min R.
  const double gap = 0.01 * r0, lift = 0.05 * std::min(r0, r1);
  b.state.pos().col(0) = c + Vec3(0, r0 + rb - gap, 0);
  b.state.pos().col(1) = b.state.pos().col(0) + Vec3(0, r0 + r1 - gap, 0);
  b.state.vel().setZero();
  b.state.omega().setZero();
  dyn.rebuild_neighbors(b.state, 0.0);
  Forces f;
  dyn.evaluate(0.0, 0.0, 1e-6, b.state, f);
  ASSERT_EQ(dyn.pairs().size(), 1u);
  ASSERT_GE(dyn.bumps().size(), 1u);
  auto touching = [&] {
    int k = 0;
    for (const ContactHistory& h : dyn.pair_history()) k += h.touching;
    for (const ContactHistory& h : dyn.bump_history()) k += h.touching;
    return k;
  };
  ASSERT_EQ(touching(), 2) << "the pair and the bump touch";
  const ContactHistory touched_pair = dyn.pair_history()[0];
  // Lift both spheres apart by less than the skin (no rebuild: the lists still hold them).
  b.state.pos().col(0) += Vec3(0, lift, 0);
  b.state.pos().col(1) += Vec3(0, 3 * lift, 0);
  ASSERT_FALSE(dyn.maintain_neighbors(b.state, 1e-6, 1e-6));
  dyn.evaluate(1e-6, 1e-6, 1e-6, b.state, f);
  ASSERT_EQ(dyn.pairs().size(), 1u);
  EXPECT_EQ(touching(), 0);
  EXPECT_EQ(dyn.pair_history()[0].alpha_max, 0.0);
  // A restored touching history on the listed, separated pair: reset at the next evaluation.
  std::vector<uint64_t> pk{dyn.pairs()[0].key}, bk;
  std::vector<ContactHistory> ph{touched_pair}, bh;
  dyn.restore_histories(pk, ph, bk, bh, dyn.wall_history());
  ASSERT_EQ(touching(), 1);
  dyn.evaluate(2e-6, 2e-6, 1e-6, b.state, f);
  EXPECT_EQ(touching(), 0);
  EXPECT_EQ(dyn.pair_history()[0].alpha_max, 0.0);
}

// Issue 15, item 2: a uniform translation moves no pair closer, so it does not invalidate the
// pair list (the old rule rebuilt once any sphere had moved skin/2).
TEST(ForceField, TranslatedBedKeepsItsLists) {
  Bed b = make_bed(true);
  b.model.sieve.reset();
  ForceField dyn(b.model, b.particles, NeighborSettings{});
  dyn.rebuild_neighbors(b.state, 0.0);
  ASSERT_EQ(dyn.rebuilds(), 1);
  const double skin = dyn.skin();
  for (int k = 1; k <= 5; ++k) {
    translate(b.state, Vec3(3.0, -5.0, 2.0) * skin);  // 6.2 skin each time
    EXPECT_FALSE(dyn.maintain_neighbors(b.state, 0.0, 1e-6)) << k;
    expect_same(reference(b, 0.0, &dyn.pairs()), reference(b, 0.0));
  }
  EXPECT_EQ(dyn.rebuilds(), 1);
  // One sphere may use the whole skin while the others stay (a1 + a2 = its displacement); beyond
  // it, or with two spheres each a little over skin/2 (in any directions), a pair may close.
  auto rebuilds_after = [&](const std::vector<std::pair<int, Vec3>>& moves) {
    ForceField f(b.model, b.particles, NeighborSettings{});
    State s = b.state;
    f.rebuild_neighbors(s, 0.0);
    for (const auto& [i, by] : moves) s.pos().col(i) += by;
    return f.maintain_neighbors(s, 0.0, 1e-6);
  };
  EXPECT_FALSE(rebuilds_after({{7, Vec3(0.99 * skin, 0, 0)}}));
  EXPECT_TRUE(rebuilds_after({{7, Vec3(1.01 * skin, 0, 0)}}));
  EXPECT_TRUE(rebuilds_after({{7, Vec3(0.51 * skin, 0, 0)}, {9, Vec3(0, 0, -0.51 * skin)}}));
}

// A bed riding the vibrating mesh (every sphere moved by the mesh's displacement) keeps both
// lists over a period; the same bed shifted against a resting mesh by more than the bump list's
// margin (skin + the mesh's excursion) rebuilds.
TEST(ForceField, BedRidingTheMeshKeepsItsLists) {
  Bed b = make_bed(true);
  ForceField dyn(b.model, b.particles, NeighborSettings{});
  dyn.rebuild_neighbors(b.state, 0.0);
  const State start = b.state;
  const BoundaryMotion& m = b.model.sieve->motion;
  ASSERT_GT(m.max_excursion(), dyn.skin());  // the old rule rebuilt here: 2 A > skin/2
  for (int k = 1; k <= 20; ++k) {
    const double t = k * 0.05 / 100.0;  // 20 points of the 100 Hz period
    b.state = start;
    translate(b.state, m.displacement(t));
    EXPECT_FALSE(dyn.maintain_neighbors(b.state, t, 1e-6)) << t;
    expect_same(reference(b, t, &dyn.pairs(), &dyn.bumps()), reference(b, t));
  }
  EXPECT_EQ(dyn.rebuilds(), 1);
  b.state = start;
  translate(b.state, Vec3(0, 1.01 * (dyn.skin() + m.max_excursion()), 0));
  EXPECT_TRUE(dyn.maintain_neighbors(b.state, 0.0, 1e-6));
}

// The relative criterion keeps the lists valid: a dense bed over the vibrating mesh, stepped
// through a period of it, has at every check the same touching pairs and bumps in its lists as
// the all-pairs search finds (forces equal bit for bit), while its lists outlive many steps.
TEST(ForceField, ListsStayValidOnAVibratedBed) {
  // make_bed's spheres on a jittered lattice (gaps 0.2–3.5 mm, speeds ±0.6 m/s): they collide
  // with each other and the mesh within the period, without make_bed's explosive overlaps.
  Bed b = make_bed(true, 320);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 320; ++i) {
    const int a = i % 4, c = (i / 4) % 4, layer = i / 16;
    b.state.pos().col(i) = Vec3(0.0125 * (a + 0.5), 0.008 + 0.0112 * layer, 0.0125 * (c + 0.5)) +
                           0.0004 * Vec3(u(rng), u(rng), u(rng));
    b.state.vel().col(i) = 0.6 * Vec3(u(rng), u(rng), u(rng));
  }
  ForceField dyn(b.model, b.particles, NeighborSettings{});
  dyn.rebuild_neighbors(b.state, 0.0);
  FixedStep fs(Scheme::velocity_verlet, 2e-6);
  double t = 0;
  EvaluationStats st;
  constexpr int kSteps = 5000;  // 0.01 s: one period of the 100 Hz mesh
  int checks = 0, stale = 0, touching = 0;
  for (int k = 1; k <= kSteps; ++k) {
    fs.step(dyn, b.state, t, st);
    if (k % 100 != 0) continue;
    ++checks;
    touching += st.contacts;
    stale += dyn.last_rebuild_time() < t - 10 * fs.dt();  // a list kept over 10 steps or more
    expect_same(reference(b, t, &dyn.pairs(), &dyn.bumps()), reference(b, t));
  }
  EXPECT_GT(touching, 5 * checks);   // contacts to miss: pairs and bumps
  EXPECT_GT(dyn.rebuilds(), 2);     // lists rebuilt, then checked again
  EXPECT_GT(stale, checks / 2);     // most checks saw a list that had outlived many steps
}

// Issue 15, item 4: the thesis bed (611 spheres) on two threads, run twice: the same bits.
TEST(ForceField, ThreadedThesisBedSameBits) {
#if !defined(SIEVEDEM_HAVE_OPENMP)
  GTEST_SKIP() << "built without OpenMP: every thread count runs one thread";
#endif
  auto run_bed = [](int threads) {
    const std::string scene = std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/thesis-sieve.toml";
    Scene sc = load_scene(scene);
    install_packing(sc, read_packing(std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/" + sc.packing, sc, 0));
    Simulation sim(sc);
    sim.dynamics().set_threads(threads);
    sim.dynamics().rebuild_neighbors(sim.state(), sim.time());
    EXPECT_EQ(sim.dynamics().threads(), threads);
    // 600 steps from the packing at rest, rebuilt halfway (as a sphere's removal rebuilds): the
    // plan of a rebuilt list is part of the claim (a bed at rest keeps its first list longer).
    sim.run_until(300 * sim.dt(), 0.0, nullptr);
    sim.dynamics().rebuild_neighbors(sim.state(), sim.time());
    sim.run_until(600 * sim.dt(), 0.0, nullptr);
    return sim.state().data();
  };
  const auto a = run_bed(2), b = run_bed(2);
  EXPECT_TRUE(a == b);
  const auto c = run_bed(1);
  double worst = 0;
  for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, std::abs(a[k] - c[k]));
  // Summation order only: one reordered sum differs in the last bits (1e-16 relative), grown by the
  // bed's chaos over the steps; different physics would differ at the scale of the state itself
  // (positions 1e-2 m, speeds 1 m/s, spins 1e2 rad/s).
  EXPECT_LT(worst, 1e-6);
}

// The spatial sort (ForceField::sort_particles): reordering the arrays changes the physics only by
// rounding. The dense bed is stepped once with a sort and once without from the same state; the
// forces, keyed by id, agree within the rounding of sums taken in another order (so the histories,
// tangential springs, slip directions and τ*, were carried to the right pairs, the right way
// round), and the step's stats name the same particles.
void expect_sort_changes_only_rounding(bool hooke, Scheme scheme) {
  const Bed b = make_bed(hooke);
  const double dt = 0.05 * stability_bound(b.model, b.particles).dt_max;
  ForceField ff(b.model, b.particles, NeighborSettings{});
  State s = b.state;
  double t = 0;
  ff.rebuild_neighbors(s, t);
  FixedStep fs(scheme, dt);
  EvaluationStats st;
  // 200 steps unsorted: the contacts build tangential histories (and sliding ones, slip directions).
  for (int k = 0; k < 200; ++k) fs.step(ff, s, t, st);
  ff.set_sort_interval(dt);  // every rebuild from now on sorts
  for (int k = 0; k < 2000 && ff.sorts() == 0; ++k) {
    ForceField ff0 = ff;
    State s0 = s;
    FixedStep fs0 = fs;
    double t0 = t;
    EvaluationStats st0;
    fs.step(ff, s, t, st);
    if (ff.sorts() == 0) continue;
    ff0.set_sort_interval(0);
    fs0.step(ff0, s0, t0, st0);
    ASSERT_EQ(t, t0);

    const Particles& p = ff.particles();
    const Particles& p0 = ff0.particles();
    ASSERT_EQ(p.size(), p0.size());
    std::map<int64_t, int> at0;
    for (std::size_t i = 0; i < p0.size(); ++i) at0[p0.id[i]] = static_cast<int>(i);
    int moved = 0;
    for (std::size_t i = 0; i < p.size(); ++i) moved += at0.at(p.id[i]) != static_cast<int>(i);
    EXPECT_GT(moved, 0) << "the sort left every particle in place";
    for (std::size_t i = 1; i < p.size(); ++i) ASSERT_LT(p.rank[i - 1], p.rank[i]);

    // What each particle's force and torque sum: its touching contacts (the unsorted run's,
    // recomputed from copies of their histories) and its weight. A sum of m terms taken in
    // another order differs by at most 2(m−1)·u·Σ|terms|; a swapped pair's law sees negated
    // inputs, which IEEE arithmetic rounds alike, so its force is −f to within an ulp or two
    // (a margin of 2 in the bound). A history carried with the wrong orientation would be off
    // by its tangential force, a sizeable part of Σ|f|.
    const std::size_t n = p0.size();
    std::vector<double> sum_f(n, 0.0), sum_t(n, 0.0);
    std::vector<int> terms(n, 1);
    const double g = b.model.gravity->norm();
    for (std::size_t i = 0; i < n; ++i) sum_f[i] = p0.mass[i] * g;
    for (const ContactReport& c : ff0.touching_contacts(t0, s0)) {
      const double f = c.force.norm();
      sum_f[c.i] += f, sum_t[c.i] += p0.radius[c.i] * f, ++terms[c.i];
      if (c.kind == ContactEvent::pair) sum_f[c.j] += f, sum_t[c.j] += p0.radius[c.j] * f, ++terms[c.j];
    }
    const double u = std::numeric_limits<double>::epsilon() / 2;
    const Forces& F = fs.last_forces();
    const Forces& F0 = fs0.last_forces();
    double worst = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const int i0 = at0.at(p.id[i]);
      const double bound_f = 4.0 * terms[i0] * u * sum_f[i0], bound_t = 4.0 * terms[i0] * u * sum_t[i0];
      for (int c = 0; c < 3; ++c) {
        const double df = std::abs(F.force[3 * i + c] - F0.force[3 * i0 + c]);
        const double dq = std::abs(F.torque[3 * i + c] - F0.torque[3 * i0 + c]);
        ASSERT_LE(df, bound_f) << "force of id " << p.id[i] << " component " << c;
        ASSERT_LE(dq, bound_t) << "torque of id " << p.id[i] << " component " << c;
        if (sum_f[i0] > 0) worst = std::max(worst, df / sum_f[i0]);
      }
      // Velocity Verlet's second half kick uses these forces; positions moved before the sort.
      for (int c = 0; c < 3; ++c) ASSERT_EQ(s.pos()(c, i), s0.pos()(c, i0));
    }
    int contacts = 0;
    for (int m : terms) contacts += m - 1;
    EXPECT_GT(contacts, static_cast<int>(n)) << "a dense bed: sums of several contacts";
    std::cout << "sorted " << moved << " of " << n << " particles, " << contacts
              << " contact ends; worst |dF|/sum|f| " << worst << "\n";

    // The step's stats, renumbered: the same contacts and the same deepest pair, named by id.
    EXPECT_EQ(st.contacts, st0.contacts);
    EXPECT_NEAR(st.elastic_energy, st0.elastic_energy, 64 * u * st0.elastic_energy);
    const OverlapKindStats& o = st.overlap[ContactEvent::pair];
    const OverlapKindStats& o0 = st0.overlap[ContactEvent::pair];
    ASSERT_GE(o.particle, 0);
    const std::pair<int64_t, int64_t> deepest{std::min(p.id[o.particle], p.id[o.partner]), std::max(p.id[o.particle], p.id[o.partner])};
    const std::pair<int64_t, int64_t> deepest0{std::min(p0.id[o0.particle], p0.id[o0.partner]), std::max(p0.id[o0.particle], p0.id[o0.partner])};
    EXPECT_EQ(deepest, deepest0);
    // Contacts that began at this step, as (kind, id, id or bump/wall index), in any order.
    auto began = [](const EvaluationStats& e, const Particles& q) {
      std::multiset<std::tuple<int, int64_t, int64_t>> out;
      for (const ContactEvent& c : e.started) {
        int64_t a = q.id[c.i], b = c.kind == ContactEvent::pair ? q.id[c.j] : c.j;
        if (c.kind == ContactEvent::pair && a > b) std::swap(a, b);
        out.insert({static_cast<int>(c.kind), a, b});
      }
      return out;
    };
    EXPECT_EQ(began(st, p), began(st0, p0));
    return;
  }
  FAIL() << "no sort within 2000 steps";
}


TEST(ForceField, SortChangesOnlyRoundingWaltonBraunVerlet) { expect_sort_changes_only_rounding(false, Scheme::velocity_verlet); }
TEST(ForceField, SortChangesOnlyRoundingHookeVerlet) { expect_sort_changes_only_rounding(true, Scheme::velocity_verlet); }
TEST(ForceField, SortChangesOnlyRoundingWaltonBraunEuler) { expect_sort_changes_only_rounding(false, Scheme::symplectic_euler); }

}  // namespace
}  // namespace sievedem
