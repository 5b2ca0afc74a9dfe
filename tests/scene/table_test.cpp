// The table validator: typed getters with unit ranges, unknown keys refused with the nearest name,
// and the file and line of each key read.
#include <gtest/gtest.h>

#include <sstream>

#include "scene/table.hpp"
#include "scene_test_util.hpp"

namespace sievedem {
namespace {

using namespace scene_test;

TEST(Table, UnknownKeyNamesLineAndNearestValidKey) {
  std::string text = kTwoSpheres;
  text.replace(text.find("friction"), 8, "frction");
  try {
    parse_scene(text, "two.toml");
    FAIL() << "accepted an unknown key";
  } catch (const SceneError& e) {
    const std::string m = e.what();
    EXPECT_EQ(e.file(), "two.toml");
    EXPECT_EQ(e.line(), 7);
    EXPECT_NE(m.find("material[0].frction"), std::string::npos) << m;
    EXPECT_NE(m.find("did you mean 'friction'"), std::string::npos) << m;
  }
}

TEST(Table, OutOfRangeValueStatesTheAllowedRange) {
  try {
    parse_scene(kTwoSpheres, "two.toml", {"material.0.restitution=1.5"});
    FAIL();
  } catch (const SceneError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("material[0].restitution"), std::string::npos) << m;
    EXPECT_NE(m.find("1.5"), std::string::npos) << m;
    EXPECT_NE(m.find("0 < value <= 1"), std::string::npos) << m;
  }
}

toml::value parse(const std::string& text) {
  std::istringstream in(text);
  return toml::parse(in, "t.toml");
}

TEST(Table, GettersCheckTypeAndRangeAndRecordTheLine) {
  const toml::value v = parse("a = 0.5\nn = 3\nv = [1, 2.5, 3]\ns = \"x\"\n");
  reading::Table::KeyLines lines;
  reading::Table t(v, "top", "t.toml", &lines);
  EXPECT_EQ(t.number("a", reading::between(0, 1, "m")), 0.5);
  EXPECT_EQ(t.integer("n", 0, 5), 3);
  EXPECT_EQ(t.vec3("v", reading::nonnegative("m")), Vec3(1.0, 2.5, 3.0));
  EXPECT_EQ(t.string("s", "text"), "x");
  EXPECT_EQ(t.number("absent", reading::nonnegative("s"), 7.0), 7.0);
  EXPECT_NO_THROW(t.finish({"a", "n", "v", "s"}));
  EXPECT_EQ(lines.at("top.v"), std::make_pair(std::string("t.toml"), 3));
  try {
    t.number("a", reading::between(0, 0.25, "m"));
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), "t.toml:1: top.a: 0.5; allowed: 0 <= value <= 0.25 (m)");
  }
  EXPECT_THROW(t.integer("a", 0, 1), SceneError);
}

TEST(Table, UnknownKeysAreRefusedWithTheNearestName) {
  const toml::value v = parse("\ndensty = 1.0\n");
  reading::Table t(v, "material[0]", "t.toml");
  try {
    t.refuse_unknown({"density", "name"});
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(std::string(e.what()), "t.toml:2: material[0].densty: unknown key (did you mean 'density'?); allowed: one of density, name");
  }
  EXPECT_EQ(nearest_name("frction", {"friction", "density"}), "friction");
  EXPECT_EQ(nearest_name("zzzzzzzz", {"friction", "density"}), "");
}

}  // namespace
}  // namespace sievedem
