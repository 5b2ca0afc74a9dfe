// Mindlin's tangential law (LAMMPS granular tangential mindlin): the projection that keeps |ξ|,
// and the force following the stiffness k_t = 8G*·a at a fixed displacement.
#include "contact/tangential_mindlin.hpp"

#include <gtest/gtest.h>

namespace sievedem {
namespace {

const Vec3 kNormal = Vec3::UnitY();

TEST(MindlinHistory, ProjectionKeepsTheMagnitude) {
  TangentialHistory h;
  h.force = Vec3(0.3, 0.4, 0);  // ξ = (−3, −4, 0)·1e-4 m at k_t = 1000 N/m
  h.kt = 1000.0;
  mindlin_history(1000.0, 0.0, 10.0, Vec3::UnitX(), Vec3::Zero(), 1e-3, h);
  EXPECT_NEAR(h.force.x(), 0.0, 1e-15);
  EXPECT_NEAR(h.force.y(), 0.5, 1e-15);
}

TEST(MindlinHistory, ForceFollowsTheStiffnessAtFixedDisplacement) {
  TangentialHistory h;
  mindlin_history(1000.0, 0.0, 10.0, kNormal, Vec3(0.1, 0, 0), 1e-3, h);  // ξ = 1e-4 m
  EXPECT_NEAR(h.force.x(), -0.1, 1e-15);
  const auto r = mindlin_history(2000.0, 0.0, 10.0, kNormal, Vec3::Zero(), 1e-3, h);  // a doubled
  EXPECT_NEAR(r.force.x(), -0.2, 1e-15);
  EXPECT_NEAR(h.kt, 2000.0, 0.0);
}

}  // namespace
}  // namespace sievedem
