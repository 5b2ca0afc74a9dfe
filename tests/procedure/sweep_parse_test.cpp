// Sweep files reach toml11 only through the scene reader's text checks (found by fuzz_sweep): deep
// nesting overflowed the parser's stack, invalid UTF-8 made it read past its buffer. Both are now a
// std::invalid_argument (exit 2) naming the file and line. (Kept apart from sweep_test.cpp, whose
// validation has another owner.)
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include "procedure/sweep.hpp"

namespace sievedem::sweep {
namespace {

std::string refusal(const std::string& text) {
  try {
    parse_spec(text, "s.toml", "/nonexistent");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  ADD_FAILURE() << "accepted: " << text.substr(0, 60);
  return "";
}

TEST(SweepParse, DeepNestingAndInvalidUtf8AreRefusedBeforeTomlParses) {
  const std::string deep = refusal("scene = \"a.toml\"\nx = " + std::string(100000, '[') + "\n");
  EXPECT_NE(deep.find("s.toml:2: (file): arrays and inline tables nested more than 32 deep"), std::string::npos) << deep;
  const std::string utf = refusal("scene = \"a.toml\"\n'\xa1'");
  EXPECT_NE(utf.find("s.toml:2: (file): byte 0xa1 at column 2 is not UTF-8"), std::string::npos) << utf;
  const std::string key = refusal("a" + std::string(1 << 20, 'a') + " = 1\n");
  EXPECT_NE(key.find("a key longer than 256 characters"), std::string::npos) << key.substr(0, 200);
}

}  // namespace
}  // namespace sievedem::sweep
