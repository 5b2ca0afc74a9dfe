// The LAMMPS text dump: the exact ITEM layout OVITO and read_dump expect, every value back bit for
// bit (the shortest round-trip form), the box flags from the periodic axes, the non-periodic bounds
// holding every sphere, and the single / per-snapshot files.
#include "io/lammps_dump.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "../cli/cli_test_util.hpp"
#include "core/atomic_file.hpp"
#include "io/hdf5_util.hpp"
#include "io/text_output.hpp"

namespace sievedem::io {
namespace {

namespace fs = std::filesystem;
using testing_cli::TempDir;

struct Parsed {
  int64_t step = -1;
  std::size_t n = 0;
  std::string bounds_line, atoms_line;
  double lo[3], hi[3];
  std::vector<int64_t> id;
  std::vector<int> type;
  std::vector<double> x, v, r;
};

// Reads one frame the way LAMMPS's reader does: ITEM lines, then whitespace-separated numbers.
Parsed parse(std::istream& in) {
  Parsed p;
  std::string line;
  auto expect_line = [&](const std::string& want) {
    std::getline(in, line);
    EXPECT_EQ(line, want);
  };
  expect_line("ITEM: TIMESTEP");
  std::getline(in, line);
  p.step = std::stoll(line);
  expect_line("ITEM: NUMBER OF ATOMS");
  std::getline(in, line);
  p.n = std::stoul(line);
  std::getline(in, p.bounds_line);
  for (int k = 0; k < 3; ++k) {
    std::getline(in, line);
    std::istringstream s(line);
    s >> p.lo[k] >> p.hi[k];
  }
  std::getline(in, p.atoms_line);
  for (std::size_t i = 0; i < p.n; ++i) {
    std::getline(in, line);
    std::istringstream s(line);
    int64_t id;
    int type;
    double x[3], v[3], r;
    s >> id >> type >> x[0] >> x[1] >> x[2] >> v[0] >> v[1] >> v[2] >> r;
    EXPECT_FALSE(s.fail()) << line;
    p.id.push_back(id);
    p.type.push_back(type);
    p.x.insert(p.x.end(), x, x + 3);
    p.v.insert(p.v.end(), v, v + 3);
    p.r.push_back(r);
  }
  return p;
}

bool bitwise_equal(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

struct Sample {
  std::vector<int64_t> id{4, 11, 7};  // sievedem ids start at 0
  std::vector<int> material{0, 1, 0};
  std::vector<double> x, v, r;
  Sample() {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int i = 0; i < 9; ++i) x.push_back(0.5 + 0.4 * u(rng));  // inside [0.1, 0.9]
    for (int i = 0; i < 9; ++i) v.push_back(u(rng) / 3.0);
    for (int i = 0; i < 3; ++i) r.push_back(0.01 + 1e-3 * i + 1e-17 * u(rng));
  }
  DumpFrame frame(int64_t step) const {
    DumpFrame f;
    f.step = step;
    f.lo = {0, 0, 0};
    f.hi = {1, 0, 1};  // a cell with no y length: y bounds from the spheres
    f.periodic = {true, false, true};
    f.id = &id;
    f.material = &material;
    f.position = x.data();
    f.velocity = v.data();
    f.radius = &r;
    return f;
  }
};

TEST(LammpsDump, FrameHasTheLammpsLayoutAndEveryValueBackBitForBit) {
  const Sample s;
  std::istringstream in(format_dump_frame(s.frame(123456)));
  const Parsed p = parse(in);
  EXPECT_EQ(p.step, 123456);
  EXPECT_EQ(p.n, 3u);
  EXPECT_EQ(p.bounds_line, "ITEM: BOX BOUNDS pp ff pp");
  EXPECT_EQ(p.atoms_line, "ITEM: ATOMS id type x y z vx vy vz radius");
  EXPECT_EQ(p.id, (std::vector<int64_t>{5, 12, 8}));  // sievedem id + 1: LAMMPS ids start at 1
  EXPECT_EQ(p.type, (std::vector<int>{1, 2, 1}));  // material + 1
  EXPECT_TRUE(bitwise_equal(p.x, s.x));
  EXPECT_TRUE(bitwise_equal(p.v, s.v));
  EXPECT_TRUE(bitwise_equal(p.r, s.r));
  EXPECT_EQ(p.lo[0], 0.0);
  EXPECT_EQ(p.hi[0], 1.0);
  EXPECT_EQ(p.lo[2], 0.0);
  EXPECT_EQ(p.hi[2], 1.0);
  // The fixed y bounds hold every sphere whole, and touch the outermost ones.
  double lo = 1e300, hi = -1e300;
  for (int i = 0; i < 3; ++i) {
    lo = std::min(lo, s.x[3 * i + 1] - s.r[i]);
    hi = std::max(hi, s.x[3 * i + 1] + s.r[i]);
  }
  EXPECT_EQ(p.lo[1], lo);
  EXPECT_EQ(p.hi[1], hi);
  std::string rest;
  EXPECT_FALSE(std::getline(in, rest)) << "nothing after the atoms: " << rest;
}

TEST(LammpsDump, AllPeriodicAndAllFixedFlags) {
  Sample s;
  DumpFrame f = s.frame(0);
  f.periodic = {true, true, true};
  f.hi = {1, 1, 1};
  EXPECT_NE(format_dump_frame(f).find("ITEM: BOX BOUNDS pp pp pp\n0 1\n0 1\n0 1\n"), std::string::npos);
  f.periodic = {false, false, false};
  EXPECT_NE(format_dump_frame(f).find("ITEM: BOX BOUNDS ff ff ff\n0 1\n"), std::string::npos);
}

TEST(LammpsDump, BadFramesAndModesAreRefused) {
  Sample s;
  DumpFrame f = s.frame(0);
  const std::vector<double> two{0.01, 0.01};
  f.radius = &two;
  EXPECT_THROW(format_dump_frame(f), IoError);
  f = s.frame(0);
  const std::vector<int> negative{0, -1, 0};
  f.material = &negative;
  EXPECT_THROW(format_dump_frame(f), IoError);
  EXPECT_EQ(parse_dump_mode("none"), DumpMode::none);
  EXPECT_EQ(parse_dump_mode("single"), DumpMode::single);
  EXPECT_EQ(parse_dump_mode("per_snapshot"), DumpMode::per_snapshot);
  EXPECT_THROW(parse_dump_mode("one"), IoError);
}

TEST(LammpsDump, SingleFileAppendsFramesAndStartsEmpty) {
  TempDir tmp("dump-single");
  write_file_atomically((tmp.path / "dump.lammpstrj").string(), "an earlier run's frames\n");
  const Sample s;
  LammpsDump dump(tmp.path.string(), DumpMode::single);
  EXPECT_EQ(read_file_text((tmp.path / "dump.lammpstrj").string()), "");
  dump.write(s.frame(10));
  dump.write(s.frame(20));
  std::ifstream in(tmp.path / "dump.lammpstrj");
  EXPECT_EQ(parse(in).step, 10);
  EXPECT_EQ(parse(in).step, 20);
  EXPECT_EQ(dump.frames(), 2u);
}

TEST(LammpsDump, PerSnapshotWritesOneFileEachAndRemovesEarlierFrames) {
  TempDir tmp("dump-per");
  fs::create_directories(tmp.path / "dump");
  write_file_atomically((tmp.path / "dump" / "000005.lammpstrj").string(), "stale\n");
  write_file_atomically((tmp.path / "dump" / "notes.txt").string(), "mine\n");
  const Sample s;
  LammpsDump dump(tmp.path.string(), DumpMode::per_snapshot);
  EXPECT_FALSE(fs::exists(tmp.path / "dump" / "000005.lammpstrj"));
  EXPECT_TRUE(fs::exists(tmp.path / "dump" / "notes.txt"));
  dump.write(s.frame(1));
  dump.write(s.frame(2));
  for (int k = 0; k < 2; ++k) {
    std::ifstream in(tmp.path / "dump" / fmt::format("{:06d}.lammpstrj", k));
    EXPECT_EQ(parse(in).step, k + 1);
  }
}

}  // namespace
}  // namespace sievedem::io
