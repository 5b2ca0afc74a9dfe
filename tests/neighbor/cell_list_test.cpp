// The cell list finds exactly the pairs the all-pairs search finds, on a dense random packing
// with periodic axes, and on a free (non-periodic) cloud.
#include "neighbor/cell_list.hpp"

#include <gtest/gtest.h>

#include <random>

namespace sievedem {
namespace {

void fill(State& s, Particles& p, const PeriodicBox& box, int n, double d, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  s = State(n);
  for (int i = 0; i < n; ++i) {
    p.add(i, 0, d * (0.8 + 0.4 * u(rng)), 1000);
    for (int k = 0; k < 3; ++k) s.pos()(k, i) = box.lo[k] + u(rng) * (box.hi[k] - box.lo[k]);
  }
}

void expect_same(const std::vector<IndexPair>& a, const std::vector<IndexPair>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].key, b[k].key);
    EXPECT_EQ(a[k].i, b[k].i);
    EXPECT_EQ(a[k].j, b[k].j);
  }
}

TEST(NeighborList, CellListEqualsAllPairsOnDensePeriodicPacking) {
  PeriodicBox box;
  box.lo = Vec3(0, 0, 0);
  box.hi = Vec3(0.04, 0.1, 0.04);  // 4 d: fewer than three cells would alias; here exactly 3
  box.periodic = {true, false, true};
  State s;
  Particles p;
  fill(s, p, box, 600, 0.01, 7);  // solid fraction ≈ 0.6 by count (overlaps allowed)
  const auto brute = brute_force_pairs(s, p, box, 0.001);
  EXPECT_GT(brute.size(), 1000u);
  expect_same(cell_list_pairs(s, p, box, 0.001), brute);
}

TEST(NeighborList, SmallPeriodicCellVisitsEachNeighbourCellOnce) {
  PeriodicBox box;
  box.hi = Vec3(0.025, 0.025, 0.025);  // 2 cells per axis: offsets −1 and +1 coincide
  box.periodic = {true, true, true};
  State s;
  Particles p;
  fill(s, p, box, 20, 0.01, 3);
  expect_same(cell_list_pairs(s, p, box, 0.001), brute_force_pairs(s, p, box, 0.001));
}

TEST(NeighborList, FreeCloudWithoutPeriodicAxes) {
  PeriodicBox box;
  box.lo = Vec3(-0.1, -0.2, 0);
  box.hi = Vec3(0.1, 0.3, 0.05);
  State s;
  Particles p;
  fill(s, p, box, 400, 0.012, 11);
  expect_same(cell_list_pairs(s, p, box, 0.002), brute_force_pairs(s, p, box, 0.002));
}

TEST(NeighborList, BumpGridFindsWhatTheBruteForceFinds) {
  PeriodicBox box;
  box.hi = Vec3(0.08, 0.1, 0.08);
  box.periodic = {true, false, true};
  std::vector<Vec3> bumps;
  for (int a = 0; a < 8; ++a)
    for (int c = 0; c < 8; ++c) bumps.emplace_back(0.01 * a, 0.0, 0.01 * c);
  State s;
  Particles p;
  fill(s, p, box, 300, 0.01, 9);
  for (int i = 0; i < 300; ++i) s.pos()(1, i) *= 0.1;  // most within reach of the mesh plane
  const double rb = 0.0025, skin = 0.002;
  const BumpGrid g = make_bump_grid(box, bumps, p.max_radius() + rb + skin);
  std::vector<IndexPair> pairs;
  std::vector<uint8_t> img;
  bump_pairs(s, p, box, bumps, rb, skin, g, pairs, img);
  expect_same(pairs, bump_pairs(s, p, box, bumps, rb, skin));
  EXPECT_GT(pairs.size(), 100u);
}

}  // namespace
}  // namespace sievedem
