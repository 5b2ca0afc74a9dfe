// Richman & Wang flux through a vibrating bumpy boundary: thesis section 1.3, eqs (1-3-1)..(1-3-6),
// and the time scale of section 3.4, eqs (3-4-1), (3-4-2). Symbols and units: richman_wang.hpp.
//
// Derivation used to check the OCR text. The normal velocity of a sphere relative to the boundary,
// w = (c - u).N, is Gaussian with mean v.N and variance s^2 = T + N.B.N = T N.b.N (Maxwellian
// spheres, Maxwellian boundary (1-3-1)). The mass crossing per unit area and time is rho * open *
// E[max(w, 0)], and E[max(w, 0)] = s/sqrt(2 pi) [exp(-phi^2) + sqrt(pi) phi erfc(-phi)] with phi =
// v.N/(sqrt(2) s), which is (1-3-3) and (1-3-4) once the missing bracket of (1-3-4) is restored.
#include "theory/richman_wang.hpp"

#include <fmt/format.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <gsl/gsl_sf_erf.h>

#include <cmath>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>

#include "theory/constants.hpp"

namespace sievedem::theory {

namespace {

const double kSqrtPi = std::sqrt(kPi);
const double kSqrt2Pi = std::sqrt(2.0 * kPi);

// The last reason GSL reported on this thread; read by check_gsl.
thread_local std::string g_gsl_reason;

void record_gsl_error(const char* reason, const char* file, int line, int gsl_errno) {
  g_gsl_reason = fmt::format("{} [{}:{}, {}]", reason ? reason : "", file ? file : "?", line,
                             gsl_strerror(gsl_errno));
}

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

void require_finite(double x, const char* name) {
  require(std::isfinite(x), fmt::format("{} must be finite, got {}", name, x));
}

}  // namespace

void install_gsl_error_handler() {
  static std::once_flag once;
  // GSL's default handler calls abort(); a library must report instead.
  std::call_once(once, [] { gsl_set_error_handler(&record_gsl_error); });
}

void check_gsl(int status, const char* call) {
  std::string reason;
  reason.swap(g_gsl_reason);  // consumed either way, so a later failure never shows a stale one
  if (status == GSL_SUCCESS) return;
  throw std::runtime_error(fmt::format("{} failed: {}{}", call, gsl_strerror(status),
                                       reason.empty() ? "" : " (" + reason + ")"));
}

Mat3 sinusoidal_boundary_moment(const Vec3& vamp) {
  Mat3 b{};
  for (int k = 0; k < 3; ++k) {
    require_finite(vamp[k], "velocity amplitude");
    b[k][k] = 0.5 * vamp[k] * vamp[k];  // <(vamp cos wt)^2> = vamp^2/2, as in (3-0-5)
  }
  return b;
}

double normal_spread(double temperature, const Mat3& boundary_moment, const Vec3& normal) {
  require(std::isfinite(temperature) && temperature >= 0,
          fmt::format("granular temperature T must be >= 0 m^2/s^2, got {}", temperature));
  const double norm = std::sqrt(dot(normal, normal));
  require(std::abs(norm - 1.0) <= 1e-9,
          fmt::format("normal N must be a unit vector, |N| = {}", norm));
  double nbn = 0;  // N.B.N
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) nbn += normal[i] * boundary_moment[i][j] * normal[j];
  require(std::isfinite(nbn) && nbn >= 0,
          fmt::format("N.B.N must be >= 0 (B is a second moment), got {}", nbn));
  // b = I + B/T, so T N.b.N = T + N.B.N; written this way it also holds at T = 0.
  const double spread = temperature + nbn;
  require(spread > 0, "T N.b.N is zero: neither the spheres nor the boundary fluctuate");
  return spread;
}

double slip_parameter(const Vec3& slip_velocity, double temperature, const Mat3& boundary_moment,
                      const Vec3& normal) {
  for (double c : slip_velocity) require_finite(c, "slip velocity");
  // (1-3-3): phi = v.N / sqrt(2 T N.b.N)
  return dot(slip_velocity, normal) /
         std::sqrt(2.0 * normal_spread(temperature, boundary_moment, normal));
}

