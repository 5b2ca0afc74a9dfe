// A run against the Richman–Wang flux: thesis 1.3 eqs (1-3-3)..(1-3-6), 3.4 eqs (3-4-1), (3-4-2).
// The formula chain, its units and the choices made are in compare.hpp.
#include "procedure/compare.hpp"

#include <fmt/format.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <toml.hpp>

#include "core/least_squares.hpp"
#include "io/hdf5_util.hpp"
#include "io/run_file.hpp"
#include "io/scene.hpp"

namespace sievedem {

namespace {

namespace th = sievedem::theory;

constexpr const char* kRunFormat = "sievedem-run";  // the / attribute `format` of io::RunFile
constexpr double kDefaultGravity = 9.81;            // m/s^2, when the scene has none
constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::size_t kMaxTableRows = 40;

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw io::IoError(fmt::format("{}: {}", path, what));
}

// A group that must exist, named in the message as /name.
io::Group require_group(hid_t root, const std::string& name, const std::string& path,
                        const std::string& why) {
  if (!io::link_exists(root, name, path))
    fail(path, fmt::format("group /{} is missing ({})", name, why));
  return io::open_group(root, name, path);
}

std::vector<double> require_doubles(hid_t group, const std::string& group_name,
                                    const std::string& name, const std::string& path,
                                    std::vector<hsize_t>* dims = nullptr) {
  if (!io::link_exists(group, name, path))
    fail(path, fmt::format("dataset /{}/{} is missing", group_name, name));
  try {
    return io::read_double_array(group, name, path, dims);
  } catch (const io::IoError& e) {
    fail(path, fmt::format("dataset /{}/{} cannot be read: {}", group_name, name, e.what()));
  }
}

// |gravity| from the scene text; the key is a 3-vector of numbers (integers allowed).
double scene_gravity(const std::string& text, const std::string& path) {
  try {
    std::istringstream in(text);
    const toml::value root = toml::parse(in, path + ":/scene");
    if (!root.is_table() || !root.contains("gravity")) return kDefaultGravity;
    const toml::value& g = toml::find(root, "gravity");
    double s = 0;
    for (const toml::value& c : g.as_array()) {
      const double x = c.is_integer() ? static_cast<double>(c.as_integer()) : c.as_floating();
      s += x * x;
    }
    return s > 0 ? std::sqrt(s) : kDefaultGravity;
  } catch (const std::exception& e) {
    fail(path, fmt::format("dataset /scene: gravity cannot be read: {}", e.what()));
  }
}

// The mean diameter of the first snapshot's spheres, for a scene without [pour].
double snapshot_diameter(hid_t root, const std::string& path) {
  if (!io::link_exists(root, "snapshots", path))
    fail(path, "the scene has no [pour] diameter and there is no /snapshots group to take sigma from");
  io::Group snaps = io::open_group(root, "snapshots", path);
  const auto names = io::link_names(snaps.get(), path);
  if (names.empty())
    fail(path, "the scene has no [pour] diameter and /snapshots is empty: sigma unknown");
  io::Group first = io::open_group(snaps.get(), names.front(), path);
  const auto radius = require_doubles(first.get(), "snapshots/" + names.front(), "radius", path);
  if (radius.empty()) fail(path, fmt::format("/snapshots/{}/radius is empty", names.front()));
  double s = 0;
  for (double r : radius) s += 2 * r;
  return s / static_cast<double>(radius.size());
}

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

std::string num(double x) { return std::isfinite(x) ? fmt::format("{:.10g}", x) : "nan"; }

}  // namespace

// ---- Reading --------------------------------------------------------------------------------

int floor_zone(const std::vector<double>& lower, const std::vector<double>& upper,
               double floor_top_y) {
  for (std::size_t k = 0; k < lower.size() && k < upper.size(); ++k)
    if (0.5 * (lower[k] + upper[k]) > floor_top_y) return static_cast<int>(k);
  throw std::runtime_error(fmt::format(
      "no zone has its centre above the floor top y = {:.6g} m (zones reach {:.6g} m)",
      floor_top_y, upper.empty() ? kNaN : upper.back()));
}

