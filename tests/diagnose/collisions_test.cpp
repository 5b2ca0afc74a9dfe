// A collision counts once when its contact starts: floor contacts (bump, wall) to the floor, a
// sphere–sphere one to the zone of the midpoint of its centres (thesis eq. 2-7-3).
#include "diagnose/collisions.hpp"

#include <gtest/gtest.h>

namespace sievedem {
namespace {

TEST(CollisionCounter, FloorAndMidpointZones) {
  ZoneProfiles zones(0.0, 0.01, 3, 1.0);
  CollisionCounter c(zones.zones());
  State s(3);
  s.pos().col(0) = Vec3(0, 0.004, 0);
  s.pos().col(1) = Vec3(0, 0.014, 0);  // midpoint with 0: y = 0.009, zone 0
  s.pos().col(2) = Vec3(0, 0.026, 0);  // midpoint with 1: y = 0.020, zone 2
  c.add({{ContactEvent::bump, 0, 7}, {ContactEvent::wall, 1, 0}, {ContactEvent::pair, 0, 1}, {ContactEvent::pair, 1, 2}},
        s, zones);
  EXPECT_EQ(c.floor(), 2.0);
  EXPECT_EQ(c.zones(), (std::vector<double>{1.0, 0.0, 1.0}));
  c.reset();
  EXPECT_EQ(c.floor(), 0.0);
  EXPECT_EQ(c.zones(), (std::vector<double>{0.0, 0.0, 0.0}));
  const double saved[3] = {4, 5, 6};
  c.restore(3, saved);
  EXPECT_EQ(c.floor(), 3.0);
  EXPECT_EQ(c.zones(), (std::vector<double>{4.0, 5.0, 6.0}));
}

}  // namespace
}  // namespace sievedem
