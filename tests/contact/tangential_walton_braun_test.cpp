// Walton–Braun tangential law: hand-derived increments, reversal, Coulomb cap, projection, and the
// closed-form initial loading curve T(s) = μN[1 − (1 − 2K0 s/(3μN))^{3/2}]; the rate form (CVODE's)
// against the discrete law.
#include "contact/tangential_walton_braun.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace sievedem {
namespace {

const WaltonBraunLaw kLaw{1000.0, 0.5};  // K0 = 1000 N/m, μ = 0.5
constexpr double kN = 20.0;              // μN = 10 N
const Vec3 kNormal = Vec3::UnitY();

TEST(WaltonBraun, FirstIncrementUsesK0) {
  TangentialHistory h;
  const auto r = walton_braun(kLaw, kN, kNormal, Vec3(1e-4, 0, 0), h);
  EXPECT_NEAR(r.force.x(), -0.1, 1e-15);
  EXPECT_FALSE(r.sliding);
}

TEST(WaltonBraun, StiffnessSoftensWithLoad) {
  TangentialHistory h;
  walton_braun(kLaw, kN, kNormal, Vec3(1e-4, 0, 0), h);
  const auto r = walton_braun(kLaw, kN, kNormal, Vec3(1e-4, 0, 0), h);
  // K_t = K0 (1 − 0.1/10)^{1/3}
  EXPECT_NEAR(r.force.x(), -0.1 - 0.1 * std::cbrt(0.99), 1e-14);
}

TEST(WaltonBraun, ReversalRestoresFullStiffness) {
  TangentialHistory h;
  for (int k = 0; k < 50; ++k) walton_braun(kLaw, kN, kNormal, Vec3(1e-4, 0, 0), h);
  const double before = h.force.x();
  const auto r = walton_braun(kLaw, kN, kNormal, Vec3(-1e-4, 0, 0), h);
  EXPECT_NEAR(r.force.x(), before + 0.1, 1e-14);  // K_t = K0 right after the reversal
  // T* in the new slip frame is −T of the old one, stored as τ* = T*/(μN), μN = 10 N.
  EXPECT_NEAR(h.t_star, before / (kLaw.mu * kN), 1e-15);
}

TEST(WaltonBraun, FrictionBuildsUpAgainAfterTheNormalForceFell) {
  // Issue 16 item 1: two micro-reversals at the Coulomb cap leave T* = +4.29 N (μN = 4.3 N); N then
  // falls to 2 % and comes back to half (μN = 2.15 N) under continued slip. With T* held in newtons
  // it stayed above μN, K_t was exactly 0 and the force stayed at its fallen cap (0.086 N). With
  // T* scaled with N (Walton & Braun 1986) the force must build up again to the cap, and |T| ≤ μN
  // at every step (Coulomb, up to the rounding of the final rescale: 4 ulp).
  const double n0 = 8.6, step = 1e-4, micro = 1e-5;  // ΔS, m: K0·ΔS = 0.1 N and 0.01 N
  TangentialHistory h;
  auto check = [&](double N, const Vec3& ds) {
    const auto r = walton_braun(kLaw, N, kNormal, ds, h);
    EXPECT_LE(r.force.norm(), kLaw.mu * N * (1 + 4e-16) + 1e-300);
    EXPECT_LE(std::abs(h.t_star), 1.0);
    return r;
  };
  for (int k = 0; k < 100; ++k) check(n0, Vec3(step, 0, 0));  // to the cap, 4.3 N
  check(n0, Vec3(-micro, 0, 0));                               // reversal 1: T = 4.29 N
  check(n0, Vec3(micro, 0, 0));                                // reversal 2: T* = +4.29 N
  EXPECT_NEAR(h.t_star * kLaw.mu * n0, 4.29, 1e-12);
  for (int k = 0; k < 20; ++k) check(n0 * (1 - 0.049 * (k + 1)), Vec3(step, 0, 0));  // N → 0.02·N0
  EXPECT_NEAR(h.force.norm(), 0.02 * kLaw.mu * n0, 1e-12);
  TangentialResult r;
  // Back at N0/2 and slipping on: from 0.086 N to the 2.15 N cap takes ≥ 21 increments of ≤ 0.1 N.
  for (int k = 0; k < 60; ++k) r = check(0.5 * n0, Vec3(step, 0, 0));
  EXPECT_NEAR(r.force.norm(), 0.5 * kLaw.mu * n0, 1e-12);
}

TEST(WaltonBraun, SlipReversalStarIsKeptWithinTheCap) {
  // The previous force was capped at the previous, larger μN: T* := T is brought within ±μN.
  TangentialHistory h;
  for (int k = 0; k < 200; ++k) walton_braun(kLaw, kN, kNormal, Vec3(1e-4, 0, 0), h);  // at 10 N
  walton_braun(kLaw, 0.25 * kN, kNormal, Vec3(-1e-4, 0, 0), h);  // reversal with μN = 2.5 N
  EXPECT_EQ(h.t_star, -1.0);
  EXPECT_LE(h.force.norm(), 2.5 * (1 + 4e-16));
}

TEST(WaltonBraun, CoulombCapHoldsInGrossSliding) {
  TangentialHistory h;
  const auto r = walton_braun(kLaw, kN, kNormal, Vec3(0.0, 0, 0.5), h);
  EXPECT_TRUE(r.sliding);
  EXPECT_NEAR(r.force.norm(), 10.0, 1e-12);
  EXPECT_LT(r.force.z(), 0.0);
}

TEST(WaltonBraun, PreviousForceIsProjectedOntoTheNewTangentPlane) {
  TangentialHistory h;
  h.force = Vec3(0.5, 0, 0.2);
  const auto r = walton_braun(kLaw, kN, Vec3::UnitX(), Vec3::Zero(), h);
  EXPECT_NEAR(r.force.x(), 0.0, 1e-15);
  EXPECT_NEAR(r.force.z(), 0.2, 1e-15);
}

TEST(WaltonBraun, InitialLoadingMatchesClosedForm) {
  // dT/ds = K0 (1 − T/μN)^{1/3}. Explicit increments of size h overestimate T by O(h):
  // with 20000 steps to s*/2 the local slope changes by < 1e-4 per step, so 1e-3 μN is ample.
  const double muN = kLaw.mu * kN;
  const double s_full = 3 * muN / (2 * kLaw.k0);
  const int steps = 20000;
  const double ds = 0.5 * s_full / steps;
  TangentialHistory h;
  for (int k = 0; k < steps; ++k) walton_braun(kLaw, kN, kNormal, Vec3(ds, 0, 0), h);
  const double s = 0.5 * s_full;
  const double exact = muN * (1 - std::pow(1 - 2 * kLaw.k0 * s / (3 * muN), 1.5));
  EXPECT_NEAR(-h.force.x(), exact, 1e-3 * muN);
}

TEST(WaltonBraun, FastCubeRootMatchesTheLibrary) {
  // detail::cbrt_unit stands for std::cbrt on (0, 1]: within a few ulp (1e-15 relative) there.
  double worst = 0;
  for (double x = 1e-12; x <= 1.0; x *= 1.0007) worst = std::max(worst, std::abs(detail::cbrt_unit(x) / std::cbrt(x) - 1));
  for (double x : {1e-300, 1e-160, 0.5, 0.999999999999, 1.0})
    worst = std::max(worst, std::abs(detail::cbrt_unit(x) / std::cbrt(x) - 1));
  EXPECT_LT(worst, 1e-15);
}

// ---- the rate form (CVODE) against the discrete law ----

constexpr double kRound = 1e-12;  // arithmetic on O(1) numbers: round-off only

TEST(WaltonBraunRate, StiffnessIsWaltonBraunsIncrementRate) {
  // walton_braun() advances f by −K_t·ds; the rate form uses the same K_t (δ = 0).
  const WaltonBraunLaw law{1000.0, 0.5};
  const Vec3 n = Vec3::UnitY();
  for (double t_star : {0.0, -0.6}) {  // τ* = T*/(μN): T* = 0 and −0.3 N
    TangentialHistory h;
    h.force = Vec3(-0.2, 0, 0);  // opposes a slip along +x: T = 0.2 N
    h.slip_dir = Vec3::UnitX();
    h.t_star = t_star;
    const double N = 1.0, ds = 1e-9;
    const TangentialResult r = walton_braun(law, N, n, Vec3(ds, 0, 0), h);
    const double kt = walton_braun_stiffness(law, 0.5 * N, 0.2, t_star * 0.5 * N);
    EXPECT_NEAR((-0.2 - r.force[0]) / ds, kt, 1e-6 * kt);
    const TangentialRate tr = tangential_rate(law, N, 0.0, n, Vec3::Zero(), Vec3(1, 0, 0), Vec3(-0.2, 0, 0), t_star, false, 0.0);
    EXPECT_NEAR(tr.rate[0], -kt, 1e-9 * kt);
  }
}

TEST(WaltonBraunRate, RateKeepsTheForceInTheTurningTangentPlane) {
  const WaltonBraunLaw law{1000.0, 0.5};
  const Vec3 n(0, 1, 0), ndot(0.3, 0, -0.2), vrel(0.1, 0, 0.05);
  const Vec3 f(0.05, 0, -0.1);
  for (bool sliding : {false, true}) {
    const TangentialRate tr = tangential_rate(law, 1.0, 7.0, n, ndot, vrel, f, 0.0, sliding, 0.0);
    EXPECT_NEAR(tr.rate.dot(n) + f.dot(ndot), 0.0, kRound) << "d(F·n)/dt = 0";
  }
  // Sliding: the force is μN along F̂ and its magnitude follows μ dN/dt.
  const Vec3 at(0.5, 0, 0);
  const TangentialRate s = tangential_rate(law, 1.0, 7.0, n, Vec3::Zero(), Vec3(-1, 0, 0), at, 0.0, true, 0.0);
  EXPECT_NEAR(s.force.norm(), 0.5, kRound);
  EXPECT_NEAR(s.rate.dot(at.normalized()), 0.5 * 7.0, kRound);
  // At the cap with the slip straight against F, K_t = 0: sliding goes on only while N falls.
  EXPECT_NEAR(s.slide_margin, -3.5, kRound);
  EXPECT_TRUE(decide_sliding(law, 1.0, -7.0, n, Vec3::Zero(), Vec3(-1, 0, 0), at, 0.0, 0.0));
  EXPECT_FALSE(decide_sliding(law, 1.0, 7.0, n, Vec3::Zero(), Vec3(-1, 0, 0), at, 0.0, 0.0));
}

}  // namespace
}  // namespace sievedem
