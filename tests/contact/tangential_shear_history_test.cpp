// The shear-history tangential law (LAMMPS gran/hooke/history): hand-derived increments, its
// projection rule, the Coulomb cap with a dashpot (LAMMPS's reset of the spring onto the cone),
// and dt = 0 (setup).
#include "contact/tangential_shear_history.hpp"

#include <gtest/gtest.h>

namespace sievedem {
namespace {

const Vec3 kNormal = Vec3::UnitY();

TEST(ShearHistory, SpringGrowsWithTheDisplacement) {
  TangentialHistory h;
  auto r = shear_history(1000.0, 0.0, 10.0, kNormal, Vec3(0.1, 0.3, 0), 1e-3, h);  // normal part ignored
  EXPECT_NEAR(r.force.x(), -0.1, 1e-15);
  EXPECT_NEAR(r.force.y(), 0.0, 1e-15);
  r = shear_history(1000.0, 0.0, 10.0, kNormal, Vec3(0.1, 0, 0), 1e-3, h);
  EXPECT_NEAR(r.force.x(), -0.2, 1e-15);
  EXPECT_NEAR(r.elastic_energy, 0.5 * 0.04 / 1000.0, 1e-18);
  EXPECT_FALSE(r.sliding);
}

TEST(ShearHistory, DashpotAddsToTheSpring) {
  TangentialHistory h;
  const auto r = shear_history(1000.0, 2.0, 10.0, kNormal, Vec3(0.1, 0, 0), 1e-3, h);
  EXPECT_NEAR(r.force.x(), -0.1 - 0.2, 1e-15);
  EXPECT_NEAR(h.force.x(), -0.1, 1e-15);  // only the spring is remembered
}

TEST(ShearHistory, ProjectionDropsTheNormalPartWithoutRescaling) {
  TangentialHistory h;
  h.force = Vec3(0.5, 0.2, 0);
  shear_history(1000.0, 0.0, 10.0, Vec3::UnitX(), Vec3::Zero(), 1e-3, h);
  EXPECT_NEAR(h.force.x(), 0.0, 1e-15);
  EXPECT_NEAR(h.force.y(), 0.2, 1e-15);
}

TEST(ShearHistory, CapResetsTheSpringOntoTheCone) {
  // spring −1 N, dashpot −2 N: |F_t| = 3 N > μ|F_n| = 1 N → F_t = −1 N, spring = F_t + η v = +1 N
  // (LAMMPS: shear = (fn/fs)(shear + m γ_t v/k_t) − m γ_t v/k_t).
  TangentialHistory h;
  const auto r = shear_history(1000.0, 2.0, 1.0, kNormal, Vec3(1.0, 0, 0), 1e-3, h);
  EXPECT_TRUE(r.sliding);
  EXPECT_NEAR(r.force.x(), -1.0, 1e-15);
  EXPECT_NEAR(h.force.x(), 1.0, 1e-15);
}

TEST(ShearHistory, ZeroStepDoesNotAdvance) {
  TangentialHistory h;
  h.force = Vec3(0.5, 0.2, 0);
  const auto r = shear_history(1000.0, 1.0, 10.0, kNormal, Vec3(0.1, 0, 0), 0.0, h);
  EXPECT_NEAR(h.force.y(), 0.2, 1e-15);  // LAMMPS's setup call neither updates nor rotates
  EXPECT_NEAR(r.force.x(), 0.5 - 0.1, 1e-15);
}

}  // namespace
}  // namespace sievedem
