// procedure/compare: a synthetic run file (io::RunFile) with known T, nu, u next to the floor and a
// known floor motion. The predicted flux must be theory::richman_wang_flux of those inputs, the
// predicted hold-up the closed form of a constant flux, the measured rate the slope of the
// hold-up; foreign, incomplete and damaged files are refused naming the file and the dataset.
#include "procedure/compare.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/hdf5_util.hpp"
#include "io/run_file.hpp"
#include "theory/richman_wang.hpp"

namespace sievedem {
namespace {

namespace fs = std::filesystem;
namespace th = sievedem::theory;

// The thesis's Case 3 sieve with a floor moving on two axes (B has two non-zero entries).
constexpr double kSigma = 0.01, kRho = 1200, kPitch = 0.01, kS2 = 0.0108, kG = 9.81;
constexpr double kVampX = 0.1, kVampY = 0.3, kFreqY = 100;
constexpr double kArea = 0.04 * 0.04;
const std::string kScene = R"(gravity = [0.0, -9.81, 0]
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

const std::vector<io::Column> kSeries = {
    {"time", "s"}, {"mass_holdup", "1"}, {"floor_y", "m"}, {"mass_holdup_remaining", "1"}};
const std::vector<io::Column> kProfiles = {
    {"solid_fraction", "1"}, {"velocity_y", "m/s"}, {"granular_temperature", "m^2/s^2"}};

th::RichmanWangInput expected_input(double temperature, double nu, double slip) {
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

double slip0() { return kFloorStep / kDt - kU0; }  // U - u of zone 0
double holdup_rate0() {                             // dm_t/dt = -Q/(rho_p sigma) [1/s]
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

TEST_F(CompareTest, ReadsSceneSeriesAndFloorZone) {
  write_run();
  const RunMeasurements run = read_run_measurements(path_);
  EXPECT_DOUBLE_EQ(run.sigma, kSigma);
  EXPECT_DOUBLE_EQ(run.particle_density, kRho);
  EXPECT_DOUBLE_EQ(run.gravity, kG);
  EXPECT_NEAR(run.aperture, kS2, 1e-15);
  EXPECT_NEAR(run.bump_diameter, std::sqrt(2.0) * kPitch - kS2, 1e-15);
  EXPECT_NEAR(run.area, kArea, 1e-18);
  EXPECT_DOUBLE_EQ(run.velocity_amplitude[1], kVampY);
  ASSERT_EQ(run.time.size(), static_cast<std::size_t>(kOutputs));
  EXPECT_EQ(run.zone, 0);  // centre 0.005 m above the floor top ~0.0039 m
  EXPECT_FALSE(run.zone_given);
  // floor top = max floor_y (2e-4 m) vs the motion's highest point (vamp/w = 4.77e-4 m), + d/2.
  EXPECT_NEAR(run.floor_top, kVampY / (2 * M_PI * kFreqY) + 0.5 * run.bump_diameter, 1e-15);
  EXPECT_DOUBLE_EQ(run.solid_fraction[3], kNu0);
  EXPECT_DOUBLE_EQ(run.temperature[3], kT0);
  EXPECT_DOUBLE_EQ(run.velocity_y[3], kU0);

  const RunMeasurements z1 = read_run_measurements(path_, 1);
  EXPECT_EQ(z1.zone, 1);
  EXPECT_TRUE(z1.zone_given);
  EXPECT_DOUBLE_EQ(z1.solid_fraction[3], kNu1);
}

TEST_F(CompareTest, FloorZoneIsTheFirstCentreAboveTheFloorTop) {
  EXPECT_EQ(floor_zone({0, 1, 2}, {1, 2, 3}, 0.4), 0);
  EXPECT_EQ(floor_zone({0, 1, 2}, {1, 2, 3}, 0.5), 1);  // a centre on the top is not above it
  EXPECT_EQ(floor_zone({0, 1, 2}, {1, 2, 3}, 2.2), 2);
  EXPECT_THROW(floor_zone({0, 1, 2}, {1, 2, 3}, 2.5), std::runtime_error);
  // Zones of 1 mm: centres 0.5, 1.5, 2.5 mm; the floor top is 0.48 + 1.67 = 2.15 mm.
  write_run(2.0, kSeries, &kProfiles, kScene, 0.001);
  EXPECT_EQ(read_run_measurements(path_).zone, 2);
}

TEST_F(CompareTest, PredictedFluxIsRichmanWangOfTheMeasuredState) {
  write_run();
  const RunMeasurements run = read_run_measurements(path_);
  const Comparison c = compare_run(run);
  ASSERT_EQ(c.intervals.size(), static_cast<std::size_t>(kOutputs - 1));
  const th::RichmanWangFlux f = th::richman_wang_flux(expected_input(kT0, kNu0, slip0()));
  for (const IntervalComparison& r : c.intervals) {
    EXPECT_NEAR(r.floor_velocity_y, kFloorStep / kDt, 1e-12);
    EXPECT_NEAR(r.slip_normal, slip0(), 1e-12);
    EXPECT_NEAR(r.flux, f.Q, 1e-10 * f.Q);
    EXPECT_NEAR(r.phi, f.phi, 1e-10);
    EXPECT_NEAR(r.predicted_rate, f.Q * kArea, 1e-10 * f.Q * kArea);
  }
  EXPECT_NEAR(c.open_factor, f.open_factor, 1e-15);
  EXPECT_NEAR(c.boundary_moment_yy, 0.5 * kVampY * kVampY, 1e-15);
  EXPECT_NEAR(c.tstar_per_time,
              th::tstar_per_time(c.mesh.r, c.mesh.delta, kSigma, kG), 1e-12);
  // The public entry points agree with the comparison.
  EXPECT_NEAR(predicted_flux(run, kT0, kNu0, slip0()), f.Q, 1e-12 * f.Q);
  EXPECT_EQ(predicted_flux(run, kT0, 0.0, slip0()), 0.0);  // an empty zone passes nothing
  EXPECT_THROW(predicted_flux(run, -1.0, kNu0, 0.0), std::runtime_error);

  // --zone 1: its own state.
  const Comparison c1 = compare_run(read_run_measurements(path_, 1));
  const double q1 = th::richman_wang_flux(expected_input(kT1, kNu1, kFloorStep / kDt - kU1)).Q;
  EXPECT_NEAR(c1.intervals[4].flux, q1, 1e-10 * q1);
}

TEST_F(CompareTest, HoldUpOfAConstantFluxIsAStraightLine) {
  write_run();
  const Comparison c = compare_run(read_run_measurements(path_));
  // dm_t/dt = -Q/(rho_p sigma): m_t(t) = m_0 - Q t/(rho_p sigma).
  ASSERT_EQ(c.holdup_predicted.size(), static_cast<std::size_t>(kOutputs));
  for (int k = 0; k < kOutputs; ++k) {
    EXPECT_NEAR(c.holdup_predicted[k], 20.0 + holdup_rate0() * k * kDt, 1e-9) << "k = " << k;
    EXPECT_NEAR(c.tstar[k], c.tstar_per_time * k * kDt, 1e-12);
  }
}

TEST_F(CompareTest, MeasuredRateAndRatio) {
  write_run(2.0);
  const Comparison c = compare_run(read_run_measurements(path_));
  const double predicted = -holdup_rate0() * kRho * kSigma * kArea;  // kg/s
  for (const IntervalComparison& r : c.intervals) {
    EXPECT_NEAR(r.measured_rate_interval, 2 * predicted, 1e-9 * predicted);
    EXPECT_NEAR(r.measured_rate, 2 * predicted, 1e-9 * predicted);  // a slope of a line
    EXPECT_NEAR(r.predicted_rate_window, predicted, 1e-9 * predicted);
    EXPECT_NEAR(r.ratio, 2.0, 1e-9);
  }
  EXPECT_NEAR(c.ratio, 2.0, 1e-9);
  EXPECT_NEAR(c.mean_of_ratios, 2.0, 1e-9);
  EXPECT_NEAR(c.measured_mean_rate, 2 * predicted, 1e-9 * predicted);
  // Rate laws: the passed hold-up of a straight line is Whitby's a t^b with b = 1.
  ASSERT_EQ(c.fits.size(), 3u);
  EXPECT_EQ(c.fits[1].label, "Whitby");
  ASSERT_TRUE(c.fits[1].ok) << c.fits[1].error;
  EXPECT_NEAR(c.fits[1].result.parameter("b").value, 1.0, 1e-6);
  EXPECT_NEAR(c.fits[1].result.parameter("a").value, -2 * holdup_rate0(), 1e-6);
  // The report and the table name the ratio; the CSV has one row per output, with units.
  EXPECT_NE(format_comparison(read_run_measurements(path_), c).find("overall ratio measured/predicted = 2"),
            std::string::npos);
  const std::string csv = (dir_ / "compare.csv").string();
  write_comparison_csv(csv, read_run_measurements(path_), c);
  std::ifstream in(csv);
  std::string line, header;
  int data = 0;
  while (std::getline(in, line)) {
    if (line.rfind("#", 0) == 0) continue;
    if (header.empty()) header = line;
    else ++data;
  }
  EXPECT_EQ(header.rfind("time [s],tstar [1],m_t_measured [1],m_t_predicted [1]", 0), 0u) << header;
  EXPECT_NE(header.find("flux_Q [kg/(m^2 s)]"), std::string::npos);
  EXPECT_EQ(data, kOutputs);
}

TEST_F(CompareTest, WindowMustBeOdd) {
  write_run();
  const RunMeasurements run = read_run_measurements(path_);
  EXPECT_THROW(compare_run(run, CompareOptions{4}), std::invalid_argument);
  EXPECT_THROW(compare_run(run, CompareOptions{0}), std::invalid_argument);
  EXPECT_NO_THROW(compare_run(run, CompareOptions{1}));
}

TEST_F(CompareTest, ZoneOutOfRangeIsABadArgument) {
  write_run();
  EXPECT_NE(read_error<std::invalid_argument>(3).find("--zone 3"), std::string::npos);
  EXPECT_NE(read_error<std::invalid_argument>(-1), "");
}

TEST_F(CompareTest, NotARunFile) {
  {
    std::ofstream(path_) << "time,m_t\n0,20\n";
  }
  std::string e = read_error<io::IoError>();
  EXPECT_NE(e.find(path_), std::string::npos) << e;
  EXPECT_NE(e.find("not a sievedem run file"), std::string::npos) << e;

  fs::remove(path_);
  { io::File f = io::create_file(path_); }  // HDF5, but no format attribute
  e = read_error<io::IoError>();
  EXPECT_NE(e.find("not a sievedem run file"), std::string::npos) << e;

  EXPECT_NE(read_error<io::IoError>().find(path_), std::string::npos);
  fs::remove(path_);
  EXPECT_NE(read_error<io::IoError>().find("cannot be opened"), std::string::npos);
}

// Issue 12 item 13: compare read 297 of 400 corrupted run files without notice. A closed run file is
// sealed: a changed byte anywhere is refused naming the file; an unsealed one (a run still being
// written) is read and says so.
TEST_F(CompareTest, BrokenSealIsRefusedAndAMissingOneIsReported) {
  write_run();
  EXPECT_TRUE(read_run_measurements(path_).sealed);
  std::string good;
  {
    std::ifstream in(path_, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    good = text.str();
  }
  int refused = 0, tried = 0;
  for (std::size_t at = 0; at < good.size(); at += 131, ++tried) {
    std::string bytes = good;
    bytes[at] = static_cast<char>(bytes[at] ^ 0x10);
    std::ofstream(path_, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    const std::string e = read_error<io::IoError>();
    if (e.find(path_) != std::string::npos) ++refused;
    else ADD_FAILURE() << "byte " << at << " flipped: " << (e.empty() ? "read without notice" : e);
  }
  EXPECT_EQ(refused, tried);
  // The same file without its seal (as a killed run leaves it): read, not sealed.
  std::string unsealed = good;
  std::fill(unsealed.begin(), unsealed.begin() + 512, '\0');
  std::ofstream(path_, std::ios::binary | std::ios::trunc).write(unsealed.data(), static_cast<std::streamsize>(unsealed.size()));
  const RunMeasurements run = read_run_measurements(path_);
  EXPECT_FALSE(run.sealed);
  EXPECT_EQ(run.time.size(), static_cast<std::size_t>(kOutputs));
}

TEST_F(CompareTest, MissingDatasetsAreNamed) {
  write_run(2.0, {{"time", "s"}, {"floor_y", "m"}});
  std::string e = read_error<io::IoError>();
  EXPECT_NE(e.find(path_), std::string::npos) << e;
  EXPECT_NE(e.find("/series/mass_holdup_remaining"), std::string::npos) << e;

  write_run(2.0, kSeries, nullptr);
  e = read_error<io::IoError>();
  EXPECT_NE(e.find("/profiles"), std::string::npos) << e;

  const std::vector<io::Column> no_velocity = {{"solid_fraction", "1"}, {"granular_temperature", "m^2/s^2"}};
  write_run(2.0, kSeries, &no_velocity);
  e = read_error<io::IoError>();
  EXPECT_NE(e.find("/profiles/velocity_y"), std::string::npos) << e;
}

TEST_F(CompareTest, BadSceneTextIsNamed) {
  write_run(2.0, kSeries, &kProfiles, "[sieve]\npitch = \"wide\"\n");
  const std::string e = read_error<io::IoError>();
  EXPECT_NE(e.find("/scene"), std::string::npos) << e;
}

}  // namespace
}  // namespace sievedem
