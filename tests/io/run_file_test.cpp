// RunFile, CsvSeries and the HDF5 status checker: what is written reads back bit for bit, with units,
// consistent lengths and a sidecar that names every snapshot; misuse and HDF5 failures throw IoError.
#include "io/run_file.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "io/csv_series.hpp"
#include "io/hdf5_util.hpp"

namespace sievedem::io {
namespace {

namespace fs = std::filesystem;

class RunFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::path(::testing::TempDir()) / "sievedem_run_XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    path_ = (dir_ / "run.h5").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path dir_;
  std::string path_;
};

// Finite doubles over many magnitudes, with the awkward ones mixed in.
std::vector<double> random_doubles(std::mt19937_64& rng, std::size_t n) {
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-300, 300);
  const double specials[] = {0.0,
                             -0.0,
                             std::numeric_limits<double>::denorm_min(),
                             std::numeric_limits<double>::min(),
                             std::numeric_limits<double>::max(),
                             std::numeric_limits<double>::lowest(),
                             0.1,
                             1.0 / 3.0};
  std::vector<double> values(n);
  for (std::size_t i = 0; i < n; ++i)
    values[i] = i < std::size(specials) ? specials[i] : std::ldexp(mantissa(rng), exponent(rng));
  std::shuffle(values.begin(), values.end(), rng);
  return values;
}

