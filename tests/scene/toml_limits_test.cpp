// The TOML text before the parser: limits on nesting, keys and size, UTF-8, and scene files that are
// not regular files.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "scene/toml_limits.hpp"
#include "scene_test_util.hpp"

namespace sievedem {
namespace {

using namespace scene_test;
namespace fs = std::filesystem;

TEST(TomlLimits, AScenePathThatIsNotARegularFileIsRefusedBeforeOpening) {
  const fs::path dir = fs::temp_directory_path() / ("sievedem-notfile-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string fifo = (dir / "fifo.toml").string();
  ASSERT_EQ(std::system(("mkfifo '" + fifo + "'").c_str()), 0);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {dir.string(), "is a directory"},
      {fifo, "is not a regular file"},
      {"/proc/self/mem", "cannot be read"},
      {(dir / "missing.toml").string(), "cannot be opened (No such file or directory)"},
  };
  for (const auto& [path, fragment] : bad) {
    try {
      load_scene(path);
      ADD_FAILURE() << path;
    } catch (const SceneError& e) {
      EXPECT_EQ(e.key(), "(file)") << e.what();
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }
  fs::remove_all(dir);
}

TEST(TomlLimits, TextWithinTheLimitsPasses) {
  EXPECT_NO_THROW(check_toml_limits("a = [[1, 2], {b = 3}]\n# [[[[\ns = '[[[['\n", "t.toml", "(file)"));
  EXPECT_NO_THROW(check_toml_text("a = \"\xcf\x83\"\n", "t.toml", "(file)"));
}

TEST(TomlLimits, RefusalsNameTheFileTheLineAndTheLimit) {
  try {
    check_toml_limits("a = 1\nb = " + std::string(40, '[') + "\n", "t.toml", "(file)");
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), "t.toml");
    EXPECT_EQ(e.line(), 2);
    EXPECT_NE(std::string(e.what()).find("nested more than 32 deep"), std::string::npos) << e.what();
  }
  EXPECT_THROW(check_toml_text("a = 1\x01", "t.toml", "(file)"), SceneError);
}

}  // namespace
}  // namespace sievedem
