// The synthetic run of the analysis tests: a run file (io::RunFile) with known T, nu, u next to the
// floor and a known floor motion, written by CompareTest::write_run.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "analysis/run_measurements.hpp"
#include "io/run_file.hpp"
#include "theory/richman_wang.hpp"

namespace sievedem::testing_analysis {

namespace fs = std::filesystem;
namespace th = sievedem::theory;

// The thesis's Case 3 sieve with a floor moving on two axes (B has two non-zero entries).
constexpr double kSigma = 0.01, kRho = 1200, kPitch = 0.01, kS2 = 0.0108, kG = 9.81;
constexpr double kVampX = 0.1, kVampY = 0.3, kFreqY = 100;
constexpr double kArea = 0.04 * 0.04;
inline const std::string kScene = R"(gravity = [0.0, -9.81, 0]
[[material]]
name = "acrylic"
density = 1200.0
stiffness = 1.55e5
restitution = 0.9
friction = 0.8
tangential_stiffness_ratio = 0.773
[sieve]
lattice = "rectangular"
pitch = 0.01
apertures = 4
aperture = 0.0108
material = "acrylic"
motion = { velocity_amplitude = [0.1, 0.3, 0.0], frequency = [50.0, 100.0, 0.0] }
[pour]
count = 611
diameter = 0.01
material = "acrylic"
[run]
duration = 0.2
packing = "packing.csv"
)";

// Zone 0 and zone 1 states (constant in time), the floor's drift and the hold-up slope.
constexpr double kNu0 = 0.45, kT0 = 0.02, kU0 = -0.03;
constexpr double kNu1 = 0.55, kT1 = 0.01, kU1 = 0.0;
constexpr double kFloorStep = 1e-5;  // m per output: U_y = 1e-3 m/s
constexpr double kDt = 0.01;         // s between outputs
constexpr int kOutputs = 21;

inline const std::vector<io::Column> kSeries = {
    {"time", "s"}, {"mass_holdup", "1"}, {"floor_y", "m"}, {"mass_holdup_remaining", "1"}};
inline const std::vector<io::Column> kProfiles = {
    {"solid_fraction", "1"}, {"velocity_y", "m/s"}, {"granular_temperature", "m^2/s^2"}};

inline th::RichmanWangInput expected_input(double temperature, double nu, double slip) {
  th::RichmanWangInput in;
  in.temperature = temperature;
  in.slip_velocity = {0, slip, 0};
  in.normal = {0, 1, 0};
  in.boundary_moment = th::sinusoidal_boundary_moment({kVampX, kVampY, 0});
  in.solid_fraction = nu;
  in.particle_density = kRho;
  const auto m = th::thesis_mesh_ratios(kSigma, kS2, kPitch);
  in.r = m.r;
  in.delta = m.delta;
  in.particle_diameter = kSigma;
  in.gravity = kG;
  return in;
}

inline double slip0() { return kFloorStep / kDt - kU0; }  // U - u of zone 0
inline double holdup_rate0() {                             // dm_t/dt = -Q/(rho_p sigma) [1/s]
  return -th::richman_wang_flux(expected_input(kT0, kNu0, slip0())).Q / (kRho * kSigma);
}

class CompareTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::path(::testing::TempDir()) / "sievedem_compare_XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    path_ = (dir_ / "run.h5").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A run whose measured hold-up falls `speedup` times as fast as the theory predicts.
  void write_run(double speedup = 2.0, const std::vector<io::Column>& series = kSeries,
                 const std::vector<io::Column>* profiles = &kProfiles,
                 const std::string& scene = kScene, double zone_height = kSigma) {
    io::RunFile f(path_, scene, series);
    const double rate = speedup * holdup_rate0();
    if (profiles) {
      std::vector<double> lower, upper;
      for (int z = 0; z < 3; ++z) lower.push_back(z * zone_height), upper.push_back((z + 1) * zone_height);
      f.define_profiles(lower, upper, *profiles);
    }
    for (int k = 0; k < kOutputs; ++k) {
      const double t = k * kDt;
      std::vector<double> row;
      for (const auto& c : series) {
        if (c.name == "time") row.push_back(t);
        else if (c.name == "floor_y") row.push_back(kFloorStep * k);
        else if (c.name == "mass_holdup_remaining") row.push_back(20.0 + rate * t);
        else row.push_back(0.0);
      }
      f.append_series(row);
      if (profiles) {
        std::vector<std::vector<double>> values;
        for (const auto& c : *profiles) {
          const bool first = k == 0;  // row 0 has no samples behind it, as in a real run
          if (c.name == "solid_fraction") values.push_back(first ? std::vector<double>{0, 0, 0} : std::vector<double>{kNu0, kNu1, 0});
          else if (c.name == "velocity_y") values.push_back(first ? std::vector<double>{0, 0, 0} : std::vector<double>{kU0, kU1, 0});
          else values.push_back(first ? std::vector<double>{0, 0, 0} : std::vector<double>{kT0, kT1, 0});
        }
        f.append_profiles(t, values);
      }
    }
    f.close();
  }

  // The message of the exception that reading throws; "" if none.
  template <class E>
  std::string read_error(std::optional<int> zone = {}) {
    try {
      read_run_measurements(path_, zone);
    } catch (const E& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
  std::string path_;
};

}  // namespace sievedem::testing_analysis
