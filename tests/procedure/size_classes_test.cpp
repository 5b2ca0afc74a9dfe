// Outputs per size class (issue 18 item 2): the cut size and imperfection on a hand-worked
// partition curve, and the small polydisperse scene's per-class series and tables.
#include "procedure/size_classes.hpp"

#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "io/text_output.hpp"
#include "procedure/packing.hpp"
#include "procedure/run_scene.hpp"
#include "scene/scene.hpp"

namespace sievedem {
namespace {

TEST(CutSize, HandWorkedPartitionCurve) {
  // Classes at 4, 6, 8, 10 mm passing 1.0, 0.8, 0.3, 0.0 of their mass.
  //   d25 (T = 0.75): between 6 and 8 mm, 6 + 2·(0.8 − 0.75)/(0.8 − 0.3) = 6.2 mm;
  //   d50 (T = 0.5):  6 + 2·(0.8 − 0.5)/0.5 = 7.2 mm;
  //   d75 (T = 0.25): between 8 and 10 mm, 8 + 2·(0.3 − 0.25)/0.3 = 8.3333 mm;
  //   I = (8.3333 − 6.2)/(2·7.2) = 0.148148...
  const std::vector<double> d = {0.004, 0.006, 0.008, 0.010}, t = {1.0, 0.8, 0.3, 0.0};
  const CutSize c = cut_size(d, t);
  // Tolerances: a few ulps of the interpolation's arithmetic on values of 1e-2 m.
  EXPECT_NEAR(c.d25, 0.0062, 1e-15);
  EXPECT_NEAR(c.d50, 0.0072, 1e-15);
  EXPECT_NEAR(c.d75, 0.008 + 0.002 / 6, 1e-15);
  EXPECT_NEAR(c.imperfection, (0.008 + 0.002 / 6 - 0.0062) / (2 * 0.0072), 1e-12);
  // A curve that never falls to one half has no d50.
  EXPECT_TRUE(std::isnan(cut_size(d, {1.0, 0.9, 0.8, 0.6}).d50));
  EXPECT_TRUE(std::isnan(cut_size({0.004}, {1.0}).d50));
}

TEST(SizeClasses, PackingSpheresTakeTheirClassMaterial) {
  // A packing file holds no materials: a two-material feed's packing gets them back by diameter.
  const Scene sc = parse_scene(R"(
gravity = [0.0, -9.81, 0.0]
[[material]]
name = "acrylic"
density = 1200.0
stiffness = 1.55e5
restitution = 0.9
[[material]]
name = "steel"
density = 7800.0
stiffness = 1.55e5
restitution = 0.9
[sieve]
pitch = 0.01
apertures = 4
aperture = 0.0108
[pour]
count = 10
diameters = [0.005, 0.01]
number_fractions = [0.5, 0.5]
materials = ["acrylic", "steel"]
[run]
duration = 0.1
)", "t.toml");
  Packing pk;
  pk.particles.add(0, 0, 0.005, 1200);
  pk.particles.add(1, 0, 0.01, 1200);  // as read_packing leaves it: the pour's `material`
  pk.state = State(2);
  assign_pour_materials(pk, sc, "packing.csv");
  EXPECT_EQ(pk.particles.material, (std::vector<int>{0, 1}));
  EXPECT_DOUBLE_EQ(pk.particles.mass[1], 7800 * M_PI * 1e-6 / 6);
  pk.particles.add(2, 0, 0.007, 1200);
  try {
    assign_pour_materials(pk, sc, "packing.csv");
    ADD_FAILURE() << "a diameter of no class was accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key(), "pour.materials");
  }
}

std::vector<std::string> lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<double> fields(const std::string& line) {
  std::vector<double> v;
  std::stringstream s(line);
  for (std::string f; std::getline(s, f, ',');) v.push_back(std::stod(f));
  return v;
}

TEST(SizeClasses, PolydisperseSceneWritesThePerClassOutputs) {
  // A folder of this process's own: engineers' test runs share /tmp.
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("sievedem_psd_test." + std::to_string(::getpid()))).string();
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  // The README's scene, shortened for the test: 0.1 s of settling at most, 0.05 s of shaking, the
  // partition curve at the start and the end.
  const Scene sc = load_scene(std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/psd-sieve.toml",
                              {"run.duration=0.05", "pour.max_time=0.1", "output.partition_times=[0.0, 0.05]"});
  RunOptions opt;
  opt.output_dir = dir;
  opt.plot = false;
  run_scene(sc, opt);
  // series.csv: the per-class columns after the monodisperse ones.
  const auto series = lines(dir + "/series.csv");
  ASSERT_GE(series.size(), 3u);
  const std::string& head = series[0];
  for (int k = 1; k <= 3; ++k) {
    EXPECT_NE(head.find("holdup_class_" + std::to_string(k) + " [1]"), std::string::npos) << head;
    EXPECT_NE(head.find("passed_mass_class_" + std::to_string(k) + " [kg]"), std::string::npos) << head;
  }
  EXPECT_EQ(head.find("holdup_class_4"), std::string::npos);
  // The classes' hold-ups add up to m_t, and at t = 0 nothing has passed: per row, Σ_k holdup_class_k
  // equals mass_holdup within the bound of recursive summation, n ε Σ for n = 150 terms, twice
  // (the two ways of summing), plus the sum of the three.
  std::vector<std::string> names;
  {
    std::stringstream s(head);
    for (std::string f; std::getline(s, f, ',');) names.push_back(f);
  }
  auto col = [&](const std::string& n) {
    return std::size_t(std::find(names.begin(), names.end(), n) - names.begin());
  };
  for (std::size_t r = 1; r < series.size(); ++r) {
    const auto v = fields(series[r]);
    const double sum = v[col("holdup_class_1 [1]")] + v[col("holdup_class_2 [1]")] + v[col("holdup_class_3 [1]")];
    EXPECT_NEAR(sum, v[col("mass_holdup [1]")], (2 * 150 + 3) * DBL_EPSILON * sum) << series[r];
    if (r == 1)
      for (int k = 1; k <= 3; ++k) EXPECT_EQ(v[col("passed_mass_class_" + std::to_string(k) + " [kg]")], 0.0);
  }
  // classes.csv: three classes, the given diameters, the pour's 150 spheres.
  const auto classes = lines(dir + "/classes.csv");
  ASSERT_EQ(classes.size(), 4u);
  EXPECT_EQ(classes[0], "class [1],d_min [m],d_max [m],d_mean [m],count [1],mass [kg]");
  double count = 0;
  const double diameters[3] = {0.006, 0.009, 0.012};
  for (int k = 0; k < 3; ++k) {
    const auto v = fields(classes[k + 1]);
    // Every sphere of a discrete class has its diameter: the mean of v[4] equal values, within the
    // summation's rounding (n ε d).
    EXPECT_NEAR(v[3], diameters[k], v[4] * DBL_EPSILON * diameters[k]);
    EXPECT_NEAR(v[5], v[4] * 1200 * M_PI * std::pow(diameters[k], 3) / 6, 1e-12 * v[5]);
    count += v[4];
  }
  EXPECT_EQ(count, 150);
  const auto partition = lines(dir + "/partition.csv");
  ASSERT_EQ(partition.size(), 7u);  // header, 3 classes at t = 0 and at t = 0.05 s
  for (int k = 1; k <= 3; ++k) EXPECT_EQ(fields(partition[k])[5], 0.0);  // nothing passed at t = 0
  // The row nearest 0.05 s: outputs fall within half a step of their times, dt the lightest sphere's.
  Scene one = sc;
  Particles lightest;
  pour_trial_particle(*sc.pour, sc.model, lightest);
  install_particles(one, lightest, State(1));
  ASSERT_GT(one.integrator.dt, 0.0);
  EXPECT_NEAR(fields(partition[4])[0], 0.05, 0.5 * one.integrator.dt);
  // The 12 mm class cannot pass S2 = 10.8 mm.
  EXPECT_EQ(fields(partition[6])[5], 0.0);
  // Present and passing nothing: its rate constant is 0 (W = W0 fitted exactly), not NaN.
  EXPECT_EQ(fields(partition[6])[6], 0.0) << partition[6];
  EXPECT_EQ(fields(partition[6])[7], 0.0) << partition[6];
  EXPECT_NE(read_file_text(dir + "/summary.json").find("\"cut_size_d50\""), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sievedem