bool bitwise_equal(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string unit_of(hid_t loc, const std::string& dataset, const std::string& path) {
  Dataset d = open_dataset(loc, dataset, path);
  return read_string_attribute(d.get(), "unit", path);
}

const std::vector<Column> kSeries = {{"time", "s"}, {"mass_holdup", "1"}, {"kinetic_energy", "J"}};
const std::string kScene = "[scene]\nname = \"test\"  # ünïcödé\n\n[particles]\ncount = 3\n";

TEST_F(RunFileTest, SeriesRoundTripBitForBitWithUnits) {
  std::mt19937_64 rng(1);
  const std::size_t rows = 2500;  // more than one chunk
  std::vector<std::vector<double>> columns(kSeries.size());
  for (auto& column : columns) column = random_doubles(rng, rows);
  {
    RunFile run(path_, kScene, kSeries);
    for (std::size_t r = 0; r < rows; ++r) run.append_series({columns[0][r], columns[1][r], columns[2][r]});
    EXPECT_EQ(run.series_rows(), rows);
    run.close();
  }
  File file = open_file(path_);
  EXPECT_EQ(read_string_attribute(file.get(), "format", path_), "sievedem-run");
  EXPECT_EQ(read_int64_attribute(file.get(), "format_version", path_), 1);
  EXPECT_EQ(read_string_dataset(file.get(), "scene", path_), kScene);
  Group series = open_group(file.get(), "series", path_);
  EXPECT_EQ(link_names(series.get(), path_),
            (std::vector<std::string>{"kinetic_energy", "mass_holdup", "time"}));
  for (std::size_t c = 0; c < kSeries.size(); ++c) {
    std::vector<hsize_t> dims;
    EXPECT_TRUE(bitwise_equal(read_double_array(series.get(), kSeries[c].name, path_, &dims), columns[c]))
        << kSeries[c].name;
    EXPECT_EQ(dims, std::vector<hsize_t>{rows});
    EXPECT_EQ(unit_of(series.get(), kSeries[c].name, path_), kSeries[c].unit);
  }
}

TEST_F(RunFileTest, ProfilesRoundTripAsOutputsByZones) {
  const std::vector<double> lower{0.0, 0.01, 0.02, 0.03}, upper{0.01, 0.02, 0.03, 0.04};
  const std::vector<Column> fields{{"solid_fraction", "1"}, {"granular_temperature", "m^2/s^2"}};
  std::mt19937_64 rng(2);
  std::vector<std::vector<double>> outputs[3];
  std::vector<double> flat[2];
  {
    RunFile run(path_, kScene, kSeries);
    run.define_profiles(lower, upper, fields);
    for (int k = 0; k < 3; ++k) {
      outputs[k] = {random_doubles(rng, 4), random_doubles(rng, 4)};
      run.append_profiles(0.5 * k, outputs[k]);
      for (int f = 0; f < 2; ++f) flat[f].insert(flat[f].end(), outputs[k][f].begin(), outputs[k][f].end());
    }
    EXPECT_EQ(run.profile_rows(), 3u);
  }
  File file = open_file(path_);
  Group profiles = open_group(file.get(), "profiles", path_);
  EXPECT_TRUE(bitwise_equal(read_double_array(profiles.get(), "zone_lower", path_), lower));
  EXPECT_TRUE(bitwise_equal(read_double_array(profiles.get(), "zone_upper", path_), upper));
  EXPECT_TRUE(bitwise_equal(read_double_array(profiles.get(), "time", path_), {0.0, 0.5, 1.0}));
  EXPECT_EQ(unit_of(profiles.get(), "zone_lower", path_), "m");
  EXPECT_EQ(unit_of(profiles.get(), "zone_upper", path_), "m");
  EXPECT_EQ(unit_of(profiles.get(), "time", path_), "s");
  for (int f = 0; f < 2; ++f) {
    std::vector<hsize_t> dims;
    EXPECT_TRUE(bitwise_equal(read_double_array(profiles.get(), fields[f].name, path_, &dims), flat[f]));
    EXPECT_EQ(dims, (std::vector<hsize_t>{3, 4}));
    EXPECT_EQ(unit_of(profiles.get(), fields[f].name, path_), fields[f].unit);
  }
}

TEST_F(RunFileTest, SnapshotsWithChangingParticleCountAndXdmf) {
  std::mt19937_64 rng(3);
  const std::size_t counts[] = {7, 4, 0, 2};
  const double times[] = {0.0, 0.25, 0.5, 1.0 / 3.0};
  struct Expected {
    std::vector<int64_t> id;
    std::vector<double> pos, vel, omega, radius, bumps, floor;
  } expected[4];
  {
    RunFile run(path_, kScene, kSeries);
    for (int k = 0; k < 4; ++k) {
      Expected& e = expected[k];
      const std::size_t n = counts[k];
      for (std::size_t i = 0; i < n; ++i) e.id.push_back(static_cast<int64_t>(1000 * k + i) - 5);
      e.pos = random_doubles(rng, 3 * n);
      e.vel = random_doubles(rng, 3 * n);
      e.omega = random_doubles(rng, 3 * n);
      e.radius = random_doubles(rng, n);
      SnapshotScene scene;
      scene.step = 100 * k;
      for (std::size_t i = 0; i < n; ++i) scene.material.push_back(static_cast<int>(i % 2));
      if (k != 3) {  // bumps and floor move: each snapshot has its own (none in the last)
        e.bumps = random_doubles(rng, 3 * 5);
        scene.bump_position = e.bumps;
        scene.bump_diameter.assign(5, 0.002 * (k + 1));
        e.floor = random_doubles(rng, 12);
        scene.floor_corners = e.floor;
      }
      run.write_snapshot(times[k], e.id, e.pos.data(), e.vel.data(), e.omega.data(), e.radius, scene);
    }
    EXPECT_EQ(run.snapshots(), 4u);
    EXPECT_EQ(run.xdmf_path(), (dir_ / "run.xdmf").string());
  }
  File file = open_file(path_);
  Group snapshots = open_group(file.get(), "snapshots", path_);
  EXPECT_EQ(link_names(snapshots.get(), path_),
            (std::vector<std::string>{"000000", "000001", "000002", "000003"}));
  for (int k = 0; k < 4; ++k) {
    const std::string name = "00000" + std::to_string(k);
    Group g = open_group(snapshots.get(), name, path_);
    const hsize_t n = counts[k];
    const double t = read_double_attribute(g.get(), "time", path_);
    EXPECT_EQ(std::memcmp(&t, &times[k], sizeof t), 0);
    EXPECT_EQ(read_string_attribute(g.get(), "unit", path_), "s");  // one attribute name, as datasets
    EXPECT_EQ(H5Aexists(g.get(), "time_unit"), 0);
    EXPECT_EQ(read_int64_attribute(g.get(), "step", path_), 100 * k);
    std::vector<hsize_t> dims;
    EXPECT_TRUE(bitwise_equal(read_double_array(g.get(), "position", path_, &dims), expected[k].pos));
    EXPECT_EQ(dims, (std::vector<hsize_t>{n, 3}));
    EXPECT_TRUE(bitwise_equal(read_double_array(g.get(), "velocity", path_, &dims), expected[k].vel));
    EXPECT_EQ(dims, (std::vector<hsize_t>{n, 3}));
    EXPECT_TRUE(
        bitwise_equal(read_double_array(g.get(), "angular_velocity", path_, &dims), expected[k].omega));
    EXPECT_EQ(dims, (std::vector<hsize_t>{n, 3}));
    // Diameters, as final.csv and packing.csv: 2r, exact in binary floating point.
    std::vector<double> diameter;
    for (double r : expected[k].radius) diameter.push_back(2 * r);
    EXPECT_TRUE(bitwise_equal(read_double_array(g.get(), "diameter", path_, &dims), diameter));
    EXPECT_EQ(dims, (std::vector<hsize_t>{n}));
    EXPECT_FALSE(link_exists(g.get(), "radius", path_));
    std::vector<int64_t> material;
    for (std::size_t i = 0; i < n; ++i) material.push_back(static_cast<int64_t>(i % 2));
    EXPECT_EQ(read_int64_array(g.get(), "material", path_), material);
    EXPECT_EQ(link_exists(g.get(), "bumps", path_), k != 3);
    EXPECT_EQ(link_exists(g.get(), "floor", path_), k != 3);
    if (k != 3) {
      Group bumps = open_group(g.get(), "bumps", path_);
      EXPECT_TRUE(bitwise_equal(read_double_array(bumps.get(), "position", path_, &dims), expected[k].bumps));
      EXPECT_EQ(dims, (std::vector<hsize_t>{5, 3}));
      EXPECT_EQ(read_double_array(bumps.get(), "diameter", path_), std::vector<double>(5, 0.002 * (k + 1)));
      EXPECT_EQ(unit_of(bumps.get(), "position", path_), "m");
      EXPECT_EQ(unit_of(bumps.get(), "diameter", path_), "m");
      Group floor = open_group(g.get(), "floor", path_);
      EXPECT_TRUE(bitwise_equal(read_double_array(floor.get(), "position", path_, &dims), expected[k].floor));
      EXPECT_EQ(dims, (std::vector<hsize_t>{4, 3}));
      EXPECT_EQ(unit_of(floor.get(), "position", path_), "m");
    }
    EXPECT_EQ(read_int64_array(g.get(), "id", path_, &dims), expected[k].id);
    EXPECT_EQ(unit_of(g.get(), "position", path_), "m");
    EXPECT_EQ(unit_of(g.get(), "velocity", path_), "m/s");
    EXPECT_EQ(unit_of(g.get(), "angular_velocity", path_), "rad/s");
    EXPECT_EQ(unit_of(g.get(), "diameter", path_), "m");
  }

  const std::string xdmf = slurp((dir_ / "run.xdmf").string());
  EXPECT_NE(xdmf.find("<Xdmf Version=\"3.0\""), std::string::npos);
  EXPECT_NE(xdmf.find("CollectionType=\"Temporal\""), std::string::npos);
  for (const char* name : {"000000", "000001", "000003"}) {
    for (const char* dataset : {"position", "diameter", "velocity", "id", "material"})
      EXPECT_NE(xdmf.find(std::string("run.h5:/snapshots/") + name + "/" + dataset + "<"), std::string::npos)
          << name << "/" << dataset;
  }
  // Three temporal collections: the particles, the bumps and the floor, each grid its snapshot's.
  for (const char* collection : {"particles", "bumps", "floor"})
    EXPECT_NE(xdmf.find(fmt::format("<Grid Name=\"{}\" GridType=\"Collection\" CollectionType=\"Temporal\">",
                                    collection)),
              std::string::npos)
        << collection;
  for (const char* name : {"000000", "000001", "000002"}) {
    for (const char* dataset : {"bumps/position", "bumps/diameter", "floor/position"})
      EXPECT_NE(xdmf.find(std::string("run.h5:/snapshots/") + name + "/" + dataset + "<"), std::string::npos)
          << name << "/" << dataset;
  }
  EXPECT_EQ(xdmf.find("/snapshots/000003/bumps"), std::string::npos);
  EXPECT_NE(xdmf.find("TopologyType=\"Quadrilateral\" NumberOfElements=\"1\" NodesPerElement=\"4\">\n"
                      "          <DataItem Dimensions=\"1 4\" NumberType=\"Int\" Format=\"XML\">0 1 2 3</DataItem>"),
            std::string::npos);
  EXPECT_EQ(xdmf.find("/snapshots/000002/position"), std::string::npos) << "a grid without particles is left out";
  EXPECT_EQ(xdmf.find("radius"), std::string::npos);
  EXPECT_NE(xdmf.find("<Time Value=\"0.3333333333333333\"/>"), std::string::npos);
  EXPECT_NE(xdmf.find("NumberOfElements=\"7\""), std::string::npos);
  EXPECT_NE(xdmf.find("Dimensions=\"4 3\""), std::string::npos);
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().filename().string().find(".tmp."), std::string::npos) << entry.path();
}

