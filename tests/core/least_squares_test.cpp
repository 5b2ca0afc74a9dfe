// core/least_squares: the slope of exact lines, of a symmetric scatter about a known line, of a
// sub-range, far from t = 0, and the NaN of a single abscissa.
#include "core/least_squares.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace sievedem {
namespace {

TEST(LeastSquares, SlopeOfALineAndOfAScatterAboutIt) {
  const std::vector<double> t = {0, 1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(lsq_slope(t, {3, 1, -1, -3, -5}, 0, 4), -2.0);
  // y = 2t + 1 at t = 1 and t = 3 only: that residual is orthogonal to t − t̄, the slope stays 2.
  // y = (0, 3, 4, 5, 8): ȳ = 4, Σ(t−2)(y−4) = 8 + 1 + 0 + 1 + 8 = 18, Σ(t−2)² = 10, slope 1.8.
  EXPECT_DOUBLE_EQ(lsq_slope(t, {0, 3, 4, 7, 8}, 0, 4), 2.0);
  EXPECT_DOUBLE_EQ(lsq_slope(t, {0, 3, 4, 5, 8}, 0, 4), 1.8);
  // Only points 2..4 count.
  EXPECT_DOUBLE_EQ(lsq_slope(t, {100, -100, 1, 2, 3}, 2, 4), 1.0);
}

TEST(LeastSquares, NoCancellationFarFromTheOrigin) {
  // t near 1e8 s, slope 1e-3: the uncentred n Σty − Σt Σy loses every digit here.
  std::vector<double> t, y;
  for (int k = 0; k < 10; ++k) t.push_back(1e8 + k), y.push_back(5 + 1e-3 * k);
  EXPECT_NEAR(lsq_slope(t, y, 0, 9), 1e-3, 1e-12);
}

TEST(LeastSquares, EqualAbscissaeHaveNoSlope) {
  EXPECT_TRUE(std::isnan(lsq_slope({2, 2, 2}, {1, 2, 3}, 0, 2)));
  EXPECT_TRUE(std::isnan(lsq_slope({0, 1}, {1, 2}, 1, 1)));
}

}  // namespace
}  // namespace sievedem
