// The numerical watchdog: each fault stops the run with a message naming the time, the step, the
// particle and the value; the run loop writes the state it reached beside the last good checkpoint.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "integrate/fixed_step.hpp"
#include "io/checkpoint.hpp"
#include "procedure/packing.hpp"
#include "run/simulation.hpp"

namespace sievedem {
namespace {

namespace fs = std::filesystem;

// Two acrylic spheres 20 µm apart closing at 2·v; no gravity, no walls.
std::string two_spheres(double v, const std::string& extra = "") {
  return R"(
[[material]]
name = "a"
density = 1200.0
stiffness = 1.55e5
restitution = 0.9

[[particle]]
diameter = 0.01
position = [-0.00501, 0.0, 0.0]
velocity = [)" + std::to_string(v) + R"(, 0.0, 0.0]

[[particle]]
diameter = 0.01
position = [0.00501, 0.0, 0.0]
velocity = [)" + std::to_string(-v) + R"(, 0.0, 0.0]

[integrator]
steps_per_collision = 50

[run]
duration = 0.001
)" + extra;
}

NumericalFault run_to_fault(Simulation& sim, double t_end) {
  try {
    sim.run_until(t_end, 0.0, nullptr);
  } catch (const NumericalFault& f) {
    return f;
  }
  ADD_FAILURE() << "no fault up to t = " << t_end << " s";
  return NumericalFault("none", 0, 0);
}

void expect_names(const NumericalFault& f, const std::vector<std::string>& fragments) {
  const std::string m = f.what();
  for (const auto& s : fragments) EXPECT_NE(m.find(s), std::string::npos) << "\"" << s << "\" not in: " << m;
  EXPECT_NE(m.find("t = "), std::string::npos) << m;
  EXPECT_NE(m.find("step " + std::to_string(f.step)), std::string::npos) << m;
  ASSERT_TRUE(f.snapshot) << m;
  EXPECT_EQ(f.snapshot->particles.size(), f.snapshot->state.size());
}

TEST(Watchdog, NonFiniteStateStops) {
  Simulation sim(parse_scene(two_spheres(0.5), "two.toml"));
  sim.run_until(1e-5, 0.0, nullptr);
  sim.state().vel()(1, 1) = std::nan("");
  const NumericalFault f = run_to_fault(sim, 2e-5);
  EXPECT_EQ(f.kind, NumericalFault::Kind::non_finite);
  EXPECT_EQ(f.ids, std::vector<int64_t>{1});
  expect_names(f, {"non-finite", "of particle id 1 (nan)"});
  EXPECT_TRUE(std::isnan(f.snapshot->state.vel()(1, 1)));
  EXPECT_GT(f.time, 1e-5);
}

// The scan keeps four partial ORs and a tail: a NaN in any of the two spheres' 12 velocity and
// angular velocity components (array slots 6 … 17, each lane and the tail) is found.
TEST(Watchdog, NonFiniteInEverySlotStops) {
  for (int field = 0; field < 2; ++field)
    for (int i = 0; i < 2; ++i)
      for (int c = 0; c < 3; ++c) {
        Simulation sim(parse_scene(two_spheres(0.5), "two.toml"));
        sim.run_until(1e-5, 0.0, nullptr);
        (field == 0 ? sim.state().vel() : sim.state().omega())(c, i) = std::nan("");
        const NumericalFault f = run_to_fault(sim, 2e-5);
        EXPECT_EQ(f.kind, NumericalFault::Kind::non_finite) << "field " << field << " sphere " << i << " axis " << c;
        EXPECT_EQ(f.ids, std::vector<int64_t>{i}) << "field " << field << " sphere " << i << " axis " << c;
      }
}

// The scan reads exponent bits: −∞ (sign bit set) in an angular velocity stops the run too.
TEST(Watchdog, NegativeInfinityStops) {
  Simulation sim(parse_scene(two_spheres(0.5), "two.toml"));
  sim.run_until(1e-5, 0.0, nullptr);
  sim.state().omega()(2, 0) = -HUGE_VAL;
  const NumericalFault f = run_to_fault(sim, 2e-5);
  EXPECT_EQ(f.kind, NumericalFault::Kind::non_finite);
  expect_names(f, {"non-finite angular velocity", "(-inf)"});
}

TEST(Watchdog, OverlapBeyondTheFractionStops) {
  // At 15 m/s each the Walton spring lets the spheres overlap by ≈ 2v·√(m*/K1) ≈ 0.13 d > 0.1 d.
  Simulation sim(parse_scene(two_spheres(15.0), "two.toml"));
  const NumericalFault f = run_to_fault(sim, 1e-3);
  EXPECT_EQ(f.kind, NumericalFault::Kind::overlap);
  expect_names(f, {"overlap of particle id 0 with particle id 1 (sphere-sphere contact)", "of the smaller sphere diameter",
                   "limit 0.1)", "not the time step"});
  EXPECT_EQ(f.ids, (std::vector<int64_t>{0, 1}));
  // At the default 0.5 m/s the same collision is far from the limit; a tighter limit catches it.
  Simulation slow(parse_scene(two_spheres(0.5), "two.toml"));
  EXPECT_NO_THROW(slow.run_until(3e-4, 0.0, nullptr));
  Simulation tight(parse_scene(two_spheres(0.5), "two.toml"));
  tight.watchdog().max_overlap_ratio = 0.001;
  expect_names(run_to_fault(tight, 3e-4), {"limit 0.001)"});
  // The limit is a scene key: at 0.2 the 15 m/s impact (about 0.135 d deep) goes through.
  Simulation loose(parse_scene(two_spheres(15.0, "[watchdog]\nmax_overlap = 0.2\n"), "two.toml"));
  EXPECT_NO_THROW(loose.run_until(1e-3, 0.0, nullptr));
  EXPECT_EQ(loose.watchdog().max_overlap_ratio, 0.2);
}

// One sphere (d = 0.01 m, acrylic, no gravity) falling at v onto a sieve bump (diameter 3.34 mm,
// the thesis's: pitch 0.01 m, aperture 0.0108 m) or onto a plane wall, 20 µm above contact.
std::string onto(const std::string& target, double v, const std::string& extra = "") {
  const double top = target == "bump" ? 0.005 + 0.5 * (std::sqrt(2.0) * 0.01 - 0.0108) : 0.005;
  std::string s = fmt::format(
      "[[material]]\nname = \"a\"\ndensity = 1200.0\nstiffness = 1.55e5\nrestitution = 0.9\n\n"
      "[[particle]]\ndiameter = 0.01\nposition = [0.0, {:.17g}, 0.0]\nvelocity = [0.0, {}, 0.0]\n\n"
      "[integrator]\nsteps_per_collision = 50\n\n[run]\nduration = 0.001\n",
      top + 2e-5, -v);
  if (target == "bump")
    s += "[sieve]\nlattice = \"rectangular\"\npitch = 0.01\napertures = 4\naperture = 0.0108\nfloor_y = 0.0\n";
  else
    s += "[[wall]]\nkind = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\n";
  return s + extra;
}

// The impact overlap on the loading spring: α_max = v·√(m*/K1), m* = m against a bump or wall.
double impact_overlap(double v, double d) { return v * std::sqrt(1200.0 * M_PI * d * d * d / 6.0 / 1.55e5); }

TEST(Watchdog, OverlapLimitIsAFractionOfTheSphereDiameterAgainstBumpsAndWalls) {
  // At 6 m/s the sphere presses 0.38 mm into a bump: 0.038 of its own diameter, but 0.115 of the
  // bump's 3.34 mm, which stopped the run at the default limit 0.1 before (issue 14).
  const double v = 6.0, d = 0.01, ratio = impact_overlap(v, d) / d;
  for (const std::string target : {"bump", "wall"}) {
    SCOPED_TRACE(target);
    const int kind = target == "bump" ? ContactEvent::bump : ContactEvent::wall;
    Simulation sim(parse_scene(onto(target, v), target + ".toml"));
    EXPECT_NO_THROW(sim.run_until(3e-4, 0.0, nullptr));
    // Leapfrog at n = 50 steps per contact misses the turning point by at most half a step:
    // α_max(1 − cos(π·(1+e)/(2·50)/2)) ≈ 1.5e-3 relative; 1 % is ample.
    EXPECT_NEAR(sim.overlap_summary(kind).max_ratio, ratio, 0.01 * ratio);
    EXPECT_EQ(sim.overlap_summary(ContactEvent::pair).max_ratio, 0.0);
    // A limit below the sphere's ratio stops it, naming the kind and the partner; at n = 50 the
    // step is within its accuracy bound and the overlap is the impact's own (≈ 1×): not the step.
    Simulation tight(parse_scene(onto(target, v, "[watchdog]\nmax_overlap = 0.03\n"), target + ".toml"));
    const NumericalFault f = run_to_fault(tight, 3e-4);
    EXPECT_EQ(f.kind, NumericalFault::Kind::overlap);
    expect_names(f, {target == "bump" ? "with sieve bump 0 (sphere-bump contact)" : "with wall 0 (sphere-wall contact)",
                     "of the sphere's diameter", "limit 0.03", "impact overlap v*sqrt(m*/K1)",
                     "within its 10 % accuracy bound", "not the time step"});
    EXPECT_EQ(f.ids, std::vector<int64_t>{0});
  }
}

TEST(Watchdog, OverlapLimitIsAFractionOfTheSmallerSphereOfAPair) {
  // Unequal spheres 0.01 and 0.02 m head on: the ratio is α over 0.01 m.
  std::string s = two_spheres(1.0);
  s.replace(s.rfind("diameter = 0.01"), std::string("diameter = 0.01").size(), "diameter = 0.02");
  s.replace(s.rfind("position = [0.00501"), std::string("position = [0.00501").size(), "position = [0.01001");
  Simulation sim(parse_scene(s, "two.toml"));
  sim.run_until(6e-4, 0.0, nullptr);
  const double m1 = 1200.0 * M_PI * 1e-6 / 6, m2 = 8 * m1, mstar = m1 * m2 / (m1 + m2);
  const double ratio = 2.0 * std::sqrt(mstar / 1.55e5) / 0.01;  // closing at 2 m/s
  EXPECT_NEAR(sim.overlap_summary(ContactEvent::pair).max_ratio, ratio, 0.01 * ratio);  // as above
}

TEST(Watchdog, OverlapHistogramQuantileBoundsTheSample) {
  // Quarter-octave bins: the p-quantile reported is the upper edge of its bin, ≥ the true one and
  // less than 2^(1/4)·(2^-2 steps) above; the bins are monotone in r.
  for (double r : {1e-9, 1.5e-8, 3e-5, 0.00999, 0.01, 0.0101, 0.1, 0.5, 1.0, 1.9, 5.0}) {
    const int b = OverlapKindStats::bin(r);
    EXPECT_LT(r, OverlapKindStats::upper_edge(b)) << r;
    if (b > 0) EXPECT_GE(r, OverlapKindStats::upper_edge(b - 1)) << r;
    if (b > 0 && b < OverlapKindStats::kBins - 1) EXPECT_LE(OverlapKindStats::upper_edge(b), 1.25 * r) << r;
  }
  OverlapKindStats st;
  for (int k = 1; k <= 1000; ++k) st.add(1e-3 * k / 1000.0, k, 0);  // uniform on (0, 1e-3]
  OverlapSummary sum;
  sum.add(st, 1.0);
  EXPECT_EQ(sum.samples(), 1000u);
  EXPECT_GE(sum.quantile(0.99), 0.99e-3);
  EXPECT_LE(sum.quantile(0.99), 1e-3);  // capped at the maximum
  EXPECT_GE(sum.quantile(0.5), 0.5e-3);
  EXPECT_LE(sum.quantile(0.5), 0.5e-3 * 1.25);
  EXPECT_EQ(sum.time_above, 0.0);  // nothing above 1 %
  st.add(0.02, 0, 0);
  sum.add(st, 0.5);
  EXPECT_EQ(sum.time_above, 0.5);
}

TEST(Watchdog, EnergyGrowingWithoutWorkStops) {
  // A step beyond the stability bound (forced past the scene's validation) pumps energy into the
  // contacts of the thesis bed resting on a still mesh: caught within a few steps, before any overlap
  // or non-finite value.
  Scene sc = load_scene(std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/thesis-sieve.toml",
                        {"sieve.motion={ velocity_amplitude = [0.0, 0.0, 0.0] }"});
  install_packing(sc, read_packing(std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/thesis-sieve-packing.csv", sc, 0));
  Simulation stable(sc);
  EXPECT_NO_THROW(stable.run_until(0.002, 0.0, nullptr));
  sc.integrator.dt = 1.2 * stability_bound(sc.model, sc.particles).dt_max;
  Simulation sim(sc);
  const NumericalFault f = run_to_fault(sim, 0.01);
  EXPECT_EQ(f.kind, NumericalFault::Kind::energy_growth) << f.what();
  EXPECT_LT(f.step, 20);
  expect_names(f, {"total energy grew by", "with no work done on the particles", "fastest particle is id"});
  // Off, the same run goes on until another check stops it (or runs out).
  Simulation off(sc);
  off.watchdog().max_energy_rise = 0;
  try {
    off.run_until(0.002, 0.0, nullptr);
  } catch (const NumericalFault& g) {
    EXPECT_NE(g.kind, NumericalFault::Kind::energy_growth);
  }
}

TEST(Watchdog, StableCollisionsAtCoarseStepsDoNotTripTheEnergyBound) {
  // Symplectic Euler's staggered energy swings by ≈ ω·dt·E within a contact: 0.66 E at n = 3.
  // n = 7.1 is the coarsest step the reader accepts for e = 0.9 (predicted restitution error
  // (ω1dt)²/4·(1 + 1/e²) = 10 % at n = 7.05).
  for (const char* scheme : {"symplectic_euler", "velocity_verlet"})
    for (const char* n : {"7.1", "10", "25"}) {
      Simulation sim(parse_scene(two_spheres(0.5), "two.toml",
                                 {std::string("integrator.scheme=\"") + scheme + "\"",
                                  std::string("integrator.steps_per_collision=") + n}));
      EXPECT_NO_THROW(sim.run_until(3e-4, 0.0, nullptr)) << scheme << " n = " << n;
    }
  // With gravity the potential energy counts: a free fall is not energy growth.
  Simulation fall(parse_scene(two_spheres(0.5, "[box]\n"), "two.toml", {"gravity=[0.0, -9.81, 0.0]", "run.duration=0.05"}));
  EXPECT_NO_THROW(fall.run_until(0.05, 0.0, nullptr));
}

TEST(Watchdog, AVibratingWallDoesWorkAndIsNotAFault) {
  // A sphere on a plane vibrating with Γ = 3 gains energy from the plane: not checked.
  const double f = 50, w = 2 * M_PI * f, vamp = 3 * 9.81 / w;
  const std::string text = R"(
gravity = [0.0, -9.81, 0.0]
[[material]]
name = "a"
density = 1200.0
stiffness = 1.55e5
restitution = 0.9
[[particle]]
diameter = 0.01
position = [0.0, 0.005, 0.0]
[[wall]]
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
motion = { velocity_amplitude = [0.0, )" + std::to_string(vamp) + R"(, 0.0], frequency = [0.0, 50.0, 0.0] }
[run]
duration = 0.2
)";
  Simulation sim(parse_scene(text, "plate.toml"));
  EXPECT_NO_THROW(sim.run_until(0.2, 0.0, nullptr));
  EXPECT_GT(sim.state().pos()(1, 0), 0.0);
}

const char* kInBox = R"(
[[material]]
name = "a"
density = 1200.0
stiffness = 1.55e5
restitution = 0.9
[[particle]]
diameter = 0.01
position = [0.02, 0.09, 0.02]
velocity = [0.0, 1.0, 0.0]
[box]
periodic = ["z"]
lo = [0.0, 0.0, 0.0]
hi = [0.05, 0.1, 0.05]
[run]
duration = 0.05
)";

TEST(Watchdog, ASphereLeavingTheBoxOnABoundedAxisStops) {
  Simulation sim(parse_scene(kInBox, "box.toml"));
  const NumericalFault f = run_to_fault(sim, 0.05);
  EXPECT_EQ(f.kind, NumericalFault::Kind::left_box);
  expect_names(f, {"particle id 0 left the box: y = 0.1", "outside [0, 0.1] m", "velocity 1 m/s"});
  EXPECT_NEAR(f.time, 0.01, 1e-4);
  // x too; z wraps (periodic) and is never a fault.
  Simulation x(parse_scene(kInBox, "box.toml", {"particle.0.velocity=[-1.0, 0.0, 3.0]"}));
  expect_names(run_to_fault(x, 0.05), {"left the box: x = -"});
  Simulation off(parse_scene(kInBox, "box.toml"));
  off.watchdog().check_bounds = false;
  EXPECT_NO_THROW(off.run_until(0.05, 0.0, nullptr));
}

TEST(Watchdog, PassingTheSieveIsNotLeavingTheBox) {
  // A sphere falls through an open mesh, past the box's lower y bound: it passes, no fault.
  const std::string text = R"(
gravity = [0.0, -9.81, 0.0]
[[material]]
name = "a"
density = 1200.0
stiffness = 1.55e5
restitution = 0.9
[sieve]
pitch = 0.02
apertures = 3
aperture = 0.018
[box]
lo = [0.0, -0.001, 0.0]
hi = [0.0, 0.1, 0.0]
[[particle]]
diameter = 0.01
position = [0.01, 0.02, 0.01]
velocity = [0.0, -1.0, 0.0]
[run]
duration = 0.1
)";
  Simulation sim(parse_scene(text, "sieve.toml"));
  EXPECT_NO_THROW(sim.run_until(0.1, 0.0, nullptr));
  EXPECT_EQ(sim.take_passages().size(), 1u);
}

