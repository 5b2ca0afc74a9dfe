// study/flow_fit: the flow-rate windows and the time to a fraction of the hold-up, on curves whose
// slopes and crossing times are known in closed form.
#include "study/flow_fit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace sievedem::sweep {
namespace {

TEST(SweepFlowFit, LinearRegionRateIsTheSlopeUntilTheHoldUpHalves) {
  // m = 20 − 10 t until t = 1.5, then flat at 5: m reaches 10 = m(0)/2 at t = 1; the run's own drop is
  // 15, half of it (m = 12.5) reached at t = 0.75.
  std::vector<double> t, m;
  for (int i = 0; i <= 200; ++i) {
    t.push_back(0.01 * i);
    m.push_back(t.back() < 1.5 ? 20 - 10 * t.back() : 5);
  }
  const FlowFit f = linear_region_rate(t, m);
  EXPECT_NEAR(f.rate, 10.0, 1e-9);
  EXPECT_DOUBLE_EQ(f.t0, 0.0);
  EXPECT_NEAR(f.t1, 1.0, 1e-12);
  EXPECT_EQ(f.samples, 101);
  const FlowFit h = half_drop_rate(t, m);
  EXPECT_NEAR(h.rate, 10.0, 1e-9);
  EXPECT_NEAR(h.t1, 0.75, 1e-12);
  EXPECT_EQ(h.samples, 76);
  EXPECT_NEAR(time_to_fraction(t, m, 0.5), 1.0, 1e-9);
  EXPECT_NEAR(time_to_fraction(t, m, 0.75), 0.5, 1e-9);
  EXPECT_TRUE(std::isnan(time_to_fraction(t, m, 0.2)));
  // A short run that never halves: the slope over the whole run.
  const FlowFit s = linear_region_rate({0, 1, 2, 3}, {20, 19, 18, 17});
  EXPECT_NEAR(s.rate, 1.0, 1e-12);
  EXPECT_EQ(s.samples, 4);
  // No drop: rate 0 over the whole series; one sample: NaN.
  const FlowFit z = linear_region_rate({0, 1, 2}, {5, 5, 5});
  EXPECT_EQ(z.rate, 0.0);
  EXPECT_EQ(z.samples, 3);
  EXPECT_TRUE(std::isnan(linear_region_rate({0}, {5}).rate));
}

}  // namespace
}  // namespace sievedem::sweep
