// Vibration parameters of the sieve floor: from the kinetic-theory groups (alpha, Vn^2, Gamma) to
// the per-axis velocity amplitude and frequency of v_k(t) = vamp_k cos(w_k t), and back.
//
// Source: Yung (1996) thesis, chapter 3 introduction, eqs (3-0-1)..(3-0-10) and Table 3.1.
//
// Symbols (SI units); axes x, y, z with y the sieve normal (opposite to gravity), x and z
// tangential:
//   vamp_k  velocity amplitude on axis k, vamp_k = a_k w_k                               [m/s]
//   a_k     displacement amplitude on axis k                                             [m]
//   w_k     angular frequency on axis k                                                  [rad/s]
//   f_k     frequency on axis k, f_k = w_k / (2 pi)  (Table 3.1's frqx, frqy, frqz)       [Hz]
//   v_k     rms velocity on axis k, v_k^2 = vamp_k^2 / 2  (3-0-5)                         [m/s]
//   V       rms boundary velocity, V^2 = (v_1^2 + v_2^2 + v_3^2)/3  (3-0-4)               [m/s]
//   alpha   velocity intensity, alpha = V / sqrt(g sigma)  (3-0-3)                        [-]
//   Vn^2    normal share, Vn = v_2 / V  (3-0-9)                                           [-]
//   Vt^2    tangential share, Vt = v_1/V = v_3/V; Vn^2 + 2 Vt^2 = 3  (3-0-10)             [-]
//   Gamma   acceleration of vibration, Gamma = a w^2 / g = vamp w / g, the same on every
//           moving axis  (3-0-2)                                                          [-]
//   sigma   diameter of the flowing spheres                                               [m]
//   g       gravitational acceleration                                                    [m/s^2]
#pragma once

#include <array>
#include <vector>

namespace sievedem::theory {

struct VibrationIntensity {
  double alpha = 0;  // V / sqrt(g sigma) [-]
  double vn2 = 0;    // Vn^2 in [0, 3] [-]
  double gamma = 0;  // a w^2 / g [-]
  double vt2 = 0;    // Vt^2 = (3 - Vn^2)/2 [-] (output only; forward ignores it)
};

struct BoundaryMotion {
  std::array<double, 3> vamp{0, 0, 0};       // vamp_x, vamp_y, vamp_z [m/s]
  std::array<double, 3> frequency{0, 0, 0};  // f_x, f_y, f_z [Hz]; 0 on an axis that does not move
};

// Forward: (alpha, Vn^2, Gamma, sigma, g) -> per-axis vamp and frequency. x and z get the same
// tangential share Vt^2 = (3 - Vn^2)/2. Throws std::invalid_argument for alpha <= 0, Vn^2 outside
// [0, 3], Gamma <= 0, sigma <= 0 or g <= 0.
BoundaryMotion boundary_motion(double alpha, double vn2, double gamma, double sigma = 0.01,
                               double g = 9.81);

// Back: amplitudes and frequencies -> (alpha, Vn^2, Gamma, Vt^2). Gamma is taken from the moving
// axes, which must agree to relative `gamma_rel_tol` (the forward map gives one Gamma for all).
// Vt^2 is the mean of the x and z shares, so Vn^2 + 2 Vt^2 = 3 holds also when they differ.
// Throws std::invalid_argument when nothing moves, an amplitude is negative, a moving axis has no
// frequency (or a still one has a frequency), or the axes' Gamma disagree.
VibrationIntensity vibration_intensity(const BoundaryMotion& motion, double sigma = 0.01,
                                       double g = 9.81, double gamma_rel_tol = 1e-9);

// Gamma_k = vamp_k w_k / g of each axis [-] (0 on a still axis).
std::array<double, 3> axis_gamma(const BoundaryMotion& motion, double g = 9.81);

// One row of Table 3.1.
struct Table31Row {
  double alpha = 0;
  double vn2 = 0;
  double vt2 = 0;
  BoundaryMotion motion;
};

// Table 3.1: alpha in {0.25, 0.5, 1} x Vn^2 in {0, 1, 2, 3}, sigma = 0.01 m, Gamma = 30, in the
// thesis's order (alpha outer). g defaults to 9.81 m/s^2; the thesis's printed values are those of
// g = 9.8 (see tests/theory/vibration_test.cpp).
std::vector<Table31Row> table_3_1(double g = 9.81);

}  // namespace sievedem::theory
