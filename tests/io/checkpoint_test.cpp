// Checkpoints round-trip bit for bit, replace an existing file only whole, and every damaged, foreign
// or off-schema file is refused with an IoError (never a crash, never partial data).
#include "io/checkpoint.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <string>

#include "io/run_file.hpp"

namespace sievedem::io {
namespace {

namespace fs = std::filesystem;

class CheckpointTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::path(::testing::TempDir()) / "sievedem_checkpoint_XXXXXX").string();
    ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
    path_ = (dir_ / "state.chk").string();
  }
  void TearDown() override {
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add);
    fs::remove_all(dir_);
  }

  std::vector<std::string> leftovers() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(dir_))
      if (entry.path().filename().string().find(".tmp.") != std::string::npos)
        names.push_back(entry.path().filename().string());
    return names;
  }

  fs::path dir_;
  std::string path_;
};

Checkpoint sample(uint64_t seed, std::size_t n = 50) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> mantissa(-1.0, 1.0);
  std::uniform_int_distribution<int> exponent(-1000, 1000);
  Checkpoint cp;
  std::vector<double> state(9 * n);
  for (double& x : state) x = std::ldexp(mantissa(rng), exponent(rng));  // includes subnormals
  state[0] = -0.0;
  state[1] = std::numeric_limits<double>::infinity();
  uint64_t nan_bits = 0x7ff8000000012345ULL;  // a quiet NaN with a payload: kept bit for bit
  std::memcpy(&state[2], &nan_bits, sizeof nan_bits);
  cp.real["state"] = state;
  cp.real["diameter"] = std::vector<double>(n, 0.01);
  cp.real["tangential_spring"] = {};
  std::vector<int64_t> ids(n);
  for (std::size_t i = 0; i < n; ++i) ids[i] = static_cast<int64_t>(rng());
  ids[0] = std::numeric_limits<int64_t>::min();
  ids[1] = std::numeric_limits<int64_t>::max();
  cp.integer["id"] = ids;
  cp.integer["pair_i"] = {0, 1, 2};
  cp.integer["pair_j"] = {3, 4, 5};
  cp.text["scene"] = "[scene]\nname = \"sieve\" # ü\n\tdt = 1.77e-6\n";
  cp.text["rng"] = "13 9876543210 42";
  cp.text["empty"] = "";
  cp.scalar["time"] = 0.123456789012345678;
  cp.scalar["step"] = 123456789.0;
  cp.scalar["negative_zero"] = -0.0;
  return cp;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