// The sidecar is rewritten at most every few seconds while snapshots come (its cost grows with
// their number), at the first one, and at close: then it lists every snapshot.
TEST_F(RunFileTest, XdmfFollowsTheFirstSnapshotAndListsAllAtClose) {
  RunFile run(path_, kScene, kSeries);
  const std::vector<int64_t> id{1, 2};
  const std::vector<double> pos(6, 0.5), vel(6, 0.0), omega(6, 0.0), radius(2, 0.005);
  run.write_snapshot(0.0, id, pos.data(), vel.data(), omega.data(), radius);
  EXPECT_NE(slurp((dir_ / "run.xdmf").string()).find("/snapshots/000000/position<"), std::string::npos);
  const int n = 200;
  for (int k = 1; k < n; ++k) run.write_snapshot(1e-3 * k, id, pos.data(), vel.data(), omega.data(), radius);
  run.close();
  const std::string xdmf = slurp((dir_ / "run.xdmf").string());
  for (int k = 0; k < n; ++k)
    EXPECT_NE(xdmf.find(fmt::format("/snapshots/{:06d}/position<", k)), std::string::npos) << k;
}

TEST_F(RunFileTest, PassageRowsRoundTrip) {
  const double v[3][3] = {{0.1, -2.5, 0.0}, {-0.0, -1e-300, 7.0}, {1.0 / 3.0, -4.0, 5.0}};
  {
    RunFile run(path_, kScene, kSeries);
    for (int i = 0; i < 3; ++i) run.append_passage(10 + i, 0.1 * i, v[i]);
    EXPECT_EQ(run.passages(), 3u);
  }
  File file = open_file(path_);
  Group passage = open_group(file.get(), "passage", path_);
  EXPECT_EQ(read_int64_array(passage.get(), "id", path_), (std::vector<int64_t>{10, 11, 12}));
  EXPECT_TRUE(bitwise_equal(read_double_array(passage.get(), "time", path_), {0.0, 0.1, 0.2}));
  std::vector<hsize_t> dims;
  EXPECT_TRUE(bitwise_equal(read_double_array(passage.get(), "velocity", path_, &dims),
                            std::vector<double>(&v[0][0], &v[0][0] + 9)));
  EXPECT_EQ(dims, (std::vector<hsize_t>{3, 3}));
  EXPECT_EQ(unit_of(passage.get(), "time", path_), "s");
  EXPECT_EQ(unit_of(passage.get(), "velocity", path_), "m/s");
}

