// Zone volumes and the mass hold-up are exact for hand-placed spheres.
#include "diagnose/zone_profiles.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include <cmath>

namespace sievedem {
namespace {

TEST(ZoneProfiles, SliceVolumesAddUpToTheSphere) {
  const double r = 0.005, yc = 0.0123;
  double total = 0;
  for (int k = -3; k < 6; ++k) total += sphere_slice_volume(yc, r, 0.004 * k, 0.004 * (k + 1));
  EXPECT_NEAR(total, 4.0 / 3.0 * M_PI * r * r * r, 1e-20);
  // A half sphere: the slab from the centre up holds exactly half.
  EXPECT_NEAR(sphere_slice_volume(yc, r, yc, yc + 1), 2.0 / 3.0 * M_PI * r * r * r, 1e-20);
  // A cap of height h holds πh²(3r − h)/3.
  const double h = 0.002;
  EXPECT_NEAR(sphere_slice_volume(yc, r, yc + r - h, yc + 1), M_PI * h * h * (3 * r - h) / 3, 1e-20);
}

TEST(ZoneProfiles, SolidFractionAndTemperatureOfPlacedSpheres) {
  // Two spheres wholly inside zone 1 (y in [0.01, 0.02)), velocities ±1 m/s in x: mean 0, T = 1/3.
  const double area = 0.04 * 0.04, r = 0.004;
  ZoneProfiles z(0.0, 0.01, 3, area);
  Particles p;
  p.add(0, 0, 2 * r, 1000);
  p.add(1, 0, 2 * r, 1000);
  State s(2);
  s.pos().col(0) = Vec3(0.01, 0.015, 0.01);
  s.pos().col(1) = Vec3(0.03, 0.015, 0.03);
  s.vel().col(0) = Vec3(1, 0, 0);
  s.vel().col(1) = Vec3(-1, 0, 0);
  z.sample(s, p, {1000});
  const auto a = z.short_term();
  const double v = 4.0 / 3.0 * M_PI * r * r * r;
  EXPECT_NEAR(a.solid_fraction[1], 2 * v / (area * 0.01), 1e-14);
  EXPECT_EQ(a.solid_fraction[0], 0.0);
  EXPECT_NEAR(a.velocity_x[1], 0.0, 1e-15);
  EXPECT_NEAR(a.granular_temperature[1], 1.0 / 3.0, 1e-14);
}

// Issue 12 item 2: unpack read as many sums as this object's zones, whatever the vector held.
TEST(ZoneProfiles, UnpackRefusesSumsOfAnotherZoneCount) {
  ZoneProfiles forty(0.0, 0.01, 40, 0.0016), four_hundred(0.0, 0.01, 400, 0.0016);
  const std::vector<double> v = forty.pack();
  ASSERT_EQ(v.size(), forty.packed_size());
  EXPECT_EQ(v.size(), 2u * (7 * 40 + 1));
  EXPECT_THROW(four_hundred.unpack(v), std::length_error);
  EXPECT_THROW(forty.unpack(std::vector<double>(v.begin(), v.end() - 1)), std::length_error);
  EXPECT_THROW(forty.unpack({}), std::length_error);
  EXPECT_NO_THROW(forty.unpack(v));
}

// W = √(T/(σ g)) with the scene's g; without gravity W has no scale and is NaN.
TEST(ZoneProfiles, FluctuationRatioUsesTheScenesGravityAndIsNanWithout) {
  EXPECT_EQ(fluctuation_ratio(0.04, 0.01, 9.81), std::sqrt(0.04 / (0.01 * 9.81)));
  EXPECT_DOUBLE_EQ(fluctuation_ratio(0.01 * 1.62, 0.01, 1.62), 1.0);  // the Moon's g
  EXPECT_EQ(fluctuation_ratio(0.0, 0.01, 9.81), 0.0);
  EXPECT_TRUE(std::isnan(fluctuation_ratio(0.04, 0.01, 0.0)));
}

}  // namespace
}  // namespace sievedem
