// Vibration parameters, thesis eqs (3-0-1)..(3-0-10) and Table 3.1. Symbols and units:
// vibration.hpp.
//
// Forward map, derived from the equations (the OCR text has slips, noted where they matter):
//   V = alpha sqrt(g sigma)                          (3-0-3)
//   v_2^2 = Vn^2 V^2, v_1^2 = v_3^2 = Vt^2 V^2       (3-0-9), Vt^2 = (3 - Vn^2)/2 from (3-0-10)
//   vamp_k = sqrt(2) v_k                             (3-0-5)
//   w_k = Gamma g / vamp_k                           (3-0-2) with a_k = vamp_k / w_k
//   f_k = w_k / (2 pi)                               Table 3.1's frq columns are in Hz
#include "theory/vibration.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "theory/constants.hpp"

namespace sievedem::theory {

namespace {


void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

void require_positive(double x, const char* what) {
  require(std::isfinite(x) && x > 0, fmt::format("{} must be > 0, got {}", what, x));
}

}  // namespace

BoundaryMotion boundary_motion(double alpha, double vn2, double gamma, double sigma, double g) {
  require_positive(alpha, "velocity intensity alpha");
  require(std::isfinite(vn2) && vn2 >= 0 && vn2 <= 3,
          fmt::format("Vn^2 must be in [0, 3] (Vn^2 + 2 Vt^2 = 3), got {}", vn2));
  require_positive(gamma, "acceleration of vibration Gamma");
  require_positive(sigma, "sphere diameter sigma [m]");
  require_positive(g, "gravity g [m/s^2]");

  const double v_rms = alpha * std::sqrt(g * sigma);  // (3-0-3)
  const double vt2 = 0.5 * (3.0 - vn2);               // (3-0-10): Vn^2 + 2 Vt^2 = 3
  const std::array<double, 3> share{vt2, vn2, vt2};   // x, z tangential; y normal (3-0-9)
  BoundaryMotion m;
  for (int k = 0; k < 3; ++k) {
    // (3-0-5) v_k^2 = vamp_k^2 / 2 with v_k^2 = share_k V^2
    m.vamp[k] = std::sqrt(2.0 * share[k]) * v_rms;
    // (3-0-2) Gamma = a w^2/g = vamp w/g -> w = Gamma g / vamp; a still axis has frequency 0
    m.frequency[k] = m.vamp[k] > 0 ? gamma * g / m.vamp[k] / (2.0 * kPi) : 0.0;
  }
  return m;
}

std::array<double, 3> axis_gamma(const BoundaryMotion& motion, double g) {
  require_positive(g, "gravity g [m/s^2]");
  std::array<double, 3> out{0, 0, 0};
  for (int k = 0; k < 3; ++k) out[k] = motion.vamp[k] * 2.0 * kPi * motion.frequency[k] / g;
  return out;
}

VibrationIntensity vibration_intensity(const BoundaryMotion& motion, double sigma, double g,
                                       double gamma_rel_tol) {
  require_positive(sigma, "sphere diameter sigma [m]");
  require_positive(g, "gravity g [m/s^2]");
  static const char* const kAxis[3] = {"x", "y", "z"};
  double sum_v2 = 0;  // v_1^2 + v_2^2 + v_3^2
  for (int k = 0; k < 3; ++k) {
    const double a = motion.vamp[k];
    const double f = motion.frequency[k];
    require(std::isfinite(a) && a >= 0,
            fmt::format("vamp{} must be >= 0 m/s, got {}", kAxis[k], a));
    require(std::isfinite(f) && f >= 0, fmt::format("frq{} must be >= 0 Hz, got {}", kAxis[k], f));
    require((a > 0) == (f > 0),
            fmt::format("axis {}: vamp = {} m/s with frequency {} Hz; a moving axis needs both "
                        "> 0, a still one both 0",
                        kAxis[k], a, f));
    sum_v2 += 0.5 * a * a;  // (3-0-5)
  }
  require(sum_v2 > 0, "the boundary does not move: alpha, Vn^2 and Gamma are undefined");

  const double v2 = sum_v2 / 3.0;  // (3-0-4)
  VibrationIntensity out;
  out.alpha = std::sqrt(v2 / (g * sigma));               // (3-0-3)
  out.vn2 = 0.5 * motion.vamp[1] * motion.vamp[1] / v2;  // (3-0-9), y normal
  out.vt2 = 0.25 * (motion.vamp[0] * motion.vamp[0] + motion.vamp[2] * motion.vamp[2]) / v2;

  const auto gk = axis_gamma(motion, g);  // (3-0-2) on each moving axis
  double gmin = INFINITY, gmax = 0, gsum = 0;
  int moving = 0;
  for (int k = 0; k < 3; ++k) {
    if (motion.vamp[k] <= 0) continue;
    gmin = std::min(gmin, gk[k]);
    gmax = std::max(gmax, gk[k]);
    gsum += gk[k];
    ++moving;
  }
  require(gmax - gmin <= gamma_rel_tol * gmax,
          fmt::format("the moving axes have different Gamma = vamp w/g (x {}, y {}, z {}); "
                      "(alpha, Vn^2, Gamma) describe one common Gamma",
                      gk[0], gk[1], gk[2]));
  out.gamma = gsum / moving;
  return out;
}

std::vector<Table31Row> table_3_1(double g) {
  constexpr double kSigma = 0.01;  // m, acrylic spheres of chapter 3
  constexpr double kGamma = 30.0;  // chosen in the text after (3-0-10)
  std::vector<Table31Row> rows;
  for (double alpha : {0.25, 0.5, 1.0}) {
    for (double vn2 : {0.0, 1.0, 2.0, 3.0}) {
      // Table 3.1 prints Vt^2 = 3 in the Vn^2 = 0 rows; (3-0-10) gives 1.5, and the printed vamps
      // (0.136 = sqrt(3) V for alpha = 0.25) are those of 1.5: the 3 is a misprint.
      rows.push_back(Table31Row{alpha, vn2, 0.5 * (3.0 - vn2),
                                boundary_motion(alpha, vn2, kGamma, kSigma, g)});
    }
  }
  return rows;
}

}  // namespace sievedem::theory
