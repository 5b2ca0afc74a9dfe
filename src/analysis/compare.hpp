// A sieving run set beside the Richman–Wang kinetic theory (thesis sections 1.3 and 3.4): the mass
// flux the theory predicts from the run's own measured granular temperature, solid fraction and
// mean normal velocity next to the floor, against the run's measured mass flow rate; the hold-up
// curve the theory integrates to from the same start; both against t and t*; and the empirical
// rate laws (thesis 1.2.5) fitted to the measured hold-up curve.
//
// The inputs and how they are read: analysis/run_measurements.hpp.
//
// The formula chain, per output interval k = 1..n-1 (SI units):
//   nu_k, T_k [m^2/s^2], u_k [m/s]      zone K, profile row k (measured, eqs 3-2-1, 3-2-2)
//   U_k = (y_f(t_k) - y_f(t_{k-1}))/(t_k - t_{k-1})  [m/s]  the floor's mean normal velocity over
//                                       the same interval the profiles average over
//   B = diag(vamp_k^2/2)  [m^2/s^2]     second moment of the floor velocity (1-3-2), sinusoid
//   N = +y, T N.b.N = T + vamp_y^2/2    [m^2/s^2]
//   phi = (U - u)/sqrt(2 T N.b.N)  [-]  (1-3-3), slip v = U - u, normal component
//   r = sigma/d, Delta = S2/d, d = sqrt(2) pitch - S2   [-]   the thesis's identification (3.4)
//   Q = nu rho_p (T N.b.N)^(1/2)/(2 pi)^(1/2) [1 - ((1+r)/(1+Delta))^2] F(phi)  [kg/(m^2 s)]
//                                       (1-3-4), F(phi) = exp(-phi^2) + sqrt(pi) phi erfc(-phi)
//   predicted mass flow rate  Q A  [kg/s]
//   m_t = M/(A rho_p sigma), M the mass on the sieve [kg]  (2-8-1: N pi sigma^2/(6A) for equal
//   spheres), so dm_t/dt = (dM/dt)/(A rho_p sigma) = -Q/(rho_p sigma)  [1/s]. This equals
//   dm_t/dt_bar = -q with q = Q/(rho_p sqrt(sigma g)) (1-3-5) and t_bar = t sqrt(g/sigma) (3-4-2):
//   (1-3-6) m_t(t+dt) = m_t(t) - q dt holds with dt in t_bar, not in seconds.
//   t* = [1 - ((1+r)/(1+Delta))^2] t sqrt(g/sigma)  [-]   (3-4-1), t measured from t_0.
//
// Measured mass flow rate. mass_holdup_remaining only falls (a sphere leaves it when it has
// fallen a diameter below the floor), unlike mass_holdup, which flickers as spheres sit in the
// apertures and the floor moves; it is a staircase of steps pi sigma^3/6 /(A sigma) per passed
// sphere, so the rate over one interval is a count of a few passages and noisy. The measured rate
// of interval k is -rho_p sigma A times the least-squares slope of m_t over the `window`
// intervals centred on interval k (shrunk symmetrically at the ends), i.e. a weighted mean of the
// per-interval differences, centred on the interval's midpoint like the profile averages
// (window 1 is the plain difference (m(t_{k-1}) - m(t_k))/(t_k - t_{k-1}), second-order at the
// midpoint). The predicted rate in the same row is the same weighted mean of the per-interval
// predictions, so a row compares like with like.
//
// Overall ratio: measured/predicted over every interval after the first output t_0, as the ratio
// of the mean rates, = (mass passed from t_0 to t_end)/(mass the theory passes in that time from
// the measured states); it is independent of the window. The mean of the row ratios is also given.
//
// Predicted hold-up: dm_t/dt = -Q(t)/(rho_p sigma), m_t(t_0) = the measured m_t(t_0), integrated
// with theory::integrate_hold_up; Q(t) from nu, T, U - u interpolated linearly between the interval
// midpoints (constant before the first and after the last).
#pragma once

