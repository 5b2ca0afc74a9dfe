// A run against the Richman–Wang flux: thesis 1.3 eqs (1-3-3)..(1-3-6), 3.4 eqs (3-4-1), (3-4-2).
// The formula chain, its units and the choices made are in compare.hpp.
#include "analysis/compare.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/least_squares.hpp"
#include "io/hdf5_util.hpp"

namespace sievedem {

namespace {

namespace th = sievedem::theory;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Linear interpolation in x (increasing), constant outside.
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
  if (at <= x.front()) return y.front();
  if (at >= x.back()) return y.back();
  const std::size_t i = std::upper_bound(x.begin(), x.end(), at) - x.begin();  // x[i-1] <= at < x[i]
  const double w = (at - x[i - 1]) / (x[i] - x[i - 1]);
  return y[i - 1] + w * (y[i] - y[i - 1]);
}

struct FluxState {
  double Q = 0;    // kg/(m^2 s)
  double phi = 0;  // [-]
};

FluxState evaluate_flux(const RunMeasurements& run, double temperature, double solid_fraction,
                        double slip_normal) {
  if (!std::isfinite(temperature) || temperature < 0)
    throw std::runtime_error(
        fmt::format("granular temperature T = {} m^2/s^2 is not >= 0", temperature));
  if (!std::isfinite(solid_fraction) || solid_fraction < 0 || solid_fraction >= 1)
    throw std::runtime_error(fmt::format("solid fraction nu = {} is not in [0, 1)", solid_fraction));
  if (!std::isfinite(slip_normal))
    throw std::runtime_error(fmt::format("slip velocity {} m/s is not finite", slip_normal));
  const th::RichmanWangInput in = flux_input(run, temperature, solid_fraction, slip_normal);
  const double spread = temperature + in.boundary_moment[1][1];  // T N.b.N, N = +y
  if (spread <= 0) {
    // Neither spheres nor floor fluctuate: every sphere crosses at the slip speed, if towards the
    // floor (the phi -> +-inf limit of (1-3-4), F(phi) ~ 2 sqrt(pi) phi or 0).
    const double open = th::open_factor(in.r, in.delta);
    return {solid_fraction * run.particle_density * open * std::max(slip_normal, 0.0),
            slip_normal > 0 ? INFINITY : (slip_normal < 0 ? -INFINITY : 0.0)};
  }
  const th::RichmanWangFlux f = th::richman_wang_flux(in);
  return {solid_fraction == 0 ? 0.0 : f.Q, f.phi};
}

// Runs f, turning the theory's std::invalid_argument (a value out of its domain, here a measured
// one) into std::runtime_error naming the run file: bad data, not a bad argument.
template <class F>
auto with_context(const std::string& path, const std::string& what, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(fmt::format("{}: {}: {}", path, what, e.what()));
  } catch (const io::IoError&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(fmt::format("{}: {}: {}", path, what, e.what()));
  }
}

}  // namespace

// ---- The flux -------------------------------------------------------------------------------

th::RichmanWangInput flux_input(const RunMeasurements& run, double temperature,
                                double solid_fraction, double slip_normal) {
  th::RichmanWangInput in;
  in.temperature = temperature;
  in.slip_velocity = {0.0, slip_normal, 0.0};  // only v.N enters (1-3-3), (1-3-4)
  in.normal = {0.0, 1.0, 0.0};                 // inward: the floor is below the spheres
  in.boundary_moment = th::sinusoidal_boundary_moment(run.velocity_amplitude);
  in.solid_fraction = solid_fraction;
  in.particle_density = run.particle_density;
  in.particle_diameter = run.sigma;
  in.gravity = run.gravity;
  // Section 3.4: s = S2 and d = sqrt(2) pitch - S2 on the square mesh (which is the bump
  // diameter); the triangular mesh's S2 = (2/sqrt 3) pitch - d gives the same d = bump diameter.
  const th::MeshRatios m = run.rectangular
                               ? th::thesis_mesh_ratios(run.sigma, run.aperture, run.pitch)
                               : th::mesh_ratios(run.sigma, run.aperture, run.bump_diameter);
  in.r = m.r;
  in.delta = m.delta;
  return in;
}

double predicted_flux(const RunMeasurements& run, double temperature, double solid_fraction,
                      double slip_normal) {
  return evaluate_flux(run, temperature, solid_fraction, slip_normal).Q;
}

// ---- The comparison -------------------------------------------------------------------------

