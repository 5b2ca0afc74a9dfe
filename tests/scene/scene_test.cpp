// Scene files: what a scene names is what gets built (and nothing else), and bad input names
// the file, line, key, value and the allowed range.
#include "scene/scene.hpp"

#include <gtest/gtest.h>

#include "forces/force_field.hpp"

namespace sievedem {
namespace {

const char* kTwoSpheres = R"(
[[material]]
name = "a"
density = 1200.0
stiffness = 1.55e5
restitution = 0.9
friction = 0.0

[[particle]]
diameter = 0.01
position = [-0.00499, 0.0, 0.0]
velocity = [0.5, 0.0, 0.0]

[[particle]]
diameter = 0.01
position = [0.00499, 0.0, 0.0]

[integrator]
steps_per_collision = 50

[run]
duration = 1e-4
)";

TEST(Scene, FrictionlessFreeSpaceBuildsOnlyTheNormalLaw) {
  const Scene sc = parse_scene(kTwoSpheres, "two.toml");
  EXPECT_FALSE(sc.model.gravity.has_value());
  EXPECT_TRUE(sc.model.walls.empty());
  EXPECT_FALSE(sc.model.sieve.has_value());
  EXPECT_FALSE(sc.model.needs_rotation());
  const std::string info = describe(sc);
  EXPECT_NE(info.find("tangential none"), std::string::npos) << info;
  EXPECT_NE(info.find("gravity: none"), std::string::npos);
  EXPECT_NE(info.find("boundaries: none"), std::string::npos);
  EXPECT_NE(info.find("n = 50"), std::string::npos);

  // The force evaluation has no tangential part and no gravity: equal and opposite normal forces
  // K1·α along the line of centres, no torque.
  ForceField dyn(sc.model, sc.particles, sc.neighbor);
  State s = sc.state;
  dyn.rebuild_neighbors(s, 0);
  EXPECT_FALSE(dyn.rotation());
  Forces f;
  dyn.evaluate(0, 0, 0, s, f);
  const double alpha = 0.01 - 2 * 0.00499;
  EXPECT_NEAR(f.force[0], -1.55e5 * alpha, 1e-9);
  EXPECT_NEAR(f.force[3], 1.55e5 * alpha, 1e-9);
  for (int k : {1, 2, 4, 5}) EXPECT_EQ(f.force[k], 0.0);
  for (double t : f.torque) EXPECT_EQ(t, 0.0);
}

TEST(Scene, TimeStepFromStepsPerCollisionUsesTheExactWaltonDuration) {
  const Scene sc = parse_scene(kTwoSpheres, "two.toml");
  const double m = 1200 * M_PI * 1e-6 / 6;
  const double tc = 0.5 * M_PI * (1 + 0.9) * std::sqrt(0.5 * m / 1.55e5);
  EXPECT_NEAR(sc.integrator.contact_time, tc, 1e-15);
  EXPECT_NEAR(sc.integrator.dt, tc / 50, 1e-17);
}

TEST(Scene, SetOverridesAKeyWithATomlValue) {
  const Scene sc = parse_scene(kTwoSpheres, "two.toml", {"material.0.friction=0.5", "gravity=[0.0,-9.81,0.0]"});
  EXPECT_TRUE(sc.model.needs_rotation());
  ASSERT_TRUE(sc.model.gravity.has_value());
  EXPECT_EQ(sc.model.gravity->y(), -9.81);
}

TEST(Scene, UnknownKeyNamesLineAndNearestValidKey) {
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

TEST(Scene, OutOfRangeValueStatesTheAllowedRange) {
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

TEST(Scene, UnstableTimeStepIsRefusedWithTheBound) {
  try {
    parse_scene(kTwoSpheres, "two.toml", {"integrator.steps_per_collision=1.5"});
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("stability bound"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sievedem
