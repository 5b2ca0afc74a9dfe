// Walton's partially latching spring against hand-derived values (K1 = 100 N/m, K2 = 400 N/m, e = 0.5),
// and its frozen branches (CVODE's form) against it.
#include "contact/normal_walton.hpp"

#include <gtest/gtest.h>

namespace sievedem {
namespace {

constexpr double kTight = 1e-12;  // pure arithmetic on O(1) numbers: round-off only

WaltonNormalLaw law(NormalModel m = NormalModel::walton) { return {100.0, 400.0, m}; }

TEST(WaltonNormal, SeparatedGivesNoForceAndClearsHistory) {
  const NormalResult r = walton_normal(law(), -1e-3, 0.02);
  EXPECT_EQ(r.force, 0.0);
  EXPECT_EQ(r.alpha_max, 0.0);
}

TEST(WaltonNormal, LoadingFollowsK1AndRaisesAlphaMax) {
  const NormalResult r = walton_normal(law(), 0.01, 0.005);
  EXPECT_NEAR(r.force, 1.0, kTight);
  EXPECT_EQ(r.alpha_max, 0.01);
  EXPECT_TRUE(r.on_loading_line);
}

TEST(WaltonNormal, UnloadingFollowsK2FromTheLatchPoint) {
  // α0 = α_max (1 − K1/K2) = 0.0075; F2(0.009) = 400·0.0015 = 0.6 N.
  const NormalResult r = walton_normal(law(), 0.009, 0.01);
  EXPECT_NEAR(r.force, 0.6, kTight);
  EXPECT_EQ(r.alpha_max, 0.01);
  EXPECT_FALSE(r.on_loading_line);
  EXPECT_NEAR(walton_normal(law(), 0.0075, 0.01).force, 0.0, kTight);
}

TEST(WaltonNormal, BelowResidualOverlapForceIsZeroAndHistoryKept) {
  const NormalResult r = walton_normal(law(), 0.007, 0.01);
  EXPECT_EQ(r.force, 0.0);
  EXPECT_EQ(r.alpha_max, 0.01);
  // Reloading runs back up the unloading line, then the loading line past α_max.
  EXPECT_NEAR(walton_normal(law(), 0.009, r.alpha_max).force, 0.6, kTight);
  EXPECT_NEAR(walton_normal(law(), 0.011, r.alpha_max).force, 1.1, kTight);
}

TEST(WaltonNormal, ThesisResetRestartsOnTheLoadingLine) {
  const NormalResult r = walton_normal(law(NormalModel::walton_thesis_reset), 0.007, 0.01);
  EXPECT_EQ(r.force, 0.0);
  EXPECT_EQ(r.alpha_max, 0.0);
  EXPECT_NEAR(walton_normal(law(NormalModel::walton_thesis_reset), 0.007, r.alpha_max).force, 0.7, kTight);
}

TEST(WaltonNormal, CycleReturnsESquaredOfTheWork) {
  // Work in: ½K1 α_max² = 5e-3 J; work out: ½K2 (α_max − α0)² = 1.25e-3 J = e² of it.
  const double w_in = 0.5 * 100 * 0.01 * 0.01;
  const NormalResult top = walton_normal(law(), 0.01, 0.0);
  EXPECT_NEAR(top.elastic_energy, 0.25 * w_in, kTight);
}

// ---- the frozen branches (CVODE) against the law ----

TEST(WaltonNormalBranches, BranchForcesAreWaltonsOnTheirDomains) {
  const WaltonNormalLaw law{100.0, 400.0, NormalModel::walton};  // e = 0.5, α0 = 0.75 α_max
  EXPECT_NEAR(branch_force(law, NormalBranch::loading, 0.01, 0.0), walton_normal(law, 0.01, 0.005).force, kTight);
  EXPECT_NEAR(branch_force(law, NormalBranch::unloading, 0.009, 0.01), walton_normal(law, 0.009, 0.01).force, kTight);
  EXPECT_EQ(branch_force(law, NormalBranch::released, 0.007, 0.01), walton_normal(law, 0.007, 0.01).force);
  // Continued beyond the domain, linearly: no kink inside a step that straddles a switch.
  EXPECT_NEAR(branch_force(law, NormalBranch::loading, -0.001, 0.0), -0.1, kTight);
  EXPECT_NEAR(branch_force(law, NormalBranch::unloading, 0.007, 0.01), -0.2, kTight);
  EXPECT_EQ(branch_stiffness(law, NormalBranch::unloading), 400.0);
}

TEST(WaltonNormalBranches, BranchDecidedFromTheState) {
  const WaltonNormalLaw law{100.0, 400.0, NormalModel::walton};
  double amax = 0.0;
  EXPECT_EQ(decide_branch(law, 0.01, 1.0, amax), NormalBranch::loading);
  EXPECT_EQ(amax, 0.01);
  amax = 0.0;  // at rest at its overlap: loading has ended, same force on the unloading line
  EXPECT_EQ(decide_branch(law, 0.01, 0.0, amax), NormalBranch::unloading);
  EXPECT_NEAR(branch_force(law, NormalBranch::unloading, 0.01, amax), 1.0, kTight);
  amax = 0.01;
  EXPECT_EQ(decide_branch(law, 0.009, -1.0, amax), NormalBranch::unloading);
  EXPECT_EQ(decide_branch(law, 0.007, -1.0, amax), NormalBranch::released);
  EXPECT_EQ(decide_branch(law, -0.001, -1.0, amax), NormalBranch::separated);
  EXPECT_EQ(amax, 0.0);
  const WaltonNormalLaw reset{100.0, 400.0, NormalModel::walton_thesis_reset};
  amax = 0.01;
  EXPECT_EQ(decide_branch(reset, 0.007, 1.0, amax), NormalBranch::loading);
  EXPECT_EQ(amax, 0.0);
}

}  // namespace
}  // namespace sievedem