Comparison compare_run(const RunMeasurements& run, const CompareOptions& options) {
  if (options.window < 1 || options.window % 2 == 0)
    throw std::invalid_argument(
        fmt::format("--window {}: the window must be an odd number of intervals >= 1",
                    options.window));
  const std::size_t n = run.time.size();
  if (n < 2 || run.holdup_remaining.size() != n || run.floor_y.size() != n ||
      run.solid_fraction.size() != n || run.temperature.size() != n || run.velocity_y.size() != n)
    throw std::runtime_error(
        fmt::format("{}: compare needs two or more outputs with every column", run.path));

  Comparison c;
  c.window = options.window;
  with_context(run.path, "sieve geometry", [&] {
    const th::RichmanWangInput in = flux_input(run, 0.0, 0.0, 0.0);
    c.mesh = run.rectangular ? th::thesis_mesh_ratios(run.sigma, run.aperture, run.pitch)
                             : th::mesh_ratios(run.sigma, run.aperture, run.bump_diameter);
    c.open_factor = th::open_factor(in.r, in.delta);
    c.tstar_per_time = th::tstar_per_time(in.r, in.delta, run.sigma, run.gravity);
    c.boundary_moment_yy = in.boundary_moment[1][1];
    return 0;
  });
  const double mass_scale = run.mass_per_holdup();  // kg per unit m_t

  // Per interval k = 1..n-1: measured state, predicted flux, measured rate.
  const double t0 = run.time.front(), m0 = run.holdup_remaining.front();
  std::vector<double> passed(n, 0.0), predicted_passed(n, 0.0);  // kg since t0
  for (std::size_t k = 1; k < n; ++k) {
    IntervalComparison row;
    row.t_start = run.time[k - 1];
    row.t_end = run.time[k];
    row.t_mid = 0.5 * (row.t_start + row.t_end);
    const double dt = row.t_end - row.t_start;
    row.solid_fraction = run.solid_fraction[k];
    row.temperature = run.temperature[k];
    row.velocity_y = run.velocity_y[k];
    row.floor_velocity_y = (run.floor_y[k] - run.floor_y[k - 1]) / dt;
    row.slip_normal = row.floor_velocity_y - row.velocity_y;
    const FluxState f =
        with_context(run.path, fmt::format("zone {} at output {} (t = {} s)", run.zone, k, row.t_end),
                     [&] { return evaluate_flux(run, row.temperature, row.solid_fraction, row.slip_normal); });
    row.phi = f.phi;
    row.flux = f.Q;
    row.predicted_rate = f.Q * run.area;
    row.measured_rate_interval =
        (run.holdup_remaining[k - 1] - run.holdup_remaining[k]) * mass_scale / dt;
    passed[k] = (m0 - run.holdup_remaining[k]) * mass_scale;
    predicted_passed[k] = predicted_passed[k - 1] + row.predicted_rate * dt;
    c.intervals.push_back(row);
  }

  // Windowed rates: least-squares slopes of the passed mass over the same points.
  const std::size_t half = static_cast<std::size_t>(options.window / 2);
  double ratio_sum = 0;
  std::size_t ratio_count = 0;
  for (std::size_t i = 1; i < n; ++i) {  // interval i spans points i-1, i
    const std::size_t h = std::min({half, i - 1, n - 1 - i});
    IntervalComparison& row = c.intervals[i - 1];
    row.measured_rate = lsq_slope(run.time, passed, i - 1 - h, i + h);
    row.predicted_rate_window = lsq_slope(run.time, predicted_passed, i - 1 - h, i + h);
    row.ratio = row.predicted_rate_window > 0 ? row.measured_rate / row.predicted_rate_window : kNaN;
    if (std::isfinite(row.ratio)) ratio_sum += row.ratio, ++ratio_count;
  }
  const double span = run.time.back() - t0;
  c.measured_mean_rate = passed.back() / span;
  c.predicted_mean_rate = predicted_passed.back() / span;
  c.ratio = c.predicted_mean_rate > 0 ? c.measured_mean_rate / c.predicted_mean_rate : kNaN;
  c.mean_of_ratios = ratio_count > 0 ? ratio_sum / static_cast<double>(ratio_count) : kNaN;

  // The theory's hold-up from the same start: dm_t/dt = -Q/(rho_p sigma), Q from the measured
  // state interpolated between interval midpoints.
  std::vector<double> mid, temperature, nu, slip;
  for (const IntervalComparison& row : c.intervals) {
    mid.push_back(row.t_mid);
    temperature.push_back(row.temperature);
    nu.push_back(row.solid_fraction);
    slip.push_back(row.slip_normal);
  }
  const double per_holdup_flux = run.particle_density * run.sigma;  // kg/m^2 per unit m_t
  const th::HoldUpRate q = [&](double, double t) {
    return evaluate_flux(run, interpolate(mid, temperature, t), interpolate(mid, nu, t),
                         interpolate(mid, slip, t))
               .Q /
           per_holdup_flux;  // [1/s]
  };
  c.time = run.time;
  c.holdup_measured = run.holdup_remaining;
  c.holdup_predicted = with_context(run.path, "predicted hold-up", [&] {
    return th::integrate_hold_up(m0, run.time, q, options.hold_up);
  });
  for (double t : run.time) c.tstar.push_back(c.tstar_per_time * (t - t0));

  // Rate laws (thesis 1.2.5) on the measured curve, t from t0.
  th::Curve holdup, passing;
  holdup.source = passing.source = run.path;
  holdup.y_name = "m_t";
  passing.y_name = "m_t0 - m_t";
  for (std::size_t k = 0; k < n; ++k) {
    holdup.t.push_back(run.time[k] - t0);
    holdup.y.push_back(run.holdup_remaining[k]);
    passing.t.push_back(run.time[k] - t0);
    passing.y.push_back(m0 - run.holdup_remaining[k]);
  }
  auto fit = [&](const std::string& label, const std::string& curve, auto&& f) {
    RateLawFit r;
    r.label = label;
    r.curve = curve;
    try {
      r.result = f();
      r.ok = true;
    } catch (const std::exception& e) {
      r.error = e.what();
    }
    if (r.ok && r.result.law != th::RateLaw::whitby)
      for (const th::FitParameter& p : r.result.parameters)
        if (p.name == "Wr" ? p.value < 0 : !(p.value > 0))
          r.note = fmt::format("not physical: {} = {:.4g} (rates and shares must be positive, the "
                               "residue Wr >= 0)",
                               p.name, p.value);
    c.fits.push_back(r);
  };
  fit("Kaye", "m_t vs t - t0", [&] { return th::fit_kaye(holdup); });
  fit("Whitby", "m_t0 - m_t vs t - t0", [&] { return th::fit_whitby(passing); });
  fit("Standish (2 classes)", "m_t vs t - t0", [&] { return th::fit_standish(holdup, 2); });
  return c;
}
}  // namespace sievedem
