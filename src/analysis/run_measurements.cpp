// Reading what compare needs from a run file: through io::open_run_file (the seal first) and the
// io/hdf5_util readers, every missing or malformed dataset named.
#include "analysis/run_measurements.hpp"

#include <fmt/format.h>
#include <toml.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/constants.hpp"
#include "io/hdf5_util.hpp"
#include "io/run_file.hpp"
#include "scene/scene.hpp"

namespace sievedem {

namespace {

constexpr double kDefaultGravity = 9.81;  // m/s^2, when the scene has none
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kRunFormat = io::kRunFileSeal.magic;  // the / attribute `format` of io::RunFile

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

}  // namespace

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

  if (!io::attribute_exists(root, "format", path))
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

}  // namespace sievedem