void spit(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Expects read_checkpoint(path) to throw an IoError whose message names the file and contains `needle`.
void expect_refused(const std::string& path, const std::string& needle) {
  try {
    read_checkpoint(path);
    ADD_FAILURE() << "read_checkpoint returned data; expected an IoError containing '" << needle << "'";
  } catch (const IoError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << what;
  }
}

// An HDF5 file built by hand with the user block, then sealed like a real checkpoint, so that the
// reader's schema checks (not its integrity check) are what refuse it.
void craft(const std::string& path, const std::function<void(hid_t)>& fill) {
  PropertyList create(H5Pcreate(H5P_FILE_CREATE));
  ASSERT_GE(H5Pset_userblock(create.get(), detail::kCheckpointUserBlock), 0);
  File file = create_file(path, create.get());
  fill(file.get());
  file.close("H5Fclose", path);
  detail::seal_checkpoint_file(path);
}

// A valid layout, before the test breaks one thing.
void valid_root(hid_t file, const std::string& path, const char* format = "sievedem-checkpoint",
                int64_t version = 3, uint64_t checksum = content_checksum(Checkpoint{})) {
  write_string_attribute(file, "format", format, path);
  write_int64_attribute(file, "format_version", version, path);
  write_uint64_attribute(file, "content_fnv1a64", checksum, path);
  for (const char* group : {"real", "integer", "text", "scalar"}) create_group(file, group, path);
}

TEST_F(CheckpointTest, RoundTripsBitForBit) {
  const Checkpoint cp = sample(1);
  write_checkpoint(path_, cp);
  const Checkpoint back = read_checkpoint(path_);
  EXPECT_TRUE(back == cp);
  ASSERT_EQ(back.real.at("state").size(), cp.real.at("state").size());
  EXPECT_EQ(
      std::memcmp(back.real.at("state").data(), cp.real.at("state").data(), cp.real.at("state").size() * 8),
      0);
  EXPECT_EQ(back.text.at("scene"), cp.text.at("scene"));
  EXPECT_EQ(back.text.at("empty"), "");
  EXPECT_TRUE(back.real.at("tangential_spring").empty());
  EXPECT_EQ(content_checksum(back), content_checksum(cp));
  EXPECT_TRUE(leftovers().empty());
}

TEST_F(CheckpointTest, EmptyCheckpointRoundTrips) {
  write_checkpoint(path_, Checkpoint{});
  EXPECT_TRUE(read_checkpoint(path_) == Checkpoint{});
}

TEST_F(CheckpointTest, EqualityAndChecksumSeeEveryBit) {
  Checkpoint a = sample(2), b = a;
  b.scalar["negative_zero"] = 0.0;
  EXPECT_FALSE(a == b);
  EXPECT_NE(content_checksum(a), content_checksum(b));
  b = a;
  b.real["state"].back() = std::nextafter(b.real["state"].back(), 2.0);
  EXPECT_FALSE(a == b);
  EXPECT_NE(content_checksum(a), content_checksum(b));
  b = a;
  b.text["x"] = "";  // a new empty entry changes the checksum too
  EXPECT_NE(content_checksum(a), content_checksum(b));
}

TEST_F(CheckpointTest, OverwriteReplacesWholeFile) {
  write_checkpoint(path_, sample(1));
  const Checkpoint second = sample(2, 7);
  write_checkpoint(path_, second);
  EXPECT_TRUE(read_checkpoint(path_) == second);
  EXPECT_TRUE(leftovers().empty());
}

TEST_F(CheckpointTest, FailedWriteLeavesExistingCheckpointIntact) {
  const Checkpoint first = sample(1);
  write_checkpoint(path_, first);
  const std::string before = slurp(path_);

  // The temporary cannot be created (a directory is in its place): works even as root.
  const fs::path blocker = path_ + ".tmp." + std::to_string(::getpid());
  fs::create_directory(blocker);
  EXPECT_THROW(write_checkpoint(path_, sample(2)), IoError);
  fs::remove(blocker);
  EXPECT_EQ(slurp(path_), before);

  // A name HDF5 cannot hold: refused before anything is written.
  Checkpoint bad = sample(2);
  bad.real["a/b"] = {1.0};
  EXPECT_THROW(write_checkpoint(path_, bad), IoError);
  EXPECT_EQ(slurp(path_), before);
  EXPECT_TRUE(read_checkpoint(path_) == first);
  EXPECT_TRUE(leftovers().empty());

  // An unwritable directory (root writes anyway, so only checked for other users).
  if (::geteuid() != 0) {
    fs::permissions(dir_, fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_THROW(write_checkpoint(path_, sample(2)), IoError);
    fs::permissions(dir_, fs::perms::owner_all);
    EXPECT_EQ(slurp(path_), before);
  }
}

TEST_F(CheckpointTest, FailedRenameRemovesTheTemporary) {
  const std::string occupied = (dir_ / "occupied").string();
  fs::create_directories(fs::path(occupied) / "child");  // rename() cannot replace a non-empty directory
  EXPECT_THROW(write_checkpoint(occupied, sample(1)), IoError);
  EXPECT_TRUE(fs::is_directory(fs::path(occupied) / "child"));
  EXPECT_TRUE(leftovers().empty());
}

TEST_F(CheckpointTest, MissingFileIsRefused) { expect_refused(path_, "No such file"); }

TEST_F(CheckpointTest, DirectoryIsRefused) { expect_refused(dir_.string(), "not a regular file"); }

TEST_F(CheckpointTest, GarbageIsRefused) {
  std::mt19937_64 rng(5);
  std::string garbage(4096, '\0');
  for (char& c : garbage) c = static_cast<char>(rng());
  spit(path_, garbage);
  expect_refused(path_, "not a sievedem checkpoint");
  spit(path_, "");
  expect_refused(path_, "empty");
  spit(path_, "time,mass_holdup\n0,1\n");
  expect_refused(path_, "not a sievedem checkpoint");
  // Right magic line, rubbish after it.
  spit(path_, std::string("sievedem-checkpoint\n") + garbage);
  expect_refused(path_, "header damaged");
}

TEST_F(CheckpointTest, TruncatedFileIsRefusedAtEveryLength) {
  write_checkpoint(path_, sample(3));
  const std::string bytes = slurp(path_);
  const std::string cut = (dir_ / "cut.chk").string();
  std::vector<std::size_t> lengths{1, 10, 19, 20, 100, 511, 512, 513, 520, 1024, bytes.size() - 1};
  for (std::size_t k = 1; k < 16; ++k) lengths.push_back(bytes.size() * k / 16);
  for (std::size_t length : lengths) {
    SCOPED_TRACE(length);
    spit(cut, bytes.substr(0, length));
    expect_refused(cut, "truncated");
  }
  spit(cut, bytes + "x");  // one byte too many
  expect_refused(cut, "damaged");
}

// Every byte of the header and the HDF5 superblock region, then every 7th byte (7 is prime to the
// 8-byte words, so all positions within a word are hit). FNV-1a changes its state bijectively per
// byte, so any single-byte change is caught with certainty; flipping each of the 8 bits of every byte
// of a 15 KiB checkpoint (and cutting it at every length) was checked once outside the suite.
TEST_F(CheckpointTest, FlippedBytesAreRefused) {
  write_checkpoint(path_, sample(4, 4));
  const std::string bytes = slurp(path_);
  const int fd = ::open(path_.c_str(), O_WRONLY);
  ASSERT_GE(fd, 0);
  constexpr std::size_t kEveryByteBelow = 1024, kStride = 7;
  for (std::size_t offset = 0; offset < bytes.size(); offset += offset < kEveryByteBelow ? 1 : kStride) {
    const char flipped = static_cast<char>(bytes[offset] ^ 0x10);
    ASSERT_EQ(::pwrite(fd, &flipped, 1, static_cast<off_t>(offset)), 1);
    try {
      read_checkpoint(path_);
      ADD_FAILURE() << "flipping byte " << offset << " of " << bytes.size() << " went unnoticed";
    } catch (const IoError&) {
    }
    ASSERT_EQ(::pwrite(fd, &bytes[offset], 1, static_cast<off_t>(offset)), 1);
  }
  ::close(fd);
  EXPECT_TRUE(read_checkpoint(path_) == sample(4, 4)) << "the flips were all undone";
}

TEST_F(CheckpointTest, WrongFormatTagIsRefused) {
  craft(path_, [&](hid_t file) { valid_root(file, path_, "sievedem-run"); });
  expect_refused(path_, "format is 'sievedem-run'");
  // A run file handed over by mistake.
  const std::string run = (dir_ / "run.h5").string();
  RunFile(run, "[scene]\n", {{"time", "s"}}).close();
  expect_refused(run, "format 'sievedem-run'");
}

TEST_F(CheckpointTest, UnknownFormatVersionIsRefused) {
  craft(path_, [&](hid_t file) { valid_root(file, path_, "sievedem-checkpoint", 1); });
  expect_refused(path_, "format_version 1");
  // The same in the integrity header: refused before the file is parsed.
  write_checkpoint(path_, sample(1));
  std::string bytes = slurp(path_);
  const std::size_t at = bytes.find("format_version 3\n");
  ASSERT_NE(at, std::string::npos);
  bytes[at + std::strlen("format_version ")] = '7';
  spit(path_, bytes);
  expect_refused(path_, "format_version 7");
}

TEST_F(CheckpointTest, ContentChecksumMismatchIsRefused) {
  craft(path_, [&](hid_t file) {
    valid_root(file, path_, "sievedem-checkpoint", 3, content_checksum(Checkpoint{}) ^ 1);
  });
  expect_refused(path_, "content checksum");
  craft(path_, [&](hid_t file) {  // values that do not match the recorded checksum
    valid_root(file, path_);
    Group real = open_group(file, "real", path_);
    const double x = 1.0;
    write_double_array(real.get(), "x", {1}, &x, path_);
  });
  expect_refused(path_, "content checksum");
  craft(path_, [&](hid_t file) { valid_root(file, path_); });  // control: the crafted layout itself is valid
  EXPECT_TRUE(read_checkpoint(path_) == Checkpoint{});
}

TEST_F(CheckpointTest, UnexpectedTypesAndObjectsAreRefused) {
  auto with = [&](const char* group, const std::function<void(hid_t)>& add) {
    craft(path_, [&](hid_t file) {
      valid_root(file, path_);
      Group g = open_group(file, group, path_);
      add(g.get());
    });
  };
  const int32_t small[2] = {1, 2};
  auto int32_dataset = [&](hid_t loc, const char* name) {
    Dataspace space(H5Screate_simple(1, std::vector<hsize_t>{2}.data(), nullptr));
    Dataset d(H5Dcreate2(loc, name, H5T_STD_I32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    H5Dwrite(d.get(), H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, small);
  };
  const double two[2] = {1.0, 2.0};
  const int64_t ints[2] = {1, 2};

  with("real", [&](hid_t g) { int32_dataset(g, "x"); });
  expect_refused(path_, "is not of type 64-bit IEEE float");
  with("real", [&](hid_t g) {
    Dataspace space(H5Screate_simple(1, std::vector<hsize_t>{2}.data(), nullptr));
    Dataset d(H5Dcreate2(g, "x", H5T_IEEE_F32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    H5Dwrite(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, two);
  });
  expect_refused(path_, "is not of type 64-bit IEEE float");
  with("real", [&](hid_t g) { write_double_array(g, "x", {1, 2}, two, path_); });
  expect_refused(path_, "rank 2");
  with("real", [&](hid_t g) { create_group(g, "x", path_); });
  expect_refused(path_, "is not a dataset");
  with("integer", [&](hid_t g) { write_double_array(g, "x", {2}, two, path_); });
  expect_refused(path_, "is not of type 64-bit signed integer");
  with("integer", [&](hid_t g) { int32_dataset(g, "x"); });
  expect_refused(path_, "is not of type 64-bit signed integer");
  with("text", [&](hid_t g) { write_int64_array(g, "x", {2}, ints, path_); });
  expect_refused(path_, "is not a string");
  with("text", [&](hid_t g) {
    Datatype type(H5Tcopy(H5T_C_S1));
    H5Tset_size(type.get(), H5T_VARIABLE);
    Dataspace space(H5Screate(H5S_SCALAR));
    Dataset d(H5Dcreate2(g, "x", type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    const char* text = "hello";
    H5Dwrite(d.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &text);
  });
  expect_refused(path_, "variable-length");
  with("scalar", [&](hid_t g) { write_double_array(g, "x", {2}, two, path_); });
  expect_refused(path_, "rank 1");
  with("scalar", [&](hid_t g) { write_int64_array(g, "x", {}, ints, path_); });
  expect_refused(path_, "is not of type 64-bit IEEE float");

  craft(path_, [&](hid_t file) {
    valid_root(file, path_);
    create_group(file, "extra", path_);
  });
  expect_refused(path_, "expected exactly real, integer, text, scalar");
  craft(path_, [&](hid_t file) {
    write_string_attribute(file, "format", "sievedem-checkpoint", path_);
    write_int64_attribute(file, "format_version", 3, path_);
    write_uint64_attribute(file, "content_fnv1a64", content_checksum(Checkpoint{}), path_);
    create_group(file, "real", path_);
  });
  expect_refused(path_, "expected exactly real, integer, text, scalar");
  craft(path_, [&](hid_t file) { write_int64_attribute(file, "format", 1, path_); });
  expect_refused(path_, "attribute 'format' is not a string");
  craft(path_, [&](hid_t file) { write_string_attribute(file, "format", "sievedem-checkpoint", path_); });
  expect_refused(path_, "attribute 'format_version' is missing");
}

}  // namespace
}  // namespace sievedem::io
