// Linear spring–dashpot (LAMMPS gran/hooke): hand-derived forces, no clipping unless asked, and the
// closed-form duration and restitution against a fine numerical integration of one impact.
#include "contact/normal_hooke.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace sievedem {
namespace {

const HookeNormalLaw kLaw{1000.0, 10.0};  // k_n = 1000 N/m, γ_n = 10 1/s
constexpr double kMass = 0.5;             // m_eff, kg: η_n = 5 kg/s

TEST(HookeNormal, SpringPlusDashpot) {
  const auto r = hooke_normal(kLaw, 1e-3, 0.2, kMass);  // 1 N spring + 5·0.2 N dashpot
  EXPECT_NEAR(r.force, 2.0, 1e-15);
  EXPECT_NEAR(r.damping, 5.0, 1e-15);
  EXPECT_NEAR(r.elastic_energy, 0.5e-3, 1e-18);
}

TEST(HookeNormal, DashpotPullsWhileSeparatingUnlessLimited) {
  EXPECT_NEAR(hooke_normal(kLaw, 1e-3, -0.4, kMass).force, -1.0, 1e-15);  // as LAMMPS pair gran
  HookeNormalLaw limited = kLaw;
  limited.limit_damping = true;
  EXPECT_EQ(hooke_normal(limited, 1e-3, -0.4, kMass).force, 0.0);
}

TEST(HookeNormal, ClosedFormDurationAndRestitution) {
  // ω_d = √(k/m − γ²/4) = √1975 1/s: t_c = π/ω_d = 0.0706914 s, e = exp(−γ t_c/2) = 0.702256.
  EXPECT_NEAR(hooke_contact_time(kLaw, kMass), 0.0706913577, 1e-9);
  EXPECT_NEAR(hooke_restitution(kLaw, kMass), 0.7022563375, 1e-9);
  const double g = hooke_gamma_n_for_restitution(1.55e5, 0.9, 6.2832e-4 / 2);
  EXPECT_NEAR(g, 1489.03, 0.01);  // the peer-comparison value for the thesis's spheres
  EXPECT_NEAR(hooke_restitution({1.55e5, g}, 6.2832e-4 / 2), 0.9, 1e-12);
  EXPECT_FALSE(std::isfinite(hooke_contact_time({1.0, 100.0}, 1.0)));  // overdamped
}

TEST(HookeNormal, OneImpactIntegratedFinelyReboundsAtTheClosedForm) {
  // δ̈ = −F/m from δ = 0, δ̇ = v0 until δ returns to 0; velocity Verlet with 2e5 steps per contact
  // leaves a restitution error of O((dt/t_c)) ≈ 1e-5 from the end-of-contact step.
  const double v0 = 1.0, tc = hooke_contact_time(kLaw, kMass), dt = tc / 2e5;
  double d = 0, v = v0, a = -hooke_normal(kLaw, d, v, kMass).force / kMass, t = 0;
  while (true) {
    v += 0.5 * dt * a;
    d += dt * v;
    t += dt;
    if (d <= 0) break;
    a = -hooke_normal(kLaw, d, v, kMass).force / kMass;
    v += 0.5 * dt * a;
  }
  EXPECT_NEAR(-v / v0, hooke_restitution(kLaw, kMass), 1e-4);
  EXPECT_NEAR(t / tc, 1.0, 1e-4);
}

}  // namespace
}  // namespace sievedem
