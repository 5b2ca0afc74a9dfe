// Pours with a size distribution (issue 18 item 1): the draw against its law, number and mass
// fractions, the reader's refusals, the time step from the smallest sphere, and the neighbour list
// against all pairs at size ratio 3.
#include "scene/size_distribution.hpp"

#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "run/simulation.hpp"
#include "scene/scene.hpp"
#include "scene_test_util.hpp"

namespace sievedem {
namespace {

// Kolmogorov–Smirnov statistic D = sup |F_n(d) − F(d)| of a sample against the law s.
double ks_statistic(std::vector<double> d, const SizeDistribution& s) {
  std::sort(d.begin(), d.end());
  const double n = d.size();
  double D = 0;
  for (std::size_t i = 0; i < d.size(); ++i) {
    const double f = size_cdf(s, d[i]);
    D = std::max({D, std::abs((i + 1) / n - f), std::abs(f - i / n)});
  }
  return D;
}

// The asymptotic critical value of D at α = 0.001: c(α)/√n, c = sqrt(−ln(α/2)/2) = 1.9495.
double ks_critical(std::size_t n) { return std::sqrt(-std::log(0.001 / 2) / 2) / std::sqrt(double(n)); }

constexpr int kDraws = 20000;

SizeDistribution lognormal() {
  SizeDistribution s;
  s.law = SizeLaw::lognormal;
  s.median = 0.008, s.geometric_sd = 1.3, s.min = 0.005, s.max = 0.015;  // size ratio 3
  return s;
}

SizeDistribution rosin_rammler() {
  SizeDistribution s;
  s.law = SizeLaw::rosin_rammler;
  s.d63 = 0.009, s.spread = 4, s.min = 0.005, s.max = 0.015;
  return s;
}

TEST(SizeDistribution, TruncatedLawsPassKolmogorovSmirnovAndWrongLawsFail) {
  for (const SizeDistribution& s : {lognormal(), rosin_rammler()}) {
    std::vector<double> d;
    std::vector<int> m;
    draw_diameters(s, 1, kDraws, 0, d, m);
    for (double x : d) ASSERT_TRUE(x >= s.min && x <= s.max) << x;  // truncated, never clamped past the bounds
    // Clamping would pile draws on the bounds: none lies exactly on one.
    EXPECT_EQ(std::count(d.begin(), d.end(), s.min) + std::count(d.begin(), d.end(), s.max), 0);
    EXPECT_LT(ks_statistic(d, s), ks_critical(d.size())) << to_string(s.law);
    // The same sample against a law 5 % wider (or 5 % larger for Rosin–Rammler) must be rejected:
    // the test can fail.
    SizeDistribution wrong = s;
    if (s.law == SizeLaw::lognormal) wrong.geometric_sd *= 1.05;
    else wrong.d63 *= 1.05;
    EXPECT_GT(ks_statistic(d, wrong), ks_critical(d.size())) << to_string(s.law);
    // The untruncated law is also wrong: the bounds cut its tails.
    SizeDistribution whole = s;
    whole.min = 1e-300, whole.max = 1e300;
    if (s.law == SizeLaw::lognormal) EXPECT_GT(ks_statistic(d, whole), ks_critical(d.size()));
  }
}

TEST(SizeDistribution, SameSeedSameDrawOtherSeedOther) {
  std::vector<double> a, b, c;
  std::vector<int> m;
  draw_diameters(lognormal(), 7, 100, 0, a, m);
  draw_diameters(lognormal(), 7, 100, 0, b, m);
  draw_diameters(lognormal(), 8, 100, 0, c, m);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(SizeDistribution, DiscreteCountsWithinTheMultinomialError) {
  SizeDistribution s;
  s.law = SizeLaw::discrete;
  s.diameters = {0.005, 0.01, 0.015};
  s.number_fractions = {0.6, 0.3, 0.1};
  s.materials = {0, 1, 2};
  std::vector<double> d;
  std::vector<int> m;
  draw_diameters(s, 3, kDraws, 0, d, m);
  for (std::size_t k = 0; k < 3; ++k) {
    const double n = std::count(d.begin(), d.end(), s.diameters[k]);
    const double p = s.number_fractions[k];
    // 4 standard deviations of the multinomial count: a false failure once in ~16000 per class.
    EXPECT_NEAR(n, kDraws * p, 4 * std::sqrt(kDraws * p * (1 - p))) << k;
  }
  for (std::size_t i = 0; i < d.size(); ++i)
    EXPECT_EQ(m[i], d[i] == 0.005 ? 0 : d[i] == 0.01 ? 1 : 2);  // each class its own material
}

TEST(SizeDistribution, ClassOfADiameter) {
  const std::vector<double> e = discrete_edges({0.004, 0.009});
  ASSERT_EQ(e.size(), 3u);
  EXPECT_DOUBLE_EQ(e[1], 0.006);  // geometric mean
  EXPECT_EQ(size_class(e, 0.004), 0);
  EXPECT_EQ(size_class(e, 0.009), 1);
  EXPECT_EQ(size_class(e, 0.0039), -1);
  EXPECT_EQ(size_class(e, 0.0091), -1);
  EXPECT_EQ(size_class(discrete_edges({0.01}), 0.01), 0);
}

// The sieve, two materials, a pour section to fill in.
std::string scene(const std::string& pour) {
  return R"(
gravity = [0.0, -9.81, 0.0]
[[material]]
name = "acrylic"
density = 1200.0
stiffness = 1.55e5
restitution = 0.9
friction = 0.5
[[material]]
name = "steel"
density = 7800.0
stiffness = 1.55e5
restitution = 0.9
friction = 0.5
[sieve]
lattice = "rectangular"
pitch = 0.01
apertures = 6
aperture = 0.0108
material = "acrylic"
motion = { velocity_amplitude = [0.0, 0.3, 0.0], frequency = [0.0, 100.0, 0.0] }
[pour]
count = 300
seed = 5
)" + pour + R"(
[integrator]
steps_per_collision = 25
[run]
duration = 0.1
)";
}

TEST(SizeDistribution, MassFractionsGiveTheirNumberFractions) {
  const Scene sc = parse_scene(scene("diameters = [0.005, 0.01]\nmass_fractions = [0.5, 0.5]\nmaterials = [\"acrylic\", \"steel\"]"),
                               "t.toml");
  const PourSettings& p = *sc.pour;
  ASSERT_EQ(p.diameters.size(), 300u);
  // w_k = n_k m_k / Σ n_j m_j: n_k ∝ w_k / (ρ_k d_k³) = 0.5/(1200·0.005³) : 0.5/(7800·0.01³) = 52 : 1.
  const double r = (0.5 / (1200 * std::pow(0.005, 3))) / (0.5 / (7800 * std::pow(0.01, 3)));
  EXPECT_NEAR(p.size.number_fractions[0], r / (1 + r), 1e-12);
  // The realised mass fractions within the multinomial error: the count of class 1 (N p, σ = √(N p (1−p)))
  // within 4 σ, and its mass fraction from the realised counts.
  const double n1 = std::count(p.diameters.begin(), p.diameters.end(), 0.01), n0 = 300 - n1;
  const double q = 1 / (1 + r);
  EXPECT_NEAR(n1, 300 * q, 4 * std::sqrt(300 * q * (1 - q)));
  for (std::size_t i = 0; i < p.diameters.size(); ++i) EXPECT_EQ(p.materials[i], p.diameters[i] == 0.01 ? 1 : 0);
  // σ (the hold-up's reference) is the number-mean diameter of the draw.
  EXPECT_NEAR(p.diameter, (n0 * 0.005 + n1 * 0.01) / 300, 1e-15);
  // The pour's closed-mesh aperture is below the smallest diameter: 0.9 of it.
  EXPECT_DOUBLE_EQ(p.aperture, 0.9 * 0.005);
}

// The dt the pour runs with: its spheres installed (pour.cpp's install_particles), or, for one
// diameter, one of them.
double pour_dt(const Scene& sc) {
  Scene t = sc;
  Particles p;
  const PourSettings& ps = *sc.pour;
  if (!ps.polydisperse()) p.add(0, ps.material, ps.diameter, sc.model.materials[ps.material].density);
  for (std::size_t i = 0; i < ps.diameters.size(); ++i)
    p.add(i, ps.materials[i], ps.diameters[i], sc.model.materials[ps.materials[i]].density);
  install_particles(t, p, State(p.size()));
  return t.integrator.dt;
}

// What `info` and the reader's checks resolve dt on: pour_trial_particle.
double trial_dt(const Scene& sc) {
  Scene t = sc;
  Particles p;
  pour_trial_particle(*sc.pour, sc.model, p);
  install_particles(t, p, State(1));
  return t.integrator.dt;
}

TEST(SizeDistribution, TimeStepFollowsTheLightestSphere) {
  // Size ratio 3: the dt of a distribution is the dt of a pour of its lightest sphere alone.
  const Scene poly = parse_scene(scene("distribution = { kind = \"lognormal\", median = 0.008, geometric_sd = 1.3, min = 0.005, max = 0.015 }"),
                                 "t.toml");
  const double dmin = poly.pour->min_diameter();
  EXPECT_GE(dmin, 0.005);
  const Scene mono = parse_scene(scene(fmt::format("diameter = {}", dmin)), "t.toml");
  ASSERT_GT(pour_dt(mono), 0.0);
  EXPECT_EQ(pour_dt(poly), pour_dt(mono));
  EXPECT_EQ(trial_dt(poly), pour_dt(poly));
  const Scene big = parse_scene(scene(fmt::format("diameter = {}", poly.pour->max_diameter())), "t.toml");
  EXPECT_LT(pour_dt(poly), pour_dt(big));
  // Two materials: the lightest sphere, not the smallest, sets it: 6 mm acrylic (1.36e-4 kg) is
  // lighter than 5 mm steel (5.1e-4 kg).
  const Scene two = parse_scene(scene("diameters = [0.005, 0.006]\nnumber_fractions = [0.5, 0.5]\nmaterials = [\"steel\", \"acrylic\"]"),
                                "t.toml");
  const Scene acrylic6 = parse_scene(scene("diameter = 0.006"), "t.toml");
  EXPECT_EQ(pour_dt(two), pour_dt(acrylic6));
  EXPECT_EQ(trial_dt(two), pour_dt(acrylic6));
}

TEST(SizeDistribution, InfoPrintsTheRealisedClasses) {
  const Scene sc = parse_scene(scene("diameters = [0.005, 0.01]\nnumber_fractions = [0.75, 0.25]"), "t.toml");
  const std::string text = describe(sc);
  EXPECT_NE(text.find("discrete size distribution, diameters 0.005 .. 0.01 m"), std::string::npos) << text;
  EXPECT_NE(text.find("realised size classes"), std::string::npos) << text;
}

// A pour scene with an explicit dt has no sphere yet: info must resolve n, t_c and the bounds on
// the pour's lightest sphere as it does for steps_per_collision (it printed "n = 0 … t_c = 0 s").
TEST(SizeDistribution, InfoResolvesAnExplicitDtOnThePoursSphere) {
  const Scene by_n = parse_scene(scene("diameter = 0.006"), "t.toml");
  const double dt = pour_dt(by_n);  // t_c / 25 of the 6 mm sphere
  ASSERT_GT(dt, 0.0);
  std::string text = scene("diameter = 0.006");
  const std::string key = "steps_per_collision = 25";
  text.replace(text.find(key), key.size(), fmt::format("dt = {:.17g}", dt));
  const std::string info = describe(parse_scene(text, "t.toml"));
  EXPECT_NE(info.find("n = 25 steps per collision"), std::string::npos) << info;
  EXPECT_EQ(info.find("t_c = 0 s"), std::string::npos) << info;
}

TEST(SizeDistribution, ReaderRefusals) {
  using scene_test::refusal;
  struct Case {
    std::string pour, key;
  };
  const Case cases[] = {
      {"diameter = 0.01\ndiameters = [0.005, 0.01]\nnumber_fractions = [0.5, 0.5]", "pour.diameters"},
      {"", "pour.diameter"},
      {"diameters = [0.005, 0.01]", "pour.diameters"},  // no fractions
      {"diameters = [0.005, 0.01]\nnumber_fractions = [0.5, 0.4]", "pour.number_fractions"},  // sum 0.9
      {"diameters = [0.005, 0.01]\nnumber_fractions = [1.0]", "pour.number_fractions"},
      {"diameters = [0.01, 0.005]\nnumber_fractions = [0.5, 0.5]", "pour.diameters"},  // not increasing
      {"diameters = [0.005, 0.01]\nnumber_fractions = [0.5, 0.5]\nmass_fractions = [0.5, 0.5]", "pour.number_fractions"},
      {"diameters = [0.005, 0.01]\nnumber_fractions = [0.5, 0.5]\nmaterials = [\"glass\", \"steel\"]", "pour.materials"},
      {"diameter = 0.01\nmass_fractions = [1.0]", "pour.mass_fractions"},
      {"diameters = [0.005, 0.01]\nnumber_fractions = [0.5, 0.5]\nclasses = [0.004, 0.02]", "pour.classes"},
      {"distribution = { kind = \"normal\", median = 0.008, geometric_sd = 1.3, min = 0.005, max = 0.015 }",
       "pour.distribution.kind"},
      {"distribution = { kind = \"lognormal\", median = 0.008, geometric_sd = 1.0, min = 0.005, max = 0.015 }",
       "pour.distribution.geometric_sd"},
      {"distribution = { kind = \"lognormal\", median = 0.008, geometric_sd = 1.3, min = 0.005, max = 0.005 }",
       "pour.distribution.max"},
      {"distribution = { kind = \"lognormal\", median = 0.008, geometric_sd = 1.3, max = 0.015 }", "pour.distribution.min"},
      {"distribution = { kind = \"lognormal\", median = 0.008, geometric_sd = 1.01, min = 0.012, max = 0.015 }",
       "pour.distribution.min"},  // the bounds hold < 1e-3 of the law
      {"distribution = { kind = \"rosin_rammler\", d63 = 0.009, spread = 4, min = 0.005, max = 0.015, sd = 2 }",
       "pour.distribution.sd"},
      {"distribution = { kind = \"rosin_rammler\", d63 = 0.009, spread = 4, min = 0.005, max = 0.015 }\nclasses = [0.006, 0.015]",
       "pour.classes"},  // does not cover min
      {"distribution = { kind = \"rosin_rammler\", d63 = 0.009, spread = 4, min = 0.005, max = 0.015 }\nclasses = [0.005, 0.01, 0.009, 0.015]",
       "pour.classes"},
      {"diameters = [0.005, 0.01]\nnumber_fractions = [0.5, 0.5]\naperture = 0.006", "pour.aperture"},  // not below the smallest
  };
  for (const Case& c : cases) {
    const SceneError e = refusal(scene(c.pour));
    EXPECT_EQ(e.key(), c.key) << c.pour << "\n" << e.what();
  }
  // The thesis's motion parameters scale with one σ.
  std::string text = scene("diameters = [0.005, 0.01]\nnumber_fractions = [0.5, 0.5]");
  text.replace(text.find("motion = {"), text.find('\n', text.find("motion = {")) - text.find("motion = {"),
               "motion = { alpha = 0.5, vn2 = 3.0, gamma = 30.0 }");
  EXPECT_EQ(refusal(text).key(), "sieve.motion.alpha");
}

TEST(SizeDistribution, NeighbourListEqualsAllPairsAtSizeRatioThree) {
  // A size-ratio-3 bed (lognormal on [5, 15] mm) placed at random in the cell with random
  // velocities, integrated 3000 steps with the cell list and with the all-pairs search: the same
  // contacts in the same order give the same forces, so the states agree bit for bit.
  Scene sc = parse_scene(scene("distribution = { kind = \"lognormal\", median = 0.008, geometric_sd = 1.3, min = 0.005, max = 0.015 }"),
                         "t.toml");
  const PourSettings& p = *sc.pour;
  Particles parts;
  State s(p.count);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  // A lattice of pitch 15.5 mm (clear of the largest sphere), 3 × 3 per layer in the 60 mm cell,
  // velocities up to 1 m/s: neighbours of unequal sizes meet within a few hundred steps.
  const double pitch = 0.0155;
  for (int i = 0; i < p.count; ++i) {
    parts.add(i, p.materials[i], p.diameters[i], sc.model.materials[p.materials[i]].density);
    s.pos().col(i) = Vec3(sc.model.box.lo[0] + pitch * (0.6 + i % 3), 0.02 + pitch * (i / 9),
                          sc.model.box.lo[2] + pitch * (0.6 + (i / 3) % 3));
    s.vel().col(i) = 2.0 * Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
  }
  auto run = [&](bool brute) {
    Scene a = sc;
    a.neighbor.brute_force = brute;
    install_particles(a, parts, s);
    Simulation sim(a);
    sim.run_until(3000 * sim.dt(), 0.0, nullptr);
    EXPECT_GT(sim.integrator().counters().neighbor_rebuilds, 1);
    return sim.state();
  };
  const State cells = run(false), all = run(true);
  ASSERT_EQ(cells.size(), all.size());
  int differ = 0;
  for (std::size_t i = 0; i < cells.size(); ++i)
    for (int k = 0; k < 3; ++k)
      differ += cells.pos()(k, i) != all.pos()(k, i) || cells.vel()(k, i) != all.vel()(k, i);
  EXPECT_EQ(differ, 0);
}

}  // namespace
}  // namespace sievedem
