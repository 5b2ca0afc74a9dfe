// write_file_atomically: the new contents whole, or (on any failure) the old file as it was and no
// temporary beside it.
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <csignal>
#include <string>

#include "../cli/cli_test_util.hpp"
#include "core/atomic_file.hpp"

namespace sievedem {
namespace {

using namespace testing_cli;

void expect_no_temporary(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << "left " << e.path();
}

TEST(AtomicFile, WritesAndReplacesWholeFiles) {
  TempDir tmp("atomic");
  const std::string path = (tmp.path / "out.txt").string();
  write_file_atomically(path, "first\n");
  EXPECT_EQ(slurp(path), "first\n");
  write_file_atomically(path, "second, longer\n");
  EXPECT_EQ(slurp(path), "second, longer\n");
  write_file_atomically(path, "");
  EXPECT_EQ(slurp(path), "");
  expect_no_temporary(tmp.path);
}

TEST(AtomicFile, AMissingFolderNamesTheFileAndErrno) {
  TempDir tmp("atomic");
  const std::string path = (tmp.path / "absent" / "out.txt").string();
  try {
    write_file_atomically(path, "x");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path + ".tmp."), std::string::npos) << what;
    EXPECT_NE(what.find("No such file or directory"), std::string::npos) << what;
  }
}

// A short write (here the file-size limit, EFBIG, as a full disk gives ENOSPC) keeps the old file.
TEST(AtomicFile, AShortWriteKeepsTheOldFileAndRemovesTheTemporary) {
  TempDir tmp("atomic");
  const std::string path = (tmp.path / "out.txt").string();
  write_file_atomically(path, "old\n");
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  rlimit small = saved;
  small.rlim_cur = 4096;
  const auto previous = std::signal(SIGXFSZ, SIG_IGN);
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  bool threw = false;
  std::string what;
  try {
    write_file_atomically(path, std::string(100000, 'x'));
  } catch (const std::runtime_error& e) {
    threw = true;
    what = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, previous);
  EXPECT_TRUE(threw);
  EXPECT_NE(what.find("cannot write"), std::string::npos) << what;
  EXPECT_EQ(slurp(path), "old\n");
  expect_no_temporary(tmp.path);
}

// A rename that fails (path is a folder) removes the temporary and leaves what was at path.
TEST(AtomicFile, AFailedRenameRemovesTheTemporary) {
  TempDir tmp("atomic");
  const fs::path dir = tmp.path / "taken";
  fs::create_directories(dir / "inside");
  EXPECT_THROW(write_file_atomically(dir.string(), "x"), std::runtime_error);
  EXPECT_TRUE(fs::is_directory(dir / "inside"));
  expect_no_temporary(tmp.path);
}

TEST(AtomicFile, AFileTooLargeForTheDiskThrowsAndLeavesTheOldOne) {
  TempDir tmp("atomicfull");
  SmallDisk disk(tmp.path / "disk", "64k");
  if (!disk.ok) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  const std::string path = (disk.path / "final.csv").string();
  write_file_atomically(path, "old\n");
  EXPECT_THROW(write_file_atomically(path, std::string(200000, 'x')), std::runtime_error);
  EXPECT_EQ(slurp(path), "old\n");
  expect_no_temporary(disk.path);
}

}  // namespace
}  // namespace sievedem