double erfc_term(double phi) {
  require(!std::isnan(phi), "phi must not be NaN");
  if (phi == -INFINITY) return 0.0;
  if (phi == INFINITY) return INFINITY;
  // Below phi = -2 the two terms cancel (their sum ~ exp(-phi^2)/(2 phi^2)); there, with x = -phi,
  // Laplace's continued fraction erfc(x) = exp(-x^2)/sqrt(pi) / (x + K(x)),
  // K(x) = (1/2)/(x + (2/2)/(x + (3/2)/(x + ...))), gives F = exp(-x^2) K/(x + K) without
  // cancellation. 200 terms converge to round-off for x >= 2.
  constexpr double kTail = -2.0;
  if (phi < kTail) {
    const double x = -phi;
    double k = 0.0;
    for (int n = 200; n >= 1; --n) k = (0.5 * n) / (x + k);
    return std::exp(-x * x) * k / (x + k);
  }
  install_gsl_error_handler();
  gsl_sf_result erfc_minus_phi;
  check_gsl(gsl_sf_erfc_e(-phi, &erfc_minus_phi), "gsl_sf_erfc_e");
  // Bracket of (1-3-4). The OCR text misprints it as "[1 - ((1+r)/(1+D))^2] exp(-phi^2) +
  // pi^(1/2) phi erfc(-phi)]": the opening bracket before exp is lost; the whole sum multiplies the
  // prefactor (it is E[max(w,0)] of the header derivation, and reduces to (1-3-5) at phi = 0).
  return std::exp(-phi * phi) + kSqrtPi * phi * erfc_minus_phi.val;
}

double open_factor(double r, double delta) {
  require(std::isfinite(r) && r > 0, fmt::format("r = sigma/d must be > 0, got {}", r));
  require(std::isfinite(delta) && delta > 0, fmt::format("Delta = s/d must be > 0, got {}", delta));
  if (delta <= r) return 0.0;  // aperture narrower than a sphere: nothing passes
  const double ratio = (1.0 + r) / (1.0 + delta);
  return 1.0 - ratio * ratio;  // (1-3-4), (1-3-5), (3-4-1)
}

MeshRatios mesh_ratios(double sigma, double spacing, double d) {
  require(std::isfinite(sigma) && sigma > 0, fmt::format("sigma must be > 0 m, got {}", sigma));
  require(std::isfinite(spacing) && spacing > 0,
          fmt::format("mean spacing s must be > 0 m, got {}", spacing));
  require(std::isfinite(d) && d > 0,
          fmt::format("boundary sphere diameter d must be > 0 m, got {}", d));
  return MeshRatios{d, sigma / d, spacing / d};  // r = sigma/d, Delta = s/d (after 1-3-4)
}

MeshRatios thesis_mesh_ratios(double sigma, double aperture_s2, double pitch) {
  require(std::isfinite(pitch) && pitch > 0, fmt::format("pitch must be > 0 m, got {}", pitch));
  require(std::isfinite(aperture_s2) && aperture_s2 > 0,
          fmt::format("aperture S2 must be > 0 m, got {}", aperture_s2));
  // Section 3.4: d = 0.01 sqrt(2) - S2 for pitch 0.01 m (the diagonal gap of a square cell), and
  // the thesis takes s = S2.
  const double d = std::sqrt(2.0) * pitch - aperture_s2;
  require(d > 0, fmt::format("aperture S2 = {} m leaves no boundary sphere: S2 must be < sqrt(2) "
                             "pitch = {} m",
                             aperture_s2, std::sqrt(2.0) * pitch));
  return mesh_ratios(sigma, aperture_s2, d);
}

double dimensionless_flux_phi0(double solid_fraction, double tau_nbn, double r, double delta) {
  require(std::isfinite(solid_fraction) && solid_fraction >= 0 && solid_fraction < 1,
          fmt::format("solid fraction must be in [0, 1), got {}", solid_fraction));
  require(std::isfinite(tau_nbn) && tau_nbn >= 0,
          fmt::format("tau N.b.N must be >= 0, got {}", tau_nbn));
  // (1-3-5), where the thesis says "dimensional mass flow rate" for the dimensionless one; its rho
  // is the bulk density nu rho_p and tau = T/(g sigma), neither defined in the thesis's text.
  return solid_fraction * std::sqrt(tau_nbn) / kSqrt2Pi * open_factor(r, delta);
}

RichmanWangFlux richman_wang_flux(const RichmanWangInput& in) {
  require(std::isfinite(in.solid_fraction) && in.solid_fraction >= 0 && in.solid_fraction < 1,
          fmt::format("solid fraction must be in [0, 1), got {}", in.solid_fraction));
  require(std::isfinite(in.particle_density) && in.particle_density > 0,
          fmt::format("particle density must be > 0 kg/m^3, got {}", in.particle_density));
  require(std::isfinite(in.particle_diameter) && in.particle_diameter > 0,
          fmt::format("particle diameter must be > 0 m, got {}", in.particle_diameter));
  require(std::isfinite(in.gravity) && in.gravity > 0,
          fmt::format("gravity must be > 0 m/s^2, got {}", in.gravity));

  RichmanWangFlux out;
  out.normal_spread = normal_spread(in.temperature, in.boundary_moment, in.normal);
  out.phi = slip_parameter(in.slip_velocity, in.temperature, in.boundary_moment, in.normal);
  out.open_factor = open_factor(in.r, in.delta);
  out.erfc_term = erfc_term(out.phi);
  const double rho = in.solid_fraction * in.particle_density;  // bulk density
  // (1-3-4): Q = rho (T N.b.N)^(1/2) / (2 pi)^(1/2) [open] [F(phi)]
  out.Q = rho * std::sqrt(out.normal_spread) / kSqrt2Pi * out.open_factor * out.erfc_term;
  const double velocity_scale = std::sqrt(in.particle_diameter * in.gravity);  // sqrt(sigma g)
  out.q = out.Q / (in.particle_density * velocity_scale);  // (1-3-5), left-hand side
  const double tau_nbn = out.normal_spread / (in.gravity * in.particle_diameter);
  out.q_phi0 = dimensionless_flux_phi0(in.solid_fraction, tau_nbn, in.r, in.delta);
  return out;
}