// The command: a run that faults exits 1 with the message, writes DIR/fault-snapshot.csv (a packing
// file whose first line is the fault) and leaves the last good checkpoint as it was.
TEST(Watchdog, TheCommandWritesASnapshotBesideTheLastGoodCheckpoint) {
  const fs::path dir = fs::temp_directory_path() / ("sievedem-watchdog-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path scene = dir / "fast.toml";
  std::ofstream(scene) << two_spheres(15.0, "[output]\ncheckpoint_interval = 1e-5\n");
  const fs::path out = dir / "out";
  const std::string cmd = std::string("'") + SIEVEDEM_BINARY + "' run '" + scene.string() + "' -o '" + out.string() +
                          "' --progress none --no-plot > /dev/null 2> '" + (dir / "err.txt").string() + "'";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);
  std::stringstream err;
  err << std::ifstream(dir / "err.txt").rdbuf();
  EXPECT_NE(err.str().find("error: overlap of particle id 0"), std::string::npos) << err.str();
  EXPECT_NE(err.str().find("state at the fault in " + (out / "fault-snapshot.csv").string()), std::string::npos) << err.str();
  EXPECT_NE(err.str().find("last good checkpoint " + (out / "checkpoint.h5").string()), std::string::npos) << err.str();

  // One header row, no comment lines: the fault is in the JSON beside it.
  std::string first;
  std::getline(std::ifstream(out / "fault-snapshot.csv"), first);
  EXPECT_EQ(first.rfind("id [1],diameter [m],", 0), 0u) << first;
  std::stringstream fault;
  fault << std::ifstream(out / "fault-snapshot.json").rdbuf();
  EXPECT_NE(fault.str().find("\"fault\": \"overlap of particle id 0"), std::string::npos) << fault.str();
  const Scene sc = load_scene(scene.string());
  const Packing snap = read_packing((out / "fault-snapshot.csv").string(), sc, 0);
  EXPECT_EQ(snap.particles.size(), 2u);
  const io::Checkpoint ck = io::read_checkpoint((out / "checkpoint.h5").string());
  const double t_ck = ck.scalar.at("time");
  EXPECT_GT(t_ck, 0.0);
  EXPECT_FALSE(fs::exists(out / "final.csv"));  // the run did not finish
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sievedem
