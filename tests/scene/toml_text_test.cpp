// io/toml_text: the one TOML entry of the input readers; the text checks run before the parser and
// both refuse with a SceneError naming the file and the line.
#include "scene/toml_text.hpp"

#include <gtest/gtest.h>

#include <string>

#include "core/errors.hpp"

namespace sievedem {
namespace {

std::string refusal(const std::string& text) {
  try {
    (void)parse_toml_text(text, "t.toml");
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), "t.toml");
    return e.what();
  }
  ADD_FAILURE() << "accepted: " << text.substr(0, 60);
  return "";
}

TEST(TomlText, ParsesTomlAndRefusesByFileAndLine) {
  const toml::value v = parse_toml_text("a = 1\n[b]\nc = \"x\"\n", "t.toml");
  EXPECT_EQ(toml::find<int>(v, "a"), 1);
  EXPECT_EQ(toml::find<std::string>(v, "b", "c"), "x");
  std::string m = refusal("a = 1\nb = = 2\n");
  EXPECT_EQ(m.rfind("t.toml:2: (file): TOML syntax error", 0), 0u) << m;
  m = refusal("a = 1\nb = " + std::string(100, '[') + "\n");
  EXPECT_EQ(m.rfind("t.toml:2: (file): arrays and inline tables nested more than 32 deep", 0), 0u) << m;
  m = refusal("a = '\xff'\n");
  EXPECT_NE(m.find("is not UTF-8"), std::string::npos) << m;
}

}  // namespace
}  // namespace sievedem