TEST_F(RunFileTest, EmptyRunHasTheWholeLayout) {
  RunFile(path_, "", kSeries).close();
  File file = open_file(path_);
  for (const char* group : {"series", "snapshots", "passage"})
    EXPECT_TRUE(link_exists(file.get(), group, path_));
  EXPECT_FALSE(link_exists(file.get(), "profiles", path_));
  EXPECT_EQ(read_string_dataset(file.get(), "scene", path_), "");
  Group series = open_group(file.get(), "series", path_);
  EXPECT_TRUE(read_double_array(series.get(), "time", path_).empty());
}

TEST_F(RunFileTest, MisuseThrowsIoError) {
  EXPECT_THROW(RunFile(path_, kScene, {{"a", "s"}, {"a", "m"}}), IoError);
  EXPECT_THROW(RunFile(path_, kScene, {{"a/b", "s"}}), IoError);
  EXPECT_THROW(RunFile(path_, kScene, {{"", "s"}}), IoError);
  EXPECT_THROW(RunFile(path_, std::string("a\0b", 3), kSeries), IoError);

  RunFile run(path_, kScene, kSeries);
  EXPECT_THROW(run.append_series({1.0, 2.0}), IoError);
  EXPECT_THROW(run.append_profiles(0.0, {}), IoError);
  EXPECT_THROW(run.define_profiles({0.0}, {0.0}, {{"f", "1"}}), IoError);
  EXPECT_THROW(run.define_profiles({0.0, 1.0}, {1.0}, {{"f", "1"}}), IoError);
  EXPECT_THROW(run.define_profiles({0.0}, {1.0}, {{"time", "s"}}), IoError);
  run.define_profiles({0.0}, {1.0}, {{"f", "1"}});
  EXPECT_THROW(run.define_profiles({0.0}, {1.0}, {{"g", "1"}}), IoError);
  EXPECT_THROW(run.append_profiles(0.0, {{1.0, 2.0}}), IoError);
  EXPECT_THROW(run.append_profiles(0.0, {{1.0}, {2.0}}), IoError);
  const double xyz[3] = {0, 0, 0};
  EXPECT_THROW(run.write_snapshot(0.0, {1}, xyz, xyz, xyz, {}), IoError);
  EXPECT_THROW(run.write_snapshot(0.0, {1}, xyz, nullptr, xyz, {0.5}), IoError);
  run.close();
  EXPECT_THROW(run.append_series({1.0, 2.0, 3.0}), IoError);
  EXPECT_THROW(run.flush(), IoError);
}

