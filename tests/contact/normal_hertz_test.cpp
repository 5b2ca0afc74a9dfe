// Hertz with Tsuji's dashpot (LAMMPS granular hertz/material + damping tsuji): hand-derived forces,
// effective moduli, Tsuji's α(e), and the Chung & Ooi (2011) test-1 analytic values.
#include "contact/normal_hertz.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace sievedem {
namespace {

TEST(HertzNormal, ForceDampingAndEnergyByHand) {
  // E* = 1 GPa, R* = 0.01 m, δ = 1e-4 m: a = 1e-3 m, k = (4/3)e6 N/m, F_e = 133.33 N;
  // α(0.5) = 0.340741, η = α·√(0.1·k) = 124.4209 kg/s.
  const HertzNormalLaw law{1e9, tsuji_alpha(0.5)};
  const auto r = hertz_normal(law, 1e-4, 0.1, 0.1, 0.01);
  EXPECT_NEAR(r.contact_radius, 1e-3, 1e-18);
  EXPECT_NEAR(r.damping, 124.4208844, 1e-6);
  EXPECT_NEAR(r.force, 133.3333333 + 12.44208844, 1e-6);
  EXPECT_NEAR(r.elastic_energy, 0.4 * 133.3333333 * 1e-4, 1e-9);
}

TEST(HertzNormal, TsujiPolynomial) {
  EXPECT_NEAR(tsuji_alpha(0.0), 1.2728, 1e-15);
  EXPECT_NEAR(tsuji_alpha(0.5), 0.340740625, 1e-12);
  EXPECT_NEAR(tsuji_alpha(1.0), 3e-4, 1e-12);  // the fit does not reach 0 at e = 1
}

TEST(HertzNormal, EffectiveModuli) {
  // Glass on glass (E = 48 GPa, ν = 0.2): E* = E/(2(1 − ν²)) = 25 GPa; on a rigid plane 50 GPa.
  EXPECT_NEAR(effective_modulus(48e9, 0.2, 48e9, 0.2), 25e9, 1.0);
  EXPECT_NEAR(effective_modulus(48e9, 0.2, HUGE_VAL, 0.0), 50e9, 1.0);
  // G* = E/(4(2 − ν)(1 + ν)) for equal bodies = 5.5556 GPa.
  EXPECT_NEAR(effective_shear_modulus(48e9, 0.2, 48e9, 0.2), 48e9 / 8.64, 1.0);
}

TEST(HertzNormal, ChungOoiTest1Analytic) {
  // Two glass spheres, R = 0.01 m, ρ = 2800 kg/m³, ±10 m/s: δ_max = 274 µm, t_c = 40.3 µs.
  const double m = 2800 * 4.0 / 3.0 * M_PI * 1e-6;
  EXPECT_NEAR(hertz_max_overlap(25e9, 0.005, m / 2, 20.0), 2.7411e-4, 1e-8);
  EXPECT_NEAR(hertz_contact_time(25e9, 0.005, m / 2, 20.0), 4.0339e-5, 1e-9);
}

}  // namespace
}  // namespace sievedem
