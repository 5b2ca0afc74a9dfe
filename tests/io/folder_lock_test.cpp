// FolderLock: one writer per output folder, the second refused naming the folder and the holder's pid.
#include <gtest/gtest.h>

#include <unistd.h>

#include "../cli/cli_test_util.hpp"
#include "io/folder_lock.hpp"

namespace sievedem::io {
namespace {

using namespace testing_cli;

TEST(FolderLock, ASecondWriterIsRefusedByNameUntilTheFirstReleases) {
  TempDir tmp("lock");
  const std::string dir = tmp.path.string();
  FolderLock first = FolderLock::acquire(dir);
  EXPECT_TRUE(first.held());
  EXPECT_EQ(slurp(tmp.path / kLockFileName), std::to_string(::getpid()) + "\n");
  pid_t holder = 0;
  EXPECT_FALSE(FolderLock::try_acquire(dir, &holder));  // a second open file description conflicts
  EXPECT_EQ(holder, ::getpid());
  try {
    FolderLock::acquire(dir);
    ADD_FAILURE() << "a second lock was granted";
  } catch (const IoError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(dir + ": in use by another sievedem (pid " + std::to_string(::getpid()) + ",", 0), 0u) << m;
  }
  first.release();
  EXPECT_TRUE(FolderLock::try_acquire(dir));
  FolderLock moved = FolderLock::acquire(dir);
  FolderLock other = std::move(moved);
  EXPECT_FALSE(moved.held());
  EXPECT_TRUE(other.held());
  EXPECT_FALSE(FolderLock::try_acquire(dir));
}

TEST(FolderLock, TheLockDiesWithItsProcess) {
  TempDir tmp("lockdeath");
  const std::string dir = tmp.path.string();
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  if (child == 0) {
    FolderLock l = FolderLock::acquire(dir);
    (void)!::write(ready[1], "x", 1);
    ::pause();
    ::_exit(0);
  }
  char c;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  pid_t holder = 0;
  EXPECT_FALSE(FolderLock::try_acquire(dir, &holder));
  EXPECT_EQ(holder, child);
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
  EXPECT_TRUE(FolderLock::try_acquire(dir));
  ::close(ready[0]);
  ::close(ready[1]);
}

}  // namespace
}  // namespace sievedem::io
