#include "scene/spec.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace sievedem {

double PourSettings::min_diameter() const {
  return diameters.empty() ? diameter : *std::min_element(diameters.begin(), diameters.end());
}

double PourSettings::max_diameter() const {
  return diameters.empty() ? diameter : *std::max_element(diameters.begin(), diameters.end());
}

double PourSettings::mean_volume() const {
  if (diameters.empty()) return M_PI * std::pow(diameter, 3) / 6.0;
  double v = 0;
  for (double d : diameters) v += M_PI * d * d * d / 6.0;
  return v / diameters.size();
}

std::pair<std::string, int> key_place(const Scene& sc, const std::string& a, const std::string& b,
                                      const std::string& c) {
  for (const std::string* k : {&a, &b, &c})
    if (!k->empty())
      if (auto it = sc.key_lines.find(*k); it != sc.key_lines.end()) return it->second;
  return {sc.path, 0};
}

// Bytes per output: a series row in run.h5 (13 doubles) and series.csv (~16 characters each), a depth
// profile row (8 quantities per zone), a snapshot row per sphere (id, x, v, omega, radius).
double estimate_output_bytes(const Scene& sc, std::size_t particles) {
  const double duration = sc.duration;
  if (!(duration > 0)) return 0;
  const bool fixed = sc.integrator.kind == IntegratorKind::fixed && sc.integrator.dt > 0;
  auto count = [&](double interval) {  // outputs in the run: a fixed step writes at most once a step
    if (fixed) interval = std::max(interval, sc.integrator.dt);
    return std::floor(duration / interval) + 1;
  };
  const double rows = count(sc.output.interval > 0 ? sc.output.interval : duration / 100);
  const double snapshots = sc.output.snapshot_interval > 0 ? count(sc.output.snapshot_interval) : 2;
  const double row_bytes = 13 * 8 + 13 * 16 + sc.output.zones * 8 * 8;
  return rows * row_bytes + snapshots * double(particles) * 88;
}

std::string output_size_warning(const Scene& sc, std::size_t particles) {
  const double bytes = estimate_output_bytes(sc, particles);
  if (bytes <= kLargeOutputBytes) return "";
  const bool fixed = sc.integrator.kind == IntegratorKind::fixed && sc.integrator.dt > 0;
  auto count = [&](double interval) {
    if (fixed) interval = std::max(interval, sc.integrator.dt);
    return std::floor(sc.duration / interval) + 1;
  };
  const double snapshots = sc.output.snapshot_interval > 0 ? count(sc.output.snapshot_interval) : 2;
  const double snapshot_bytes = snapshots * double(particles) * 88;
  const bool by_snapshots = snapshot_bytes >= 0.5 * bytes;
  const char* key = by_snapshots ? "output.snapshot_interval" : "output.interval";
  const double now = by_snapshots ? sc.output.snapshot_interval : sc.output.interval;
  return fmt::format("this run will write about {:.3g} GB ({:.0f} snapshots of {} spheres, {:.3g} GB; series and profiles "
                     "{:.3g} GB) over run.duration = {:g} s: raise {} (now {:g} s) to write less",
                     bytes / 1e9, snapshots, particles, snapshot_bytes / 1e9, (bytes - snapshot_bytes) / 1e9, sc.duration, key,
                     now);
}

}  // namespace sievedem
