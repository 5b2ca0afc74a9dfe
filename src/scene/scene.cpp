#include "scene/scene.hpp"

#include <fmt/format.h>
#include <toml.hpp>

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <sstream>
#include <tuple>

#include "scene/keys.hpp"
#include "scene/read_boundaries.hpp"
#include "scene/read_feed.hpp"
#include "scene/read_materials.hpp"
#include "scene/read_particles.hpp"
#include "scene/read_settings.hpp"
#include "scene/table.hpp"
#include "scene/toml_text.hpp"

namespace sievedem {

using namespace reading;

namespace {

void apply_set(toml::value& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SceneError("--set", 0, assignment, "not of the form key.path=value", "key.path=TOML value");
  const std::string path = assignment.substr(0, eq);
  check_toml_text(assignment, "--set", path);
  // One line: a line break would end the value and start another key, silently dropped.
  const auto nl = assignment.find_first_of("\r\n");
  if (nl != std::string::npos)
    throw SceneError("--set", 0, path, fmt::format("a line break at character {} of the value", nl - eq),
                     "a one-line TOML value");
  if (path.size() > kMaxKeyLength)
    throw SceneError("--set", 0, path.substr(0, 40) + "...", fmt::format("a key path of {} characters", path.size()),
                     fmt::format("at most {} characters", kMaxKeyLength));
  if (std::count(path.begin(), path.end(), '.') >= kMaxKeyParts)
    throw SceneError("--set", 0, path.substr(0, 40) + "...", "a key path of more than " + std::to_string(kMaxKeyParts) + " parts",
                     fmt::format("at most {} dotted parts", kMaxKeyParts));
  check_toml_limits("v = " + assignment.substr(eq + 1), "--set", path);
  std::istringstream in("v = " + assignment.substr(eq + 1));
  toml::value parsed;
  try {
    parsed = toml::parse(in, "--set " + path);
  } catch (const std::exception& e) {
    throw SceneError("--set", 0, path, "value is not TOML: " + assignment.substr(eq + 1),
                     "a TOML value, e.g. 0.5, \"text\" or [0.0, 1.0, 0.0]");
  }
  toml::value* node = &root;
  std::stringstream ps(path);
  std::string part, walked;
  std::vector<std::string> parts;
  while (std::getline(ps, part, '.')) parts.push_back(part);
  if (path.back() == '.') parts.push_back("");
  for (const std::string& p : parts)
    if (p.empty() || p.find_first_of(" \t\"'") != std::string::npos)
      throw SceneError("--set", 0, path, p.empty() ? "an empty part in the key path" : "a space or quote in the key path",
                       "key.path of bare names and array indices, e.g. sieve.motion.alpha or material.0.density");
  // A table the path creates carries the --set's own source, so that a refusal names the --set.
  toml::value fresh_table = toml::table{};
  if (const auto* r = region_of(parsed.as_table().at("v"))) toml::detail::change_region(fresh_table, *r);
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const std::string& p = parts[i];
    walked += (walked.empty() ? "" : ".") + p;
    const bool last = i + 1 == parts.size();
    if (node->is_array()) {
      char* end = nullptr;
      const long idx = std::strtol(p.c_str(), &end, 10);
      auto& arr = node->as_array();
      if (*end != '\0' || idx < 0 || idx >= static_cast<long>(arr.size()))
        throw SceneError("--set", 0, walked, "no such array element",
                         "an index 0.." + std::to_string(static_cast<long>(arr.size()) - 1));
      node = &arr[idx];
    } else if (node->is_table()) {
      auto& tab = node->as_table();
      if (!tab.count(p)) tab[p] = last ? toml::value() : fresh_table;
      node = &tab[p];
    } else {
      throw SceneError("--set", 0, walked, "is not a table", "a path through tables");
    }
    if (last) *node = parsed.as_table().at("v");
  }
}

}  // namespace

