// `sievedem compare` on a damaged run file without a seal, on which libhdf5 1.10 loops for ever
// (fuzz/known/fuzz_run_file): the bounded read stops the command with exit 1 and a reason instead of
// a hang.
#include <gtest/gtest.h>
#include <stdlib.h>

#include "cli_test_util.hpp"

namespace sievedem::testing_cli {
namespace {

TEST(CompareCommand, AReadThatDoesNotReturnStopsWithExitOne) {
  TempDir dir("compare-hang");
  const fs::path run = dir.path / "run.h5";
  fs::copy_file(source("fuzz/known/fuzz_run_file/libhdf5-hang-unsealed.h5"), run);
  ::setenv("SIEVEDEM_READ_DEADLINE_S", "2", 1);
  Background cmd({"compare", run.string(), "--no-plot"}, dir.path / "log.txt");
  ::unsetenv("SIEVEDEM_READ_DEADLINE_S");
  // 2 s of deadline; 60 s leaves room for a loaded machine. Without the bound it does not return.
  const int rc = cmd.wait(std::chrono::seconds(60));
  const std::string log = slurp(dir.path / "log.txt");
  if (rc == 1 && log.find("took more than 2 s") == std::string::npos) {
    // libhdf5 refused the damage itself (another libhdf5 build): then it must name the file.
    EXPECT_NE(log.find(run.string()), std::string::npos) << log;
    return;
  }
  EXPECT_EQ(rc, 1) << log;
  EXPECT_NE(log.find("took more than 2 s"), std::string::npos) << log;
  EXPECT_NE(log.find(run.string()), std::string::npos) << log;
}

}  // namespace
}  // namespace sievedem::testing_cli