TEST_F(RunFileTest, HdfFailureIsOneIoErrorNamingCallAndFileAndPrintsNothing) {
  const std::string missing = (dir_ / "no_such_dir" / "run.h5").string();
  ::testing::internal::CaptureStderr();
  try {
    RunFile run(missing, kScene, kSeries);
    ADD_FAILURE() << "no IoError";
  } catch (const IoError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(missing), std::string::npos) << what;
    EXPECT_NE(what.find("H5Fcreate"), std::string::npos) << what;
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "") << "HDF5 printed its own error stack";

  try {
    check(herr_t{-1}, "H5Xexample", "some/file.h5");
    ADD_FAILURE() << "no IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("some/file.h5: H5Xexample failed"), std::string::npos) << e.what();
  }
  EXPECT_EQ(check(hid_t{5}, "H5Xexample", "f"), 5);
}

// A run killed (SIGKILL, no destructors, no HDF5 shutdown) after a flush leaves a file that opens and
// holds at least the flushed rows, unchanged.
TEST_F(RunFileTest, KilledRunIsReadableUpToLastFlush) {
  const int flushed = 40, total = 90;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      RunFile run(path_, kScene, kSeries);
      const double xyz[6] = {0, 0, 0, 1, 1, 1};
      for (int r = 0; r < total; ++r) {
        run.append_series({0.01 * r, 1.0 - 0.001 * r, r * 1e-6});
        if (r == flushed / 2) run.write_snapshot(0.01 * r, {1, 2}, xyz, xyz, xyz, {0.005, 0.005});
        if (r + 1 == flushed) run.flush();
      }
      ::raise(SIGKILL);
    } catch (...) {
    }
    ::_exit(3);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "child failed before the kill";

  bool sealed = true;
  File file = open_run_file(path_, &sealed);  // a killed run was never sealed: read, seal absent
  EXPECT_FALSE(sealed);
  Group series = open_group(file.get(), "series", path_);
  const std::vector<double> time = read_double_array(series.get(), "time", path_);
  const std::vector<double> holdup = read_double_array(series.get(), "mass_holdup", path_);
  ASSERT_GE(time.size(), static_cast<std::size_t>(flushed));
  ASSERT_LE(time.size(), static_cast<std::size_t>(total));
  for (int r = 0; r < flushed; ++r) {
    EXPECT_EQ(time[r], 0.01 * r);
    EXPECT_EQ(holdup[r], 1.0 - 0.001 * r);
  }
  Group snapshots = open_group(file.get(), "snapshots", path_);
  Group snapshot = open_group(snapshots.get(), "000000", path_);
  EXPECT_EQ(read_double_array(snapshot.get(), "diameter", path_).size(), 2u);
}

