// The starting state: overlaps between spheres (also across a periodic boundary) beyond
// kMaxStartOverlap are refused naming the particle.
#include <gtest/gtest.h>

#include "scene/start_checks.hpp"
#include "scene_test_util.hpp"

namespace sievedem {
namespace {

using namespace scene_test;

TEST(StartChecks, OverlappingSpheresAtTheStartAreRefusedBeyondOnePercent) {
  const SceneError e = refusal(kTwo);
  const std::string m = e.what();
  EXPECT_EQ(e.key(), "particle[0].position") << m;
  EXPECT_EQ(e.line(), 10) << m;
  EXPECT_NE(m.find("sphere id 0 overlaps sphere id 1 by 0.0002 m (2% of the smaller diameter)"), std::string::npos) << m;
  EXPECT_NE(m.find("allowed: overlap <= 1% of the smaller diameter"), std::string::npos) << m;
  // 0.5% is a resting contact: accepted.
  std::string ok = kTwo;
  ok.replace(ok.find("0.0098"), 6, "0.0099");
  ok.replace(ok.find("0.0099"), 6, "0.00995");
  EXPECT_NO_THROW(parse_scene(ok, "test.toml"));
}

TEST(StartChecks, OverlapsAcrossAPeriodicBoundaryCount) {
  std::string text = kTwo;
  text.replace(text.find("[0.0098, 0.0, 0.0]"), 18, "[0.0392, 0.0, 0.0]");  // 0.0008 from the first's image
  text += "[box]\nperiodic = [\"x\"]\nlo = [0.0, 0.0, 0.0]\nhi = [0.04, 0.0, 0.0]\n";
  const std::string m = refusal(text).what();
  EXPECT_NE(m.find("overlaps sphere id"), std::string::npos) << m;
}

TEST(StartChecks, APackingIsNamedBySourceAndId) {
  std::string ok = kTwo;
  ok.replace(ok.find("0.0098"), 6, "0.00995");
  Scene sc = parse_scene(ok, "test.toml");
  sc.state.pos()(0, 1) = 0.0097;  // 3% of a diameter
  try {
    check_start(sc, "packing.csv");
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.file(), "packing.csv");
    EXPECT_EQ(e.key(), "particle id 0");
  }
}

}  // namespace
}  // namespace sievedem
