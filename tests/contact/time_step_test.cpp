// The contact time and the fixed step's accuracy bound on Walton's law (contact/time_step.hpp):
// closed forms; tests/integrate/fixed_step_test.cpp checks the bound against measured collisions.
#include "contact/time_step.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace sievedem {
namespace {

TEST(TimeStep, WaltonContactTimeIsTwoQuarterPeriods) {
  // K2 = K1/e² with e = 0.5: (π/2)(1 + e)√(m*/K1).
  EXPECT_NEAR(walton_contact_time(100.0, 400.0, 1.0), 0.5 * M_PI * 1.5 * 0.1, 1e-15);
}

TEST(TimeStep, ThesisStepsPerCollisionInvertsEquation231) {
  // dt = (π e/n)·√(π d³ ρ/(12 K1)) at n = 72.
  const double e = 0.9, d = 0.01, rho = 1200, k1 = 1.55e5;
  const double dt = M_PI * e / 72 * std::sqrt(M_PI * d * d * d * rho / (12 * k1));
  EXPECT_NEAR(thesis_steps_per_collision(dt, e, d, rho, k1), 72.0, 1e-12);
}

TEST(TimeStep, RestitutionBoundHasItsClosedForms) {
  // (ω1dt)²/4·(1 + 1/e²), ω1dt = π(1+e)/(2n): at e = 1, π²/(2n²); the root of 10 % is π/√0.2.
  for (double n : {2.0, 5.0, 76.0}) EXPECT_NEAR(walton_restitution_error(1.0, n), M_PI * M_PI / (2 * n * n), 1e-15);
  EXPECT_NEAR(walton_min_steps(1.0, 0.1), M_PI / std::sqrt(0.2), 1e-12);
  for (double e : {0.1, 0.3, 0.6, 0.9, 1.0}) {
    const double n = walton_min_steps(e, 0.1);
    EXPECT_NEAR(walton_restitution_error(e, n), 0.1, 1e-12) << e;
    EXPECT_GT(walton_restitution_error(e, 0.99 * n), 0.1) << e;  // decreasing in n
  }
}

}  // namespace
}  // namespace sievedem
