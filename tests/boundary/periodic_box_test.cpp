#include "boundary/periodic_box.hpp"

#include <gtest/gtest.h>

namespace sievedem {
namespace {

TEST(PeriodicBox, MinimumImageRoundsWhereTheThesisTruncates) {
  PeriodicBox b;
  b.hi = Vec3(1, 1, 1);
  b.periodic = {true, false, true};
  Vec3 d(0.7, 0.7, -0.7);
  b.min_image(d);
  // Eq. 2-4-2 (r − L·int(r/L)) would leave 0.7: int truncates toward zero.
  EXPECT_NEAR(d.x(), -0.3, 1e-15);
  EXPECT_NEAR(d.y(), 0.7, 1e-15);  // not periodic
  EXPECT_NEAR(d.z(), 0.3, 1e-15);
}

TEST(PeriodicBox, WrapMapsIntoTheCell) {
  PeriodicBox b;
  b.lo = Vec3(-1, 0, 0);
  b.hi = Vec3(1, 1, 1);
  b.periodic = {true, false, false};
  double x[3] = {2.5, 3.0, -4.0};
  b.wrap(x);
  EXPECT_NEAR(x[0], 0.5, 1e-15);
  EXPECT_EQ(x[1], 3.0);
  double y[3] = {-1e-18, 0, 0};
  b.wrap(y);
  EXPECT_GE(y[0], -1.0);
  EXPECT_LT(y[0], 1.0);
}

}  // namespace
}  // namespace sievedem
