// write_file_atomically on a full disk (issue 12 item 3): a file the disk cannot take whole is an
// error, and the old file stays as it was, with no temporary beside it.
#include <gtest/gtest.h>

#include "../cli/cli_test_util.hpp"
#include "io/text_output.hpp"

namespace sievedem {
namespace {

using namespace testing_cli;

TEST(TextOutputDiskFull, AFileTooLargeForTheDiskThrowsAndLeavesTheOldOne) {
  TempDir tmp("textfull");
  SmallDisk disk(tmp.path / "disk", "64k");
  if (!disk.ok) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  const std::string path = (disk.path / "final.csv").string();
  write_file_atomically(path, "old\n");
  EXPECT_THROW(write_file_atomically(path, std::string(200000, 'x')), std::runtime_error);
  EXPECT_EQ(slurp(path), "old\n");
  for (const auto& e : fs::directory_iterator(disk.path))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << "left " << e.path();
}

TEST(TextOutput, ReadFileTextIsTheWholeFileOrEmpty) {
  TempDir tmp("read-text");
  const std::string bytes("a\0b\r\n\xff", 6);  // NUL, CR and a non-UTF-8 byte kept as they are
  write_file_atomically((tmp.path / "f").string(), bytes);
  EXPECT_EQ(read_file_text((tmp.path / "f").string()), bytes);
  EXPECT_EQ(read_file_text((tmp.path / "absent").string()), "");
}

}  // namespace
}  // namespace sievedem