double floor_top(const RunMeasurements& run) {
  double top = -INFINITY;
  for (double y : run.floor_y) top = std::max(top, y);
  const double w = 2 * kPi * run.frequency[1];
  const double vamp = run.velocity_amplitude[1];
  if (w > 0) {
    // max over t of (vamp/w)(sin(w t + phi) - sin phi) = |a| - a sin phi, a = vamp/w
    const double a = vamp / w;
    top = std::max(top, run.floor_y0 + std::abs(a) - a * std::sin(run.phase[1]));
  } else if (vamp == 0) {
    top = std::max(top, run.floor_y0);
  }
  return top + 0.5 * run.bump_diameter;
}

RunMeasurements read_run_measurements(const std::string& path, std::optional<int> zone) {
  RunMeasurements run;
  run.path = path;
  io::silence_hdf5_errors();
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) fail(path, "cannot be opened");
  }
  // The seal first: a broken one is refused before HDF5 parses a byte (io::open_run_file).
  io::File file = io::open_run_file(path, &run.sealed);
  const hid_t root = file.get();

  if (H5Aexists(root, "format") <= 0)
    fail(path, fmt::format("not a sievedem run file (no attribute 'format' = \"{}\" on /)",
                           kRunFormat));
  const std::string format = io::read_string_attribute(root, "format", path);
  if (format != kRunFormat)
    fail(path, fmt::format("not a sievedem run file (attribute format = \"{}\", expected \"{}\")",
                           format, kRunFormat));

  // The scene.
  if (!io::link_exists(root, "scene", path)) fail(path, "dataset /scene is missing");
  const std::string text = io::read_string_dataset(root, "scene", path);
  const Scene scene = [&] {
    try {
      return parse_scene(text, path + ":/scene");
    } catch (const std::exception& e) {
      fail(path, fmt::format("dataset /scene is not a valid scene: {}", e.what()));
    }
  }();
  if (!scene.model.sieve) fail(path, "dataset /scene has no [sieve]: compare needs a sieving run");
  const SieveMesh& sieve = *scene.model.sieve;
  run.pitch = sieve.pitch;
  run.aperture = sieve.aperture();
  run.bump_diameter = sieve.bump_diameter;
  run.rectangular = sieve.lattice == Lattice::rectangular;
  run.cell_x = sieve.cell_x();
  run.cell_z = sieve.cell_z();
  run.area = sieve.area();
  run.floor_y0 = sieve.floor_y;
  run.velocity_amplitude = sieve.motion.velocity_amplitude;
  run.frequency = sieve.motion.frequency;
  run.phase = sieve.motion.phase;
  const int material = scene.pour ? scene.pour->material : 0;  // as the shake assigns packings
  if (material < 0 || static_cast<std::size_t>(material) >= scene.model.materials.size())
    fail(path, "dataset /scene names no material for the spheres");
  run.particle_density = scene.model.materials[material].density;
  run.sigma = scene.pour ? scene.pour->diameter : snapshot_diameter(root, path);
  run.gravity = scene_gravity(text, path);

  // The series.
  io::Group series = require_group(root, "series", path, "the run's time series");
  run.time = require_doubles(series.get(), "series", "time", path);
  run.holdup_remaining = require_doubles(series.get(), "series", "mass_holdup_remaining", path);
  run.floor_y = require_doubles(series.get(), "series", "floor_y", path);

  // The profiles.
  io::Group profiles = require_group(
      root, "profiles", path, "compare needs the y-zone profiles: run with output.zones > 0");
  run.zone_lower = require_doubles(profiles.get(), "profiles", "zone_lower", path);
  run.zone_upper = require_doubles(profiles.get(), "profiles", "zone_upper", path);
  const std::size_t n_zones = run.zone_lower.size();
  if (n_zones == 0 || run.zone_upper.size() != n_zones)
    fail(path, fmt::format("/profiles/zone_lower and zone_upper have {} and {} values", n_zones,
                           run.zone_upper.size()));
  const auto profile_time = require_doubles(profiles.get(), "profiles", "time", path);
  std::vector<hsize_t> dims_nu, dims_t, dims_u;
  const auto nu = require_doubles(profiles.get(), "profiles", "solid_fraction", path, &dims_nu);
  const auto temp = require_doubles(profiles.get(), "profiles", "granular_temperature", path, &dims_t);
  const auto uy = require_doubles(profiles.get(), "profiles", "velocity_y", path, &dims_u);
  for (const auto& [name, dims] : {std::pair<const char*, const std::vector<hsize_t>*>{"solid_fraction", &dims_nu},
                                   {"granular_temperature", &dims_t},
                                   {"velocity_y", &dims_u}})
    if (dims->size() != 2 || (*dims)[1] != n_zones)
      fail(path, fmt::format("dataset /profiles/{} is not n_outputs x {} (n_zones)", name, n_zones));

  // Rows complete in every dataset (a running run may be one row ahead in some).
  std::size_t n = std::min({run.time.size(), run.holdup_remaining.size(), run.floor_y.size(),
                            profile_time.size(), static_cast<std::size_t>(dims_nu[0]),
                            static_cast<std::size_t>(dims_t[0]), static_cast<std::size_t>(dims_u[0])});
  if (n < 2)
    fail(path, fmt::format("has {} complete output(s) in /series and /profiles; compare needs two "
                           "or more",
                           n));
  run.time.resize(n);
  run.holdup_remaining.resize(n);
  run.floor_y.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    if (std::abs(profile_time[k] - run.time[k]) > 1e-9 * std::max(1.0, std::abs(run.time[k])))
      fail(path, fmt::format("/profiles/time[{}] = {} s differs from /series/time[{}] = {} s", k,
                             profile_time[k], k, run.time[k]));
    if (k > 0 && !(run.time[k] > run.time[k - 1]))
      fail(path, fmt::format("/series/time does not increase at row {}", k));
  }

  if (zone) {
    if (*zone < 0 || static_cast<std::size_t>(*zone) >= n_zones)
      throw std::invalid_argument(fmt::format("--zone {}: {} has zones 0..{}", *zone, path,
                                              n_zones - 1));
    run.zone = *zone;
    run.zone_given = true;
  }
  run.floor_top = floor_top(run);
  if (!zone) {
    try {
      run.zone = floor_zone(run.zone_lower, run.zone_upper, run.floor_top);
    } catch (const std::runtime_error& e) {
      fail(path, e.what());
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t at = k * n_zones + static_cast<std::size_t>(run.zone);
    run.solid_fraction.push_back(nu[at]);
    run.temperature.push_back(temp[at]);
    run.velocity_y.push_back(uy[at]);
  }
  return run;
}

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

