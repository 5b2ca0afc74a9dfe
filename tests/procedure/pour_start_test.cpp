// The pour's starting radii (Findrad's start): half the nearest-neighbour distance, floored at 5 % of
// the set radius; a centre so close to another that the floors overlap is drawn again (before: seeds
// 19, 25 and 42 of the thesis scene's pour stopped at their first step, the watchdog measuring the
// floors' overlap against the starting diameter), and a draw without such a pair is left untouched.
#include "procedure/pour.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

namespace sievedem {
namespace {

constexpr double kR = 0.005;  // set radius, m

struct Cloud {
  PeriodicBox box;
  State s;
  Particles p;
  explicit Cloud(const std::vector<Vec3>& centres) : s(static_cast<int>(centres.size())) {
    box.lo = Vec3(0, 0, 0);
    box.hi = Vec3(0.04, 0.2, 0.04);
    box.periodic = {true, false, true};
    for (int i = 0; i < static_cast<int>(centres.size()); ++i) {
      p.add(i, 0, 2 * kR, 1200);
      s.pos().col(i) = centres[i];
    }
  }
};

// No pair of starting spheres overlaps: |x_j − x_i| ≥ r0_i + r0_j for every pair (all pairs, brute force,
// minimum image in x and z).
void expect_no_start_overlap(const Cloud& c, const std::vector<double>& r0) {
  const int n = static_cast<int>(r0.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      Vec3 d = c.s.pos().col(j) - c.s.pos().col(i);
      c.box.min_image(d);
      EXPECT_GE(d.norm(), r0[i] + r0[j]) << i << "," << j;
    }
}

TEST(PourStart, HalfTheNearestDistanceAndNoRedrawWhenNoFloorOverlaps) {
  // Spheres 0 and 1 at 0.6 r: each starts at 0.3 r (above the 0.05 r floor); sphere 2 alone at its set radius.
  Cloud c({Vec3(0.01, 0.05, 0.01), Vec3(0.01 + 0.6 * kR, 0.05, 0.01), Vec3(0.03, 0.15, 0.03)});
  int redraws = 0;
  const std::vector<double> r0 = starting_radii(c.s, c.p, c.box, std::vector<double>(3, kR), false,
                                                [&](int) { ++redraws; });
  EXPECT_EQ(redraws, 0);
  EXPECT_DOUBLE_EQ(r0[0], 0.3 * kR);
  EXPECT_DOUBLE_EQ(r0[1], 0.3 * kR);
  EXPECT_DOUBLE_EQ(r0[2], kR);
  EXPECT_EQ(c.s.pos()(0, 1), 0.01 + 0.6 * kR);  // the centres are not moved
}

TEST(PourStart, NearlyCoincidentCentresAreDrawnAgainAndThenDoNotOverlap) {
  // Spheres 0 and 1 at 0.02 r (across the periodic x boundary, to use the minimum image): the 0.05 r
  // floors would overlap by 0.08 r, 0.8 of the starting diameter. Sphere 1 (the later) is drawn again.
  Cloud c({Vec3(0.0399999, 0.05, 0.01), Vec3(0.02 * kR - 0.0000001, 0.05, 0.01), Vec3(0.03, 0.15, 0.03)});
  std::vector<int> drawn;
  const std::vector<Vec3> fresh = {Vec3(0.0399999 - 0.05 * kR, 0.05, 0.01), Vec3(0.02, 0.1, 0.02)};
  const std::vector<double> r0 = starting_radii(c.s, c.p, c.box, std::vector<double>(3, kR), false, [&](int j) {
    // The first new place is still too close (0.05 r from sphere 0), the second is free.
    c.s.pos().col(j) = fresh[std::min<std::size_t>(drawn.size(), 1)];
    drawn.push_back(j);
  });
  EXPECT_EQ(drawn, (std::vector<int>{1, 1}));
  expect_no_start_overlap(c, r0);
  for (double r : r0) EXPECT_GE(r, 0.05 * kR);
}

TEST(PourStart, GivesUpWithAReasonWhenNoPlaceIsFound) {
  Cloud c({Vec3(0.01, 0.05, 0.01), Vec3(0.01, 0.05, 0.01)});
  try {
    starting_radii(c.s, c.p, c.box, std::vector<double>(2, kR), false, [](int) {}, 5);
    FAIL() << "coincident centres that are never moved must not be accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("pour.height"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sievedem
