// The run's printed summary: the hold-up table's flow column (run_scene.hpp, holdup_table).
#include "procedure/run_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "procedure/run_outputs.hpp"

namespace sievedem {
namespace {

TEST(HoldupTable, FlowIsTheLeastSquaresRateOfTheRemainingMassOverThePrintedInterval) {
  // 201 rows every 0.01 s (every 10th printed): m_t,remaining falls at a known rate plus a flicker
  // of ±δ (a fixed pseudo-random sign per row), and m_t itself flickers by whole spheres as the
  // monitor's does. Over the points i of a printed interval, a least-squares slope moves by
  // Σ(t_i − t̄)ε_i/Σ(t_i − t̄)², at most δ·Σ|t_i − t̄|/Σ(t_i − t̄)² for |ε_i| ≤ δ: the tolerance,
  // plus the column's 5 significant digits.
  const double kg_per_holdup = 0.5;   // ρ_p σ A, kg
  const double rate = 0.02;           // kg/s leaving
  const double delta = 5e-4;          // flicker of m_t,remaining (hold-up units)
  std::vector<SeriesRow> rows;
  uint32_t lcg = 12345;
  for (int k = 0; k <= 200; ++k) {
    SeriesRow r{};
    r.time = 0.01 * k;
    lcg = lcg * 1664525u + 1013904223u;
    const double eps = (lcg >> 31) ? delta : -delta;
    r.mass_holdup_remaining = 3.0 - rate / kg_per_holdup * r.time + eps;
    r.mass_holdup = r.mass_holdup_remaining - ((k % 3 == 0) ? 0.2 : 0.0);  // spheres in the apertures
    r.mass_flow_rate = -1e9;  // the monitor's per-interval difference: must not be printed
    rows.push_back(r);
  }
  std::istringstream in(holdup_table(rows, kg_per_holdup));
  std::string line;
  std::getline(in, line);  // header
  std::size_t last = 0;
  int printed = 0;
  while (std::getline(in, line)) {
    std::istringstream f(line);
    double t, mt, non, left, pw;
    std::string flow;
    f >> t >> mt >> non >> left >> flow >> pw;
    const std::size_t k = static_cast<std::size_t>(std::lround(t / 0.01));
    if (printed++ == 0) {
      EXPECT_EQ(flow, "-");  // no interval before the first row
      continue;
    }
    double tm = 0;
    for (std::size_t i = last; i <= k; ++i) tm += rows[i].time;
    tm /= static_cast<double>(k - last + 1);
    double sa = 0, s2 = 0;
    for (std::size_t i = last; i <= k; ++i) sa += std::abs(rows[i].time - tm), s2 += std::pow(rows[i].time - tm, 2);
    const double tol = kg_per_holdup * delta * sa / s2 + 1e-4 * rate;
    EXPECT_NEAR(std::stod(flow), rate, tol) << line;
    EXPECT_LT(tol, 0.5 * rate);  // the test has teeth: the flicker's bound is below the rate
    last = k;
  }
  EXPECT_EQ(printed, 21);
}

}  // namespace
}  // namespace sievedem

namespace sievedem {
namespace {

// Issue 17 item 3: what a run reports follows from what its scene builds.
TEST(ReportKind, FollowsWhatTheSceneBuilds) {
  const std::string dir = std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/";
  const ReportKind two = report_kind(load_scene(dir + "two-sphere.toml"));
  EXPECT_FALSE(two.sieve);
  EXPECT_FALSE(two.floor);
  EXPECT_EQ(two.phase, "run");
  const ReportKind floor = report_kind(load_scene(dir + "thesis-case1-profiles.toml"));
  EXPECT_FALSE(floor.sieve);
  EXPECT_TRUE(floor.floor);
  EXPECT_EQ(floor.phase, "vibrate");
  const ReportKind still = report_kind(
      load_scene(dir + "thesis-case1-profiles.toml", {"wall.0.motion={ velocity_amplitude = [0.0, 0.0, 0.0] }"}));
  EXPECT_EQ(still.phase, "run");
  const ReportKind sieve = report_kind(load_scene(dir + "thesis-sieve.toml"));
  EXPECT_TRUE(sieve.sieve);
  EXPECT_EQ(sieve.phase, "shake");
}

// The resolved scene names the packing by its absolute path and keeps the overrides.
TEST(ResolvedScene, PackingAbsoluteAndOverridesApplied) {
  const std::string dir = std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/";
  const Scene sc = load_scene(dir + "thesis-sieve.toml", {"run.duration=0.25"});
  const std::string text = resolved_scene_text(sc);
  EXPECT_NE(text.find(dir + "thesis-sieve-packing.csv"), std::string::npos) << text;
  EXPECT_NE(text.find("duration = 0.25"), std::string::npos) << text;
  // It reads back as the same scene.
  const Scene back = parse_scene(text, "/elsewhere/resolved.toml");
  EXPECT_EQ(back.duration, 0.25);
  EXPECT_EQ(with_run_packing(back).particles.size(), 611u);
}

}  // namespace
}  // namespace sievedem
