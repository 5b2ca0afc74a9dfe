// Sweep files reach toml11 only through the scene reader's text checks (found by fuzz_sweep): deep
// nesting overflowed the parser's stack, invalid UTF-8 made it read past its buffer. Both are now a
// std::invalid_argument (exit 2) naming the file and line. (Kept apart from sweep_test.cpp, whose
// validation has another owner.)
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <filesystem>
#include <stdexcept>
#include <string>

#include "core/errors.hpp"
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

namespace sievedem::sweep {
namespace {

TEST(SweepParse, AFifoOrAFolderAsTheSweepFileIsRefusedWithoutBlocking) {
  // Issue 12 item 12: a FIFO as the scene blocked for ever; the sweep file is read the same way.
  const std::string dir = ::testing::TempDir() + "sievedem-sweep-fifo";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string fifo = dir + "/sweep.toml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const std::string& path : {fifo, dir}) {
    try {
      load_spec(path);
      ADD_FAILURE() << "accepted " << path;
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sievedem::sweep