// ---- Output ---------------------------------------------------------------------------------

std::string format_comparison(const RunMeasurements& run, const Comparison& c) {
  std::string s;
  s += fmt::format("run: {}\n", run.path);
  s += fmt::format(
      "spheres: sigma = {:.6g} m, rho_p = {:.6g} kg/m^3; sieve: pitch = {:.6g} m, S2 = {:.6g} m, "
      "d = {:.6g} m, A = {:.6g} x {:.6g} = {:.6g} m^2; g = {:.6g} m/s^2\n",
      run.sigma, run.particle_density, run.pitch, run.aperture, c.mesh.d, run.cell_x, run.cell_z,
      run.area, run.gravity);
  s += fmt::format(
      "floor: vamp = ({:.4g}, {:.4g}, {:.4g}) m/s, B = diag(vamp^2/2), N.B.N = {:.6g} m^2/s^2\n",
      run.velocity_amplitude[0], run.velocity_amplitude[1], run.velocity_amplitude[2],
      c.boundary_moment_yy);
  s += fmt::format(
      "theory: r = sigma/d = {:.6g}, Delta = S2/d = {:.6g} (s = S2, d = sqrt(2) pitch - S2: thesis "
      "3.4), open factor 1 - ((1+r)/(1+Delta))^2 = {:.6g}, t*/t = {:.6g} 1/s\n",
      c.mesh.r, c.mesh.delta, c.open_factor, c.tstar_per_time);
  s += fmt::format(
      "zone {} [{:.6g}, {:.6g}] m ({}; floor top {:.6g} m)\n", run.zone,
      run.zone_lower[run.zone], run.zone_upper[run.zone],
      run.zone_given ? "--zone" : "lowest zone with its centre above the floor top", run.floor_top);
  s += fmt::format(
      "rates: measured = -rho_p sigma A dm_t/dt of mass_holdup_remaining, least-squares slope over "
      "{} interval(s); predicted = Q A from the zone's T, nu, U - u, same weights\n",
      c.window);

  s += fmt::format("{:>9} {:>8} {:>7} {:>11} {:>10} {:>8} {:>13} {:>13} {:>8}\n", "t [s]", "t* [1]",
                   "nu [1]", "T [m2/s2]", "U-u [m/s]", "phi [1]", "meas. [kg/s]", "pred. [kg/s]",
                   "ratio");
  const std::size_t rows = c.intervals.size();
  const std::size_t every = rows <= kMaxTableRows ? 1 : (rows + kMaxTableRows - 1) / kMaxTableRows;
  const double t0 = c.time.front();
  for (std::size_t i = 0; i < rows; ++i) {
    if (i % every != 0 && i + 1 != rows) continue;
    const IntervalComparison& r = c.intervals[i];
    s += fmt::format("{:9.4f} {:8.4f} {:7.4f} {:11.4e} {:10.4f} {:8.4f} {:13.5e} {:13.5e} {:8.4g}\n",
                     r.t_mid, c.tstar_per_time * (r.t_mid - t0), r.solid_fraction, r.temperature,
                     r.slip_normal, r.phi, r.measured_rate, r.predicted_rate_window, r.ratio);
  }
  if (every > 1) s += fmt::format("(every {}th interval shown; all in compare.csv)\n", every);
  s += fmt::format(
      "mean rate over t = {:.6g} .. {:.6g} s: measured {:.6e} kg/s, predicted {:.6e} kg/s\n", t0,
      c.time.back(), c.measured_mean_rate, c.predicted_mean_rate);
  s += fmt::format("overall ratio measured/predicted = {:.4g} (mean of the row ratios {:.4g})\n",
                   c.ratio, c.mean_of_ratios);
  // Equal spheres: each passage lowers m_t by (pi sigma^3/6)/(A sigma).
  const double passages =
      (c.holdup_measured.front() - c.holdup_measured.back()) * 6 * run.area / (kPi * run.sigma * run.sigma);
  if (passages >= 0.5)
    s += fmt::format("  ({:.0f} spheres of diameter sigma passed: counting error of the measured mean "
                     "~ 1/sqrt(N) = {:.0f} %)\n",
                     passages, 100 / std::sqrt(passages));
  s += fmt::format("hold-up m_t at t = {:.6g} s: measured {:.6g}, predicted {:.6g} (from {:.6g})\n",
                   c.time.back(), c.holdup_measured.back(), c.holdup_predicted.back(),
                   c.holdup_measured.front());

  s += "rate laws fitted to the measured hold-up ([t] = s, [y] = m_t, dimensionless):\n";
  for (const RateLawFit& f : c.fits) {
    if (!f.ok) {
      s += fmt::format("  {} ({}): not fitted: {}\n", f.label, f.curve, f.error);
      continue;
    }
    s += fmt::format("  {} ({}): RSS = {:.4g}, residual std = {:.4g}, {} points, {} iterations, {}\n",
                     f.label, f.curve, f.result.rss, f.result.residual_std, f.result.points,
                     f.result.iterations, f.result.convergence);
    for (const th::FitParameter& p : f.result.parameters)
      s += fmt::format("    {:<3} = {:>12.6g} +- {:<11.4g} {}\n", p.name, p.value, p.std_error,
                       p.unit);
    if (!f.note.empty()) s += fmt::format("    {}\n", f.note);
  }
  return s;
}