double tstar_per_time(double r, double delta, double sigma, double g) {
  require(std::isfinite(sigma) && sigma > 0, fmt::format("sigma must be > 0 m, got {}", sigma));
  require(std::isfinite(g) && g > 0, fmt::format("g must be > 0 m/s^2, got {}", g));
  // (3-4-1) t* = [1 - (1+r)^2/(1+Delta)^2] t_bar, (3-4-2) t_bar = t sqrt(g/sigma)
  return open_factor(r, delta) * std::sqrt(g / sigma);
}

double tstar(double t, double r, double delta, double sigma, double g) {
  require_finite(t, "time t");
  return t * tstar_per_time(r, delta, sigma, g);
}

namespace {

struct HoldUpSystem {
  const HoldUpRate* q = nullptr;
  std::exception_ptr error;  // an exception from q, carried across GSL's C frames
};

int hold_up_rhs(double t, const double y[], double dydt[], void* params) {
  auto* sys = static_cast<HoldUpSystem*>(params);
  try {
    const double m = y[0];
    const double rate = (*sys->q)(m > 0 ? m : 0.0, t);
    if (!std::isfinite(rate))
      throw std::runtime_error(
          fmt::format("hold-up rate q(m_t = {}, t = {}) = {} is not finite", m, t, rate));
    // (1-3-6) m_t(t+dt) = m_t(t) - q dt is the Euler step of dm_t/dt = -q; an empty sieve
    // stays empty, so a positive q is not applied once m_t <= 0.
    dydt[0] = (m <= 0 && rate > 0) ? 0.0 : -rate;
    return GSL_SUCCESS;
  } catch (...) {
    sys->error = std::current_exception();
    return GSL_EBADFUNC;  // makes the driver stop; the exception is rethrown below
  }
}

}  // namespace

std::vector<double> integrate_hold_up(double m0, const std::vector<double>& times,
                                      const HoldUpRate& q, const HoldUpOptions& options) {
  require(std::isfinite(m0) && m0 >= 0, fmt::format("initial hold-up m0 must be >= 0, got {}", m0));
  require(static_cast<bool>(q), "hold-up rate q is empty");
  require(!times.empty(), "hold-up output times are empty");
  for (std::size_t i = 0; i < times.size(); ++i) {
    require_finite(times[i], "output time");
    if (i > 0)
      require(times[i] > times[i - 1],
              fmt::format("output times must increase strictly: t[{}] = {} after {}", i, times[i],
                          times[i - 1]));
  }
  require(options.abs_tol > 0 && options.rel_tol >= 0 && options.initial_step > 0,
          "hold-up tolerances and initial step must be positive");

  install_gsl_error_handler();
  HoldUpSystem sys{&q, nullptr};
  gsl_odeiv2_system ode{&hold_up_rhs, nullptr, 1, &sys};
  gsl_odeiv2_driver* driver = gsl_odeiv2_driver_alloc_y_new(
      &ode, gsl_odeiv2_step_rk8pd, options.initial_step, options.abs_tol, options.rel_tol);
  if (driver == nullptr) check_gsl(GSL_ENOMEM, "gsl_odeiv2_driver_alloc_y_new");

  std::vector<double> out;
  out.reserve(times.size());
  double t = times.front();
  double y[1] = {m0};
  out.push_back(m0);
  try {
    for (std::size_t i = 1; i < times.size(); ++i) {
      const int status = gsl_odeiv2_driver_apply(driver, &t, times[i], y);
      if (sys.error) std::rethrow_exception(sys.error);
      check_gsl(status, "gsl_odeiv2_driver_apply");
      out.push_back(y[0] > 0 ? y[0] : 0.0);
    }
  } catch (...) {
    gsl_odeiv2_driver_free(driver);
    throw;
  }
  gsl_odeiv2_driver_free(driver);
  return out;
}

}  // namespace sievedem::theory