#include <string>
#include <vector>

#include "analysis/run_measurements.hpp"
#include "theory/rate_laws.hpp"
#include "theory/richman_wang.hpp"

namespace sievedem {

// The Richman–Wang input for one measured state next to the floor: T [m^2/s^2], nu [-] and the
// normal slip U - u [m/s]; B = diag(vamp^2/2), N = +y, mesh ratios of the thesis (3.4) for a
// square lattice (d = sqrt(2) pitch - S2 is the bump diameter there), the bump diameter and S2 for
// a triangular one.
theory::RichmanWangInput flux_input(const RunMeasurements& run, double temperature,
                                    double solid_fraction, double slip_normal);
// Q [kg/(m^2 s)] of (1-3-4) for that state. nu = 0 gives 0; with neither the spheres nor the floor
// fluctuating (T N.b.N = 0) it is the deterministic limit nu rho_p open max(U - u, 0).
double predicted_flux(const RunMeasurements& run, double temperature, double solid_fraction,
                      double slip_normal);

struct CompareOptions {
  int window = 5;  // intervals in the measured-rate estimate (odd, >= 1)
  theory::HoldUpOptions hold_up{};
};

// One output interval (t_start, t_end].
struct IntervalComparison {
  double t_start = 0, t_end = 0, t_mid = 0;  // [s]
  double solid_fraction = 0;                 // nu [-]
  double temperature = 0;                    // T [m^2/s^2]
  double velocity_y = 0;                     // u_y [m/s]
  double floor_velocity_y = 0;               // U_y [m/s]
  double slip_normal = 0;                    // (U - u).N [m/s]
  double phi = 0;                            // (1-3-3) [-]
  double flux = 0;                           // Q [kg/(m^2 s)]
  double predicted_rate = 0;                 // Q A [kg/s]
  double measured_rate_interval = 0;         // -dM/dt over this interval alone [kg/s]
  double measured_rate = 0;                  // windowed [kg/s]
  double predicted_rate_window = 0;          // predicted_rate, same window weights [kg/s]
  double ratio = 0;                          // measured_rate / predicted_rate_window (NaN if 0)
};

struct RateLawFit {
  std::string label;    // "Kaye", "Whitby", "Standish (2 classes)"
  std::string curve;    // what was fitted, e.g. "m_t(t - t0)"
  bool ok = false;
  theory::FitResult result;
  std::string error;  // why not, when !ok
  std::string note;   // a converged fit that is not physical (a rate or share <= 0, Wr < 0)
};

struct Comparison {
  theory::MeshRatios mesh;            // d, r, Delta
  double open_factor = 0;             // 1 - ((1+r)/(1+Delta))^2 [-]
  double tstar_per_time = 0;          // t*/t [1/s]
  double boundary_moment_yy = 0;      // N.B.N = vamp_y^2/2 [m^2/s^2]
  int window = 1;

  std::vector<IntervalComparison> intervals;  // k = 1..n-1
  std::vector<double> time;                   // t_k [s]
  std::vector<double> tstar;                  // t*(t_k - t_0) [-]
  std::vector<double> holdup_measured;        // m_t [-]
  std::vector<double> holdup_predicted;       // m_t [-]

  double measured_mean_rate = 0;   // [kg/s]
  double predicted_mean_rate = 0;  // [kg/s]
  double ratio = 0;                // measured_mean_rate / predicted_mean_rate [-]
  double mean_of_ratios = 0;       // mean of the finite row ratios [-]

  std::vector<RateLawFit> fits;
};

// Throws std::invalid_argument for a bad window, std::runtime_error (naming the run file) when
// the measurements cannot be evaluated, e.g. fewer than two outputs or a non-finite value.
Comparison compare_run(const RunMeasurements& run, const CompareOptions& options = {});

}  // namespace sievedem
