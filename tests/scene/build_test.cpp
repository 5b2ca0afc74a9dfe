// The one resolution of dt and n: from the particles present, kept when particles are installed
// later (a pour, a packing), and refused beyond the stability bound.
#include <gtest/gtest.h>

#include <cmath>

#include "scene/build.hpp"
#include "scene_test_util.hpp"

namespace sievedem {
namespace {

using namespace scene_test;

TEST(Build, TimeStepFromStepsPerCollisionUsesTheExactWaltonDuration) {
  const Scene sc = parse_scene(kTwoSpheres, "two.toml");
  const double m = 1200 * M_PI * 1e-6 / 6;
  const double tc = 0.5 * M_PI * (1 + 0.9) * std::sqrt(0.5 * m / 1.55e5);
  EXPECT_NEAR(sc.integrator.contact_time, tc, 1e-15);
  EXPECT_NEAR(sc.integrator.dt, tc / 50, 1e-17);
}

TEST(Build, UnstableTimeStepIsRefusedWithTheBound) {
  try {
    parse_scene(kTwoSpheres, "two.toml", {"integrator.steps_per_collision=1.5"});
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("stability bound"), std::string::npos) << e.what();
  }
}

// Installing particles keeps the dt resolved for the scene and recomputes n = t_c / dt for them.
TEST(Build, InstallingParticlesKeepsDtAndRecomputesN) {
  Scene sc = parse_scene(kTwoSpheres, "two.toml");
  const double dt = sc.integrator.dt;
  Particles p;
  p.add(0, 0, 0.02, 1200.0);
  p.add(1, 0, 0.02, 1200.0);
  State s(2);
  s.pos()(0, 1) = 0.03;
  install_particles(sc, p, s);
  EXPECT_EQ(sc.integrator.dt, dt);
  EXPECT_EQ(sc.particles.size(), 2u);
  EXPECT_EQ(sc.state.pos()(0, 1), 0.03);
  // t_c ∝ √m*: eight times the mass, √8 times the contact time and the steps.
  EXPECT_NEAR(sc.integrator.steps_per_collision, 50 * std::sqrt(8.0), 1e-9);
  EXPECT_DOUBLE_EQ(sc.integrator.steps_per_collision, sc.integrator.contact_time / dt);
}

// Spheres too small for the scene's dt (t_c a thousandth of the first's) are refused.
TEST(Build, InstallingParticlesTooSmallForDtIsRefused) {
  Scene sc = parse_scene(kTwoSpheres, "two.toml");
  Particles p;
  p.add(0, 0, 1e-4, 1200.0);
  try {
    install_particles(sc, p, State(1));
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("stability bound"), std::string::npos) << e.what();
  }
}

// A pour's spheres exist only when it runs: the step is checked on one of them when the scene is
// read, and resolved when the pour installs them.
TEST(Build, APourSceneChecksItsStepOnOneOfItsSpheres) {
  const std::string thesis = std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/thesis-sieve.toml";
  const Scene sc = load_scene(thesis);
  ASSERT_TRUE(sc.pour.has_value());
  EXPECT_EQ(sc.particles.size(), 0u);
  EXPECT_EQ(sc.integrator.dt, 0.0);
  try {
    load_scene(thesis, {"integrator.steps_per_collision=1.5"});
    FAIL() << "accepted";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("stability bound"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sievedem
