// The sieving simulation end to end on small cases with known outcomes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "procedure/run_outputs.hpp"
#include "io/checkpoint.hpp"
#include "io/hdf5_util.hpp"
#include "io/run_file.hpp"
#include "procedure/checkpointing.hpp"
#include "procedure/packing.hpp"
#include "procedure/run_scene.hpp"
#include "run/simulation.hpp"

namespace sievedem {
namespace {

const std::string kScene = std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/thesis-sieve.toml";
const std::string kPacking = std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/thesis-sieve-packing.csv";

Scene thesis_bed(const std::vector<std::string>& sets) {
  Scene sc = load_scene(kScene, sets);
  install_packing(sc, read_packing(kPacking, sc, 0));
  return sc;
}

TEST(Sieve, RoughSpheresDoNotPassAClosedStillMesh) {
  // μ = 0.8, S2 = 0.95 σ < σ, no vibration: the bed rests on the mesh (thesis 3.1).
  Scene sc = thesis_bed({"sieve.aperture=0.0095", "sieve.motion={ velocity_amplitude = [0.0, 0.0, 0.0] }"});
  Simulation sim(sc);
  sim.run_until(0.03, 0.0, nullptr);
  EXPECT_EQ(sim.take_passages().size(), 0u);
  EXPECT_EQ(sim.state().size(), 611u);
}

// A sphere resting on a plane that vibrates vertically with Γ = a ω²/g: it stays in contact for
// Γ < 1 (the floor never accelerates downward faster than g) and leaves it for Γ > 1.
long contacts_started_after_rest(double gamma) {
  const double f = 50.0, w = 2 * M_PI * f, g = 9.81;
  const double vamp = gamma * g / w;  // a ω = vamp, a ω² = Γ g
  const double m = 1200 * M_PI * 1e-6 / 6;
  const double y0 = 0.005 - m * g / 1.55e5;  // static overlap mg/K1
  const std::string text = R"(
gravity = [0.0, -9.81, 0.0]
[[material]]
name = "acrylic"
density = 1200.0
stiffness = 1.55e5
restitution = 0.9
[[particle]]
diameter = 0.01
position = [0.0, )" + std::to_string(y0) + R"(, 0.0]
[[wall]]
kind = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 1.0, 0.0]
motion = { velocity_amplitude = [0.0, )" + std::to_string(vamp) + R"(, 0.0], frequency = [0.0, 50.0, 0.0], phase = [0.0, 1.5707963267948966, 0.0] }
[integrator]
steps_per_collision = 50
[run]
duration = 0.1
)";
  // The phase π/2 starts the floor at rest at its lowest point... v = −vamp sin ωt: it begins by
  // moving down, so a Γ > 1 floor drops away from the sphere within the first period.
  Scene sc = parse_scene(text, "vibrating-plane");
  Simulation sim(sc);
  struct Count : Observer {
    long started = 0;
    void on_step(const Simulation& s, const EvaluationStats& st) override {
      if (s.time() > 1e-4) started += static_cast<long>(st.started.size());
    }
  } count;
  sim.run_until(0.1, 0.0, &count);
  return count.started;
}

TEST(Sieve, SphereOnVibratingPlaneLeavesItOnlyAboveGammaOne) {
  EXPECT_EQ(contacts_started_after_rest(0.5), 0);
  EXPECT_GT(contacts_started_after_rest(2.0), 0);
}

TEST(Sieve, MassHoldupOfHandPlacedSpheresIsExact) {
  // N spheres well above the floor: m_t = N π σ²/(6A) (eq. 2-8-1).
  Scene sc = load_scene(kScene);
  Packing pk;
  const int n = 7;
  pk.state = State(n);
  for (int i = 0; i < n; ++i) {
    pk.particles.add(i, 0, 0.01, 1200);
    pk.state.pos().col(i) = Vec3(0.005 + 0.005 * (i % 4), 0.03 + 0.012 * i, 0.02);
  }
  install_packing(sc, pk);
  Simulation sim(sc);
  SieveMonitor mon(sc, 0.01, 0.04 * 0.04, 0.01);
  EXPECT_NEAR(mon.holdup(sim), n * M_PI * 1e-4 / (6 * 0.0016), 1e-12);
}

// A snapshot at every multiple of snapshot_interval, though dt does not divide the output interval
// (outputs fall within half a step of their grid points, ahead or behind).
TEST(Sieve, SnapshotsFallOnEveryMultipleOfTheirInterval) {
  Scene sc = thesis_bed({"output.interval=0.0001"});  // dt = 5.375e-6 s: 18.6 steps per output
  Simulation sim(sc);
  SieveMonitor mon(sc, 0.01, 0.0016, 0.0001);
  const std::string dir = ::testing::TempDir() + "/snapshot_grid_test";
  std::filesystem::create_directories(dir);
  mon.attach_output(dir + "/run.h5", dir + "/series.csv", 0.0002);
  sim.run_until(0.004, 0.0001, &mon);
  mon.close();
  io::File f = io::open_file(dir + "/run.h5");
  io::Group g = io::open_group(f.get(), "snapshots", dir + "/run.h5");
  const auto names = io::link_names(g.get(), dir + "/run.h5");
  EXPECT_EQ(names.size(), 21u) << "t = 0, 0.0002, ..., 0.004 s";
  std::filesystem::remove_all(dir);
}

TEST(Sieve, SummaryHasOverlapStatisticsPerContactKindWithUnits) {
  // A short shake of the thesis bed: summary.json carries, per kind, the largest overlap and its
  // 99th percentile as fractions of the sphere diameter and the time above 1 % of it, in seconds.
  // 0.02 s: the shaking mesh's smaller bumps meet the poured bed after a few ms.
  const std::string dir = ::testing::TempDir() + "/summary_overlap_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  Scene sc = load_scene(kScene, {"run.duration=0.02", "output.interval=0.001", "output.checkpoint_interval=0",
                                 "output.snapshot_interval=0"});
  RunOptions opt;
  opt.output_dir = dir;
  opt.shake_only = true;
  opt.plot = false;
  run_scene(sc, opt);
  std::ifstream in(dir + "/summary.json");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string json = ss.str();
  auto number = [&](const std::string& key) {
    const std::size_t at = json.find("\"" + key + "\": ");
    if (at == std::string::npos) {
      ADD_FAILURE() << key << " not in\n" << json;
      return std::nan("");
    }
    return std::stod(json.substr(at + key.size() + 4));
  };
  for (const std::string kind : {"sphere_sphere", "sphere_bump", "sphere_wall"}) {
    const double mx = number("overlap_max_" + kind), p99 = number("overlap_p99_" + kind),
                 above = number("overlap_time_above_1pct_" + kind);
    EXPECT_GE(mx, 0.0) << kind;
    EXPECT_LE(p99, mx) << kind;  // the bin edge is capped at the maximum
    EXPECT_GE(above, 0.0) << kind;
    EXPECT_LE(above, 0.02 * (1 + 1e-9)) << kind;
  }
  // The bed rests on the bumps and on itself: both kinds have contacts; there is no plane wall.
  EXPECT_GT(number("overlap_max_sphere_bump"), 0.0);
  EXPECT_GT(number("overlap_max_sphere_sphere"), 0.0);
  EXPECT_EQ(number("overlap_max_sphere_wall"), 0.0);
  EXPECT_NE(json.find("overlap_max_*, overlap_p99_* fractions of the sphere diameter"), std::string::npos) << json;
  EXPECT_NE(json.find("overlap_time_above_1pct_* s"), std::string::npos) << json;
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sievedem
