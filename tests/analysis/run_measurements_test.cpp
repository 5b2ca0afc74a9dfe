// analysis/run_measurements: the scene, series and floor zone of a synthetic run file are read
// back; foreign, incomplete and damaged files are refused naming the file and the dataset.
#include "analysis/run_measurements.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/hdf5_util.hpp"
#include "synthetic_run.hpp"

namespace sievedem {
namespace {

namespace fs = std::filesystem;
namespace th = sievedem::theory;
using namespace testing_analysis;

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
