// The hold-up counts a sphere on the sieve exactly while its centre is more than its radius above
// the floor, and the remaining hold-up counts every sphere present.
#include "diagnose/holdup.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace sievedem {
namespace {

TEST(Holdup, CountsSpheresAboveTheFloorByTheirRadius) {
  const double r = 0.005, floor_y = 0.1;
  Particles p;
  State s(3);
  for (int k = 0; k < 3; ++k) p.add(k, 0, 2 * r, 1000);
  s.pos().col(0) = Vec3(0, floor_y + 1.01 * r, 0);  // on the sieve
  s.pos().col(1) = Vec3(0, floor_y + 0.99 * r, 0);  // sitting in an aperture: off
  s.pos().col(2) = Vec3(0, floor_y + 3 * r, 0);     // on the sieve
  const Holdup h = count_holdup(s, p, floor_y);
  const double v = 4.0 / 3.0 * M_PI * r * r * r;
  EXPECT_EQ(h.on_sieve, 2u);
  EXPECT_NEAR(h.volume_on, 2 * v, 1e-20);
  EXPECT_NEAR(h.volume_all, 3 * v, 1e-20);
  EXPECT_NEAR(h.mass_on, 2 * 1000 * v, 1e-15);
}

TEST(Holdup, FloorIsTheSievePlaneElseTheFirstWall) {
  Model m;
  EXPECT_EQ(floor_height(m, 0.3), 0.0);
  PlaneWall w;
  w.point = Vec3(0, 0.02, 0);
  w.motion.velocity_amplitude = {0, 0.1, 0};  // y = (A/ω) sin ωt
  w.motion.frequency = {0, 10, 0};
  m.walls.push_back(w);
  const double t = 0.01, om = 2 * M_PI * 10;
  EXPECT_NEAR(floor_height(m, t), 0.02 + w.motion.displacement(t).y(), 1e-15);
  EXPECT_NEAR(w.motion.displacement(t).y(), 0.1 / om * std::sin(om * t), 1e-12);
}

}  // namespace
}  // namespace sievedem