Scene parse_scene(const std::string& text, const std::string& name, const std::vector<std::string>& sets) {
  toml::value root = parse_toml_text(text, name);
  const toml::value as_written = sets.empty() ? toml::value() : root;
  for (const auto& s : sets) apply_set(root, s);

  Scene sc;
  sc.path = name;
  if (sets.empty()) {
    sc.text = text;
  } else {  // serialised only when --set changed it (it costs as much as the parse)
    // Every float to max_digits10 (17) significant digits, so that the text parses back to the same
    // doubles: toml11 writes at the stream's precision, 6 by default, and a restart from a run given
    // --set re-read phase = 1.5707963 as 1.5708 (not bit for bit, a different scene).
    std::ostringstream os;
    os.precision(std::numeric_limits<double>::max_digits10);
    os << root;
    // Sets that change nothing (a restart's run.duration as it was) leave the text as written.
    sc.text = root == as_written ? text : os.str();
  }
  Table top(root, "", name, &sc.key_lines);
  top.refuse_unknown(keys::top);
  Model& m = sc.model;

  read_gravity(top, m);
  const MaterialIndex materials = read_materials(top, sc);
  read_box(top, m);
  double sigma_hint = 0.01;  // σ for the thesis's motion parameters: the pour or the first particle
  if (top.has("pour") && root.as_table().at("pour").is_table() &&
      root.as_table().at("pour").as_table().count("diameter")) {
    const auto& d = root.as_table().at("pour").as_table().at("diameter");
    if (d.is_floating() && d.as_floating() > 0) sigma_hint = d.as_floating();
  }
  read_sieve(top, sc, materials, sigma_hint);
  read_walls(top, sc, materials, sigma_hint);
  read_deck(top, sc, materials);
  const std::vector<std::pair<std::string, int>> particle_at = read_particles(top, sc, materials);
  const int pour_aperture_line = read_pour(top, sc, materials);
  read_integrator(top, sc);
  read_neighbor(top, sc);
  read_run(top, sc);
  read_output(top, sc);
  read_watchdog(top, sc);
  read_feed(top, sc, materials);

  top.finish(keys::top);

  // Consistency across tables.
  if (sc.particles.size() == 0 && !sc.pour && sc.packing.empty() && !sc.feed) {
    const auto [file, line] = key_place(sc, "run.packing", "run.procedure", "run.duration");
    throw SceneError(file, line, "particle", "no particles", "[[particle]] entries, a [pour] table or run.packing");
  }
  if (sc.pour && sc.pour->polydisperse())
    for (const auto& [key, place] : sc.key_lines)
      if (key.size() > 13 && key.compare(key.size() - 13, 13, ".motion.alpha") == 0)
        // vn2 = v²/(g σ) and α scale with one σ: a size distribution has none to give them.
        throw SceneError(place.first, place.second, key, "the thesis's motion parameters with a pour size distribution",
                         "velocity_amplitude and frequency (m/s, Hz): alpha, vn2 and gamma scale with one diameter");
  const double dmax = std::max({2 * sc.particles.max_radius(), sc.pour ? sc.pour->max_diameter() : 0.0,
                                sc.feed ? sc.feed->size.max_diameter() : 0.0});
  for (int k = 0; k < 3; ++k)
    if (m.box.periodic[k] && m.box.length(k) <= 2 * dmax) {
      // The sieve's cell sets x and z; [box] the rest.
      const auto [file, line] = m.sieve && k != 1 ? key_place(sc, "sieve.apertures", "sieve.pitch")
                                                  : key_place(sc, "box.hi", "box.lo", "box.periodic");
      throw SceneError(file, line, "box", "periodic length " + std::to_string(m.box.length(k)) + " m along " +
                                           std::string(1, char('x' + k)),
                       "more than two largest diameters (" + std::to_string(2 * dmax) + " m)");
    }
  if (sc.pour && m.sieve && sc.shake && sc.pour->aperture > m.sieve->aperture())
    throw SceneError(name, pour_aperture_line, "pour.aperture",
                     fmt::format("{:g} m is wider than the shaking aperture {:g} m (sieve)", sc.pour->aperture,
                                 m.sieve->aperture()),
                     "pour.aperture <= the sieve's aperture: bumps larger while shaking than while pouring "
                     "would start the shake inside the bed");
  if (m.sieve && sc.shake) {
    const double sigma = sc.pour ? sc.pour->min_diameter() : 2 * sc.particles.min_radius();
    if (sigma > 0 && m.sieve->aperture() <= sigma)
      sc.notes.push_back(fmt::format("sieve: aperture S2 = {:g} m <= sphere diameter {:g} m: no sphere can pass "
                                     "(the thesis shakes with S2 > sigma)",
                                     m.sieve->aperture(), sigma));
  }
  build_scene(sc, [&](std::size_t i) {
    return std::make_tuple(particle_at[i].first, particle_at[i].second, "particle[" + std::to_string(i) + "].position");
  });
  return sc;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& sets) {
  return parse_scene(read_toml_file(path, "a readable TOML scene file"), path, sets);
}

}  // namespace sievedem