void write_comparison_csv(const std::string& path, const RunMeasurements& run, const Comparison& c) {
  std::string s;
  s += fmt::format("# sievedem compare: {} vs the Richman-Wang flux (thesis 1.3, 3.4)\n", run.path);
  s += fmt::format("# sigma = {} m, rho_p = {} kg/m^3, A = {} m^2, pitch = {} m, S2 = {} m, d = {} m, g = {} m/s^2\n",
                   num(run.sigma), num(run.particle_density), num(run.area), num(run.pitch),
                   num(run.aperture), num(c.mesh.d), num(run.gravity));
  s += fmt::format("# r = {}, Delta = {}, open_factor = {}, tstar_per_time = {} 1/s, N.B.N = {} m^2/s^2\n",
                   num(c.mesh.r), num(c.mesh.delta), num(c.open_factor), num(c.tstar_per_time),
                   num(c.boundary_moment_yy));
  s += fmt::format("# zone = {} [{}, {}] m, window = {} intervals\n", run.zone,
                   num(run.zone_lower[run.zone]), num(run.zone_upper[run.zone]), c.window);
  s += fmt::format("# ratio = {} (measured/predicted mean rate), mean_of_ratios = {}\n", num(c.ratio),
                   num(c.mean_of_ratios));
  s += "# interval columns of row k describe (t[k-1], t[k]]; nan in row 0\n";
  s += "time [s],tstar [1],m_t_measured [1],m_t_predicted [1],t_mid [s],solid_fraction [1],"
       "granular_temperature [m^2/s^2],velocity_y [m/s],floor_velocity_y [m/s],slip_normal [m/s],"
       "phi [1],flux_Q [kg/(m^2 s)],predicted_dmt_dt [1/s],predicted_rate [kg/s],"
       "measured_rate_interval [kg/s],measured_rate [kg/s],predicted_rate_window [kg/s],ratio [1]\n";
  const double per_holdup_flux = run.particle_density * run.sigma;
  for (std::size_t k = 0; k < c.time.size(); ++k) {
    s += fmt::format("{},{},{},{}", num(c.time[k]), num(c.tstar[k]), num(c.holdup_measured[k]),
                     num(c.holdup_predicted[k]));
    if (k == 0) {
      for (int j = 0; j < 14; ++j) s += ",nan";
    } else {
      const IntervalComparison& r = c.intervals[k - 1];
      for (double v : {r.t_mid, r.solid_fraction, r.temperature, r.velocity_y, r.floor_velocity_y,
                       r.slip_normal, r.phi, r.flux, -r.flux / per_holdup_flux, r.predicted_rate,
                       r.measured_rate_interval, r.measured_rate, r.predicted_rate_window, r.ratio})
        s += "," + num(v);
    }
    s += "\n";
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw io::IoError(fmt::format("{}: cannot be written", path));
  out << s;
  out.close();
  if (!out) throw io::IoError(fmt::format("{}: write failed", path));
}

bool plot_comparison(const std::string& csv_path, const std::string& png_path,
                     const std::string& log_path) {
  // The script sits in the source tree; find it from the working folder or the build's source.
  std::string script;
  for (const char* candidate :
       {"scripts/plot_compare.py", SIEVEDEM_SOURCE_DIR "/scripts/plot_compare.py"})
    if (std::filesystem::exists(candidate)) {
      script = candidate;
      break;
    }
  if (script.empty()) return false;
  const std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}' -o '{}' > '{}' 2>&1", script,
                                      csv_path, png_path, log_path);
  return std::system(cmd.c_str()) == 0;
}

}  // namespace sievedem
