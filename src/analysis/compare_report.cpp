#include "analysis/compare_report.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/constants.hpp"
#include "io/hdf5_util.hpp"
#include "io/summary_json.hpp"

namespace sievedem {

namespace {

namespace th = sievedem::theory;

constexpr std::size_t kMaxTableRows = 40;  // rows of the printed rate table; compare.csv has all

std::string num(double x) { return std::isfinite(x) ? fmt::format("{:.10g}", x) : "nan"; }

}  // namespace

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

std::string comparison_json_path(const std::string& csv_path) {
  return std::filesystem::path(csv_path).replace_extension(".json").string();
}

void write_comparison_csv(const std::string& path, const RunMeasurements& run, const Comparison& c) {
  // The parameters go to the JSON beside the table (compare.json): the CSV has one header row and no
  // comment lines, so that csv, pandas and numpy.genfromtxt(names=True) read it as it is.
  auto number = [](double v) { return io::summary_number(v); };
  io::write_summary_json(
      comparison_json_path(path),
      {{"comparison", "sievedem compare: a run vs the Richman-Wang flux (thesis 1.3, 3.4)"},
       {"run", run.path},
       {"sigma [m]", number(run.sigma)},
       {"rho_p [kg/m^3]", number(run.particle_density)},
       {"A [m^2]", number(run.area)},
       {"pitch [m]", number(run.pitch)},
       {"S2 [m]", number(run.aperture)},
       {"d [m]", number(c.mesh.d)},
       {"g [m/s^2]", number(run.gravity)},
       {"r [1]", number(c.mesh.r)},
       {"Delta [1]", number(c.mesh.delta)},
       {"open_factor [1]", number(c.open_factor)},
       {"tstar_per_time [1/s]", number(c.tstar_per_time)},
       {"N.B.N [m^2/s^2]", number(c.boundary_moment_yy)},
       {"zone", run.zone},
       {"zone_lower [m]", number(run.zone_lower[run.zone])},
       {"zone_upper [m]", number(run.zone_upper[run.zone])},
       {"window", c.window},
       {"ratio [1]", number(c.ratio)},
       {"mean_of_ratios [1]", number(c.mean_of_ratios)},
       {"rows", "the interval columns of row k describe (t[k-1], t[k]]; nan in row 0"}});
  std::string s;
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
