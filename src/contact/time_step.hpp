// The contact time and the step it allows: Walton's exact head-on duration, the thesis's
// eq. 2-3-1 and the accuracy bound of a fixed step on Walton's law.
#pragma once

namespace sievedem {

// Exact duration of a head-on Walton contact of reduced mass m* (m/2 for two equal spheres of
// mass m, m for a sphere on a wall): t_c = (π/2)(1 + e)·√(m*/K1), e = √(K1/K2), a loading and
// an unloading quarter period.
double walton_contact_time(double k1, double k2, double reduced_mass);

// The thesis's eq. 2-3-1, dt = (π e/n)·√(π d³ ρ/(12 K1)), solved for the n a dt corresponds to
// (d the diameter). It uses π·e where the exact duration has (π/2)(1 + e), so it counts fewer
// steps per collision than there are (72 instead of 76 for the thesis's own numbers).
double thesis_steps_per_collision(double dt, double e, double d, double rho, double k1);

// Predicted relative restitution error |Δe|/e of either fixed-step scheme (one leapfrog map on a
// velocity-independent force) on Walton's partially latching law with n = t_c/dt steps per contact,
// at any n and any phase at which the contact starts:
//   |Δe|/e ≤ (ω1dt)²/4·(1 + 1/e²),   ω1dt = π(1+e)/(2n)
// verification/two_sphere's exact discrete identity gives e_num² − e² = (ω1dt)²·B + O(dt³) with
// |B| ≤ ¼ for any start, end and turning phases, i.e. |Δe|/e ≈ (ω1dt)²/(8e²) at leading order; its
// higher orders grow with the release spring's ω2dt = ω1dt/e, and at coarse n the leading term is
// exceeded (e = 0.3, n = 5: 0.33 measured against 0.23). The bound used adds the release term:
// each switch of the force inside a step (start on K1, release on K2 = K1/e²) errs by at most
// (ω dt)²/4 of the speed. The integer-n form of two_sphere, π⁴/(48n³) at e = 1, holds only when
// start and end phases cancel (a whole number of steps per contact): at n = 50.5 the error is 29×
// that, so it is no bound for a bed. Checked against head-on runs over 20 start phases, n = 2.8 …
// 50.5, e = 0.3 … 1 (tests/integrate/fixed_step_test.cpp): the measured error stays below it.
double walton_restitution_error(double e, double n);
// The smallest n at which walton_restitution_error(e, n) ≤ rel (it decreases with n).
double walton_min_steps(double e, double rel);
// A fixed step is refused where the predicted restitution error exceeds this (10 %).
constexpr double kMaxRestitutionError = 0.1;

}  // namespace sievedem