// Issue 12 item 13: the run file is sealed at close as the checkpoint is (size and FNV-1a 64 in the
// user block), and open_run_file refuses a broken seal naming the file.
TEST_F(RunFileTest, CloseSealsTheFile) {
  RunFile run(path_, kScene, kSeries);
  run.append_series({0.0, 1.0, 2.0});
  run.flush();
  bool sealed = true;
  open_run_file(path_, &sealed);
  EXPECT_FALSE(sealed) << "a run still being written has no seal, and stays readable";
  run.close();
  const std::string bytes = slurp(path_);
  EXPECT_EQ(bytes.compare(0, 13, "sievedem-run\n"), 0);
  EXPECT_NE(bytes.find(fmt::format("size {:020d}\n", bytes.size())), std::string::npos);
  open_run_file(path_, &sealed);
  EXPECT_TRUE(sealed);
  // HDF5 still reads it as a plain HDF5 file (h5py, h5dump, scripts/plot_run.py).
  File file = open_file(path_);
  Group series = open_group(file.get(), "series", path_);
  EXPECT_EQ(read_double_array(series.get(), "mass_holdup", path_), std::vector<double>{1.0});
}

TEST_F(RunFileTest, BrokenSealIsRefusedNamingTheFile) {
  {
    RunFile run(path_, kScene, kSeries);
    for (int r = 0; r < 50; ++r) run.append_series({0.01 * r, 1.0, 2.0});
    const double xyz[6] = {0, 0, 0, 1, 1, 1};
    run.write_snapshot(0.0, {1, 2}, xyz, xyz, xyz, {0.005, 0.005});
    run.close();
  }
  const std::string good = slurp(path_);
  const std::string bad = (dir_ / "bad.h5").string();
  auto refused = [&](const std::string& bytes, const std::string& needle, const std::string& label) {
    std::ofstream(bad, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    try {
      open_run_file(bad, nullptr);
      ADD_FAILURE() << label << ": read without notice";
    } catch (const IoError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(bad), std::string::npos) << label << ": " << what;
      EXPECT_NE(what.find(needle), std::string::npos) << label << ": " << what;
    }
  };
  // Every 97th byte (97 is prime to HDF5's 8-byte fields), flipped: the header's or the data's.
  int tried = 0;
  for (std::size_t at = 0; at < good.size(); at += 97, ++tried) {
    std::string bytes = good;
    bytes[at] = static_cast<char>(bytes[at] ^ 0x01);
    const bool in_header = at < 60;
    refused(bytes, in_header ? "run file" : "damaged", fmt::format("byte {} flipped", at));
  }
  EXPECT_GT(tried, 50);
  refused(good.substr(0, good.size() - 1), "truncated", "cut by a byte");
  refused(good.substr(0, 300), "truncated", "cut inside the header");
  refused(good + std::string(16, '\0'), "damaged", "extended");
  refused(std::string(512, '\0') + "not hdf5", "not a sievedem run file", "NUL user block, no HDF5");
}

