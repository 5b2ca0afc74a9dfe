// The continuous feed of an inclined deck (procedure/feed.hpp) on real runs, and what [deck] does to
// a run: tilted gravity and the discharge end (run/simulation.hpp).
#include "procedure/feed.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "core/constants.hpp"
#include "scene/scene.hpp"
#include "../scene/deck_scene_util.hpp"

namespace sievedem {
namespace {

constexpr double kDensity = 1200.0;  // kg/m³

std::string deck_scene(const std::string& deck, const std::string& rest, const std::string& motion) {
  return inclined_deck_scene(motion, deck, R"([integrator]
kind = "fixed"
scheme = "velocity_verlet"
steps_per_collision = 25
)" + rest);
}

const char* const kShaking = "motion = { velocity_amplitude = [0.2, 0.3836, 0.0], frequency = [122.1, 122.1, 0.0] }";

double sphere_mass(double d) { return kDensity * kPi / 6 * d * d * d; }

// A fed run of `duration` s with the scene's own spheres `particles`; `each_step` sees the
// simulation and the feed after every step's insertions.
struct FedRun {
  Scene sc;
  std::unique_ptr<Simulation> sim;
  std::unique_ptr<Feed> feed;
  std::vector<Simulation::Passed> passed;
};

template <class F>
FedRun fed_run(double duration, const std::string& particles, F each_step) {
  FedRun r;
  r.sc = parse_scene(deck_scene("inclination = 10.0\napertures_along = 8",
                                "[feed]\nrate = 0.1\nlength = 0.04\nheights = [0.01, 0.08]\n"
                                "diameters = [0.006, 0.012]\nmass_fractions = [0.5, 0.5]\nseed = 3\n\n[run]\nduration = " +
                                    std::to_string(duration) + "\n" + particles,
                                kShaking),
                     "t.toml");
  r.sim = std::make_unique<Simulation>(r.sc);
  r.feed = std::make_unique<Feed>(r.sc, *r.sim);
  r.feed->step(*r.sim);
  each_step(*r.sim, *r.feed);
  r.sim->set_feed([&r, each_step](Simulation& s) {
    r.feed->step(s);
    each_step(s, *r.feed);
  });
  r.sim->run_until(duration, 0.0, nullptr);
  r.passed = r.sim->take_passages();
  return r;
}

TEST(Feed, MassFedStaysWithinOneSphereAboveRateTimesTime) {
  // After every step: rate·t < M(t) <= rate·t + m_max (feed.hpp), M the mass inserted by t and
  // m_max the heaviest sphere (12 mm). The upper bound's slack is the rounding of the sum M
  // (one addition past rate·t: a relative 1e-12 is far above it and far below m_max/M ~ 0.1).
  const double rate = 0.1, m_max = sphere_mass(0.012);
  long steps = 0, low = 0, high = 0;
  const FedRun r = fed_run(0.03, "", [&](const Simulation& s, const Feed& f) {
    ++steps;
    const double t = s.time(), m = f.mass_fed();
    low += !(rate * t < m);
    high += !(m <= rate * t + m_max + 1e-12 * m);
  });
  EXPECT_GT(steps, 1000);
  EXPECT_EQ(low, 0);
  EXPECT_EQ(high, 0);
  // The run inserted spheres of both sizes, all of them placed: rate·duration / the mean mass.
  int small = 0, large = 0;
  for (const Feed::Record& rec : r.feed->fed()) (rec.diameter < 0.009 ? small : large)++;
  EXPECT_GT(small, 0);
  EXPECT_GT(large, 0);
}

TEST(Feed, EverySphereIsFedPassedDischargedOrOnTheDeck) {
  // Two of the scene's own spheres, one dropped through the centre of an aperture (6 mm on
  // S2 = 10.8 mm: 2.4 mm clear of the bumps, the mesh moves 0.3 mm along x) and one sent down the
  // deck past x = L = 0.08 m, so that both ways out are taken; the rest are fed.
  const std::string own =
      "[[particle]]\ndiameter = 0.006\nposition = [0.045, 0.01, 0.005]\nvelocity = [0.0, -1.0, 0.0]\n"
      "[[particle]]\ndiameter = 0.012\nposition = [0.07, 0.012, 0.015]\nvelocity = [1.5, 0.0, 0.0]\n";
  FedRun r = fed_run(0.06, own, [](const Simulation&, const Feed&) {});
  const Feed& f = *r.feed;
  const Simulation& sim = *r.sim;
  // By counting: fed + initial = passed + discharged + on the deck, exactly.
  EXPECT_EQ(f.fed().size() + 2, r.passed.size() + f.discharged().size() + sim.state().size());
  ASSERT_GE(r.passed.size(), 1u);
  ASSERT_GE(f.discharged().size(), 1u);
  // By mass, with each sphere's mass by id: to the rounding of sums of ~100 terms.
  std::map<int64_t, double> mass;
  const Particles& own_p = r.sc.particles;
  ASSERT_EQ(own_p.size(), 2u);
  for (std::size_t i = 0; i < own_p.size(); ++i) mass[own_p.id[i]] = own_p.mass[i];
  for (const Feed::Record& rec : f.fed()) mass[rec.id] = rec.mass;
  ASSERT_EQ(mass.size(), f.fed().size() + 2);  // ids never reused
  double in = f.mass_fed() + f.initial_mass(), out = 0;
  for (const auto& p : r.passed) out += mass.at(p.id);
  for (const auto& p : f.discharged()) out += mass.at(p.id);
  for (std::size_t i = 0; i < sim.state().size(); ++i) out += mass.at(sim.dynamics().particles().id[i]);
  EXPECT_NEAR(in, out, 1e-12 * in);
  EXPECT_NEAR(f.initial_mass(), sphere_mass(0.006) + sphere_mass(0.012), 1e-15);
  // The discharged one left past L; the passed ones left below the mesh plane.
  for (const auto& p : f.discharged()) EXPECT_GT(p.position.x(), 0.08);
  for (const auto& p : r.passed) EXPECT_LT(p.position.y(), 0.0);
}

TEST(Deck, ASphereFallsWithTheTiltedGravity) {
  // One sphere far above a still deck at θ = 20°: x(t) = x0 + ½ g sinθ t², y(t) = y0 − ½ g cosθ t².
  // Velocity Verlet integrates a constant force exactly, so only rounding (~1e-16 m per step over
  // ~4e4 steps) separates it from the law: 1e-10 m, while a wrong tilt (sin ↔ cos, or the sign)
  // is off by centimetres.
  const Scene sc = parse_scene(
      deck_scene("inclination = 20.0\napertures_along = 8", "[run]\nduration = 0.1\n"
                 "[[particle]]\ndiameter = 0.006\nposition = [0.01, 0.2, 0.01]\n", ""),
      "t.toml");
  Simulation sim(sc);
  sim.run_until(0.1, 0.0, nullptr);
  ASSERT_EQ(sim.state().size(), 1u);
  const double t = sim.time(), th = 20.0 * kPi / 180, g = kDefaultGravity;
  EXPECT_NEAR(sim.state().pos()(0, 0), 0.01 + 0.5 * g * std::sin(th) * t * t, 1e-10);
  EXPECT_NEAR(sim.state().pos()(1, 0), 0.2 - 0.5 * g * std::cos(th) * t * t, 1e-10);
  EXPECT_NEAR(sim.state().vel()(0, 0), g * std::sin(th) * t, 1e-10);
  EXPECT_NEAR(sim.state().vel()(1, 0), -g * std::cos(th) * t, 1e-10);
  EXPECT_EQ(sim.state().pos()(2, 0), 0.01);
}

TEST(Deck, TheDischargeEndRemovesSpheresPastL) {
  // A flat deck (θ = 0), no motion: a sphere sliding at 1 m/s from x = 0.075 m crosses L = 0.08 m
  // at t = 5 ms and leaves at the first step end past it; one at rest upstream stays.
  const Scene sc = parse_scene(
      deck_scene("inclination = 0.0\napertures_along = 8",
                 "[run]\nduration = 0.01\n"
                 "[[particle]]\nid = 7\ndiameter = 0.006\nposition = [0.075, 0.05, 0.01]\nvelocity = [1.0, 0.0, 0.0]\n"
                 "[[particle]]\nid = 8\ndiameter = 0.006\nposition = [0.03, 0.05, 0.01]\n",
                 ""),
      "t.toml");
  Simulation sim(sc);
  sim.run_until(0.01, 0.0, nullptr);
  const auto out = sim.take_discharges();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 7);
  EXPECT_GT(out[0].position.x(), 0.08);
  EXPECT_GE(out[0].time, 0.005 - 1e-12);
  EXPECT_LE(out[0].time, 0.005 + sim.dt() + 1e-12);
  ASSERT_EQ(sim.state().size(), 1u);
  EXPECT_EQ(sim.dynamics().particles().id[0], 8);
}

}  // namespace
}  // namespace sievedem
