// Scene files: what a scene names is what gets built (and nothing else), and bad input names
// the file, line, key, value and the allowed range.
#include "scene/scene.hpp"

#include <gtest/gtest.h>

#include "forces/force_field.hpp"
#include "scene_test_util.hpp"

namespace sievedem {
namespace {

using namespace scene_test;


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


TEST(Scene, SetOverridesAKeyWithATomlValue) {
  const Scene sc = parse_scene(kTwoSpheres, "two.toml", {"material.0.friction=0.5", "gravity=[0.0,-9.81,0.0]"});
  EXPECT_TRUE(sc.model.needs_rotation());
  ASSERT_TRUE(sc.model.gravity.has_value());
  EXPECT_EQ(sc.model.gravity->y(), -9.81);
}

TEST(Scene, TheTextOfASceneGivenSetsParsesBackToTheSameNumbers) {
  // The text a checkpoint keeps and a restart re-reads: with --set it is the TOML tree serialised.
  // At toml11's default 6 digits 0.00499 stays, 1.5707963 became 1.5708: every double must survive.
  std::string text = kTwoSpheres;
  text.replace(text.find("velocity = [0.5, 0.0, 0.0]"), std::string("velocity = [0.5, 0.0, 0.0]").size(),
               "velocity = [0.5, 0.0, 0.0]\nangular_velocity = [1.5707963, 0.123456789012345, 1e-7]");
  const Scene a = parse_scene(text, "two.toml", {"material.0.friction=0.5"});
  ASSERT_NE(a.text, text);  // serialised: the set changed it
  const Scene b = parse_scene(a.text, "two.toml");
  ASSERT_EQ(a.state.size(), b.state.size());
  for (std::size_t k = 0; k < a.state.data().size(); ++k) EXPECT_EQ(a.state.data()[k], b.state.data()[k]) << k;
  EXPECT_EQ(a.model.materials[0].friction, b.model.materials[0].friction);
}




}  // namespace
}  // namespace sievedem