// What a restart copies from the continued run's file: the first rows and snapshots, bit for bit.
TEST_F(RunFileTest, HistoryCarriesProfilesAndSnapshotsBitForBit) {
  std::mt19937_64 rng(12);
  const std::vector<double> lower{0.0, 0.01, 0.02}, upper{0.01, 0.02, 0.03};
  const std::vector<Column> fields{{"solid_fraction", "1"}, {"velocity_y", "m/s"}};
  std::vector<std::vector<double>> rows;
  std::vector<double> times;
  {
    RunFile run(path_, kScene, kSeries);
    run.define_profiles(lower, upper, fields);
    for (int r = 0; r < 5; ++r) {
      times.push_back(0.01 * r);
      run.append_series({times.back(), 1.0, 2.0});
      rows.push_back(random_doubles(rng, 6));
      run.append_profiles(times.back(), {{rows.back().begin(), rows.back().begin() + 3},
                                          {rows.back().begin() + 3, rows.back().end()}});
      const std::vector<double> xyz = random_doubles(rng, 6);
      SnapshotScene scene;
      scene.step = 10 * r + 1;
      scene.material = {1, 0};
      scene.bump_position = random_doubles(rng, 3);
      scene.bump_diameter = {0.003};
      scene.floor_corners = random_doubles(rng, 12);
      run.write_snapshot(times.back(), {7, 9}, xyz.data(), xyz.data(), xyz.data(), {0.005, 0.004}, scene);
    }
    run.close();
  }
  const std::vector<double> first3(times.begin(), times.begin() + 3);
  const RunFileHistory h = read_run_history(path_, first3, fields, 3, 2);
  ASSERT_EQ(h.profile_time.size(), 3u);
  ASSERT_EQ(h.snapshots.size(), 2u);
  ASSERT_EQ(h.profiles.size(), 2u);
  for (int r = 0; r < 3; ++r)
    for (int z = 0; z < 3; ++z) {
      EXPECT_EQ(std::memcmp(&h.profiles[0][3 * r + z], &rows[r][z], 8), 0);
      EXPECT_EQ(std::memcmp(&h.profiles[1][3 * r + z], &rows[r][3 + z], 8), 0);
    }
  EXPECT_EQ(h.snapshots[1].time, 0.01);
  EXPECT_EQ(h.snapshots[1].id, (std::vector<int64_t>{7, 9}));

  const std::string copy = (dir_ / "copy.h5").string();
  {
    RunFile run(copy, kScene, kSeries);
    run.define_profiles(lower, upper, fields);
    for (double t : first3) run.append_series({t, 1.0, 2.0});
    run.append_history(h);
    EXPECT_EQ(run.profile_rows(), 3u);
    EXPECT_EQ(run.snapshots(), 2u);
    run.close();
  }
  const RunFileHistory back = read_run_history(copy, first3, fields, 3, 2);
  EXPECT_TRUE(bitwise_equal(back.profiles[0], h.profiles[0]));
  EXPECT_TRUE(bitwise_equal(back.profiles[1], h.profiles[1]));
  EXPECT_TRUE(bitwise_equal(back.snapshots[1].position, h.snapshots[1].position));
  // Radii come back from the stored diameters exactly, with the step, materials, bumps and floor.
  EXPECT_EQ(h.snapshots[1].radius, (std::vector<double>{0.005, 0.004}));
  EXPECT_EQ(h.snapshots[1].scene.step, 11);
  EXPECT_EQ(h.snapshots[1].scene.material, (std::vector<int>{1, 0}));
  EXPECT_EQ(h.snapshots[1].scene.bump_diameter, std::vector<double>{0.003});
  EXPECT_EQ(h.snapshots[1].scene.floor_corners.size(), 12u);
  EXPECT_TRUE(bitwise_equal(back.snapshots[1].scene.bump_position, h.snapshots[1].scene.bump_position));
  EXPECT_TRUE(bitwise_equal(back.snapshots[1].scene.floor_corners, h.snapshots[1].scene.floor_corners));
  EXPECT_EQ(back.snapshots[1].radius, h.snapshots[1].radius);

  // Another run's file, or one shorter than the checkpoint says, is refused naming the file.
  auto refused = [&](auto&& read, const std::string& needle) {
    try {
      read();
      ADD_FAILURE() << "expected an IoError containing " << needle;
    } catch (const IoError& e) {
      EXPECT_NE(std::string(e.what()).find(path_), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  refused([&] { read_run_history(path_, {0.0, 0.02}, fields, 2, 1); }, "another run's");
  refused([&] { read_run_history(path_, times, fields, 6, 0); }, "has 5 rows");
  refused([&] { read_run_history(path_, times, fields, 5, 6); }, "/snapshots/000005 is missing");
}

class CsvSeriesTest : public RunFileTest {};

TEST_F(CsvSeriesTest, HeaderRowsFullPrecisionFlushedEachRow) {
  const std::string csv = (dir_ / "series.csv").string();
  std::mt19937_64 rng(4);
  const std::vector<double> a = random_doubles(rng, 20), b = random_doubles(rng, 20);
  CsvSeries out(csv, {{"time", "s"}, {"mass_holdup", "1"}});
  EXPECT_EQ(slurp(csv), "time [s],mass_holdup [1]\n");
  for (std::size_t r = 0; r < a.size(); ++r) out.append({a[r], b[r]});
  EXPECT_EQ(out.rows(), a.size());

  std::istringstream lines(slurp(csv));  // read while still open: every row is already flushed
  std::string line;
  std::getline(lines, line);
  for (std::size_t r = 0; r < a.size(); ++r) {
    ASSERT_TRUE(std::getline(lines, line));
    const std::size_t comma = line.find(',');
    ASSERT_NE(comma, std::string::npos);
    const double x = std::strtod(line.substr(0, comma).c_str(), nullptr);
    const double y = std::strtod(line.substr(comma + 1).c_str(), nullptr);
    EXPECT_EQ(std::memcmp(&x, &a[r], sizeof x), 0) << line;
    EXPECT_EQ(std::memcmp(&y, &b[r], sizeof y), 0) << line;
  }
  EXPECT_FALSE(std::getline(lines, line));
  EXPECT_THROW(out.append({1.0}), IoError);
  out.close();
  EXPECT_THROW(out.append({1.0, 2.0}), IoError);
}

TEST_F(CsvSeriesTest, RefusesNamesThatBreakTheHeaderAndUnwritablePaths) {
  const std::string csv = (dir_ / "series.csv").string();
  EXPECT_THROW(CsvSeries(csv, {{"a,b", "s"}}), IoError);
  EXPECT_THROW(CsvSeries(csv, {{"a", "[s]"}}), IoError);
  EXPECT_THROW(CsvSeries(csv, {{"", "s"}}), IoError);
  EXPECT_THROW(CsvSeries((dir_ / "missing" / "x.csv").string(), {{"a", "s"}}), IoError);
}

}  // namespace
}  // namespace sievedem::io
