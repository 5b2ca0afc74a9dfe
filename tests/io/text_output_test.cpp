// read_file_text gives a file back byte for byte.
#include <gtest/gtest.h>

#include "../cli/cli_test_util.hpp"
#include "core/atomic_file.hpp"
#include "io/text_output.hpp"

namespace sievedem {
namespace {

using namespace testing_cli;

TEST(TextOutput, ReadFileTextIsTheWholeFileOrEmpty) {
  TempDir tmp("read-text");
  const std::string bytes("a\0b\r\n\xff", 6);  // NUL, CR and a non-UTF-8 byte kept as they are
  write_file_atomically((tmp.path / "f").string(), bytes);
  EXPECT_EQ(read_file_text((tmp.path / "f").string()), bytes);
  EXPECT_EQ(read_file_text((tmp.path / "absent").string()), "");
}

}  // namespace
}  // namespace sievedem
