// Walton–Braun tangential law: hand-derived increments, reversal, Coulomb cap, projection, and the
// closed-form initial loading curve T(s) = μN[1 − (1 − 2K0 s/(3μN))^{3/2}].
#include "contact/walton_braun_tangential.hpp"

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
  EXPECT_NEAR(h.t_star, before, 1e-14);           // T* in the new slip frame: −T of the old one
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

}  // namespace
}  // namespace sievedem
