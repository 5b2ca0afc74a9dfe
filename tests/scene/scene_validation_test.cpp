// Scene validation, table-driven: every key of scene_keys.hpp given a wrong type, an out-of-range value
// where it has a range, and each table an unknown key; plus the consistency rules across keys. Each bad
// input must be refused with a SceneError naming the file, the line, the key, the value and what is
// allowed. The command-line cases check exit code 2 and that the output folder is left as it was.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "scene/scene.hpp"
#include "scene/keys.hpp"
#include "scene_test_util.hpp"

namespace sievedem {
namespace {

using namespace scene_test;

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------------
// Base scenes: every key present (so that every key is read), as sections of key = value lines.

struct Section {
  std::string header;  // "" = top level (first)
  std::vector<std::pair<std::string, std::string>> keys;
};
using Base = std::vector<Section>;

const Section kMaterial{"[[material]]",
                        {{"name", "\"a\""},
                         {"density", "1200.0"},
                         {"stiffness", "1.55e5"},
                         {"restitution", "0.9"},
                         {"friction", "0.5"},
                         {"tangential_stiffness_ratio", "0.773"},
                         {"normal_model", "\"walton\""}}};

// Spheres in a box periodic in x and z, bounded in y, above a plane wall with a (still) motion table.
Base particles_base() {
  return {{"", {{"gravity", "[0.0, -9.81, 0.0]"}}},
          kMaterial,
          {"[[particle]]",
           {{"id", "0"},
            {"material", "\"a\""},
            {"diameter", "0.01"},
            {"position", "[0.01, 0.02, 0.01]"},
            {"velocity", "[0.0, 0.0, 0.0]"},
            {"angular_velocity", "[0.0, 0.0, 0.0]"}}},
          {"[[wall]]", {{"kind", "\"plane\""}, {"point", "[0.0, 0.0, 0.0]"}, {"normal", "[0.0, 1.0, 0.0]"}, {"material", "\"a\""}}},
          {"[wall.motion]",
           {{"velocity_amplitude", "[0.0, 0.0, 0.0]"}, {"frequency", "[0.0, 0.0, 0.0]"}, {"phase", "[0.0, 0.0, 0.0]"}}},
          {"[box]", {{"periodic", "[\"x\", \"z\"]"}, {"lo", "[0.0, 0.0, 0.0]"}, {"hi", "[0.05, 0.1, 0.05]"}}},
          {"[integrator]", {{"kind", "\"fixed\""}, {"scheme", "\"velocity_verlet\""}, {"steps_per_collision", "50"}}},
          {"[neighbor]", {{"skin", "0.001"}, {"rule", "\"safe\""}, {"search", "\"cells\""}}},
          {"[run]", {{"duration", "0.01"}, {"procedure", "\"run\""}, {"packing", "\"\""}}},
          {"[output]",
           {{"interval", "0.001"},
            {"checkpoint_interval", "0.005"},
            {"snapshot_interval", "0.005"},
            {"zones", "10"},
            {"zone_height", "0.01"},
            {"samples_per_interval", "50"},
            {"progress", "\"none\""}}},
          {"[watchdog]", {{"max_overlap", "0.1"}, {"max_energy_rise", "1.0"}}}};
}

// The same with CVODE.
Base cvode_base() {
  Base b = particles_base();
  for (auto& s : b)
    if (s.header == "[integrator]")
      s.keys = {{"kind", "\"cvode\""}, {"method", "\"adams\""}, {"rtol", "1e-6"},
                {"atol", "1e-9"},      {"max_step", "1e-5"},      {"events", "true"}};
  return b;
}

// The thesis's case in small: a pour onto a closed sieve, shaken on the open one with the thesis's
// motion parameters.
Base sieve_base() {
  return {{"", {{"gravity", "[0.0, -9.81, 0.0]"}}},
          kMaterial,
          {"[sieve]",
           {{"lattice", "\"rectangular\""},
            {"pitch", "0.01"},
            {"apertures", "4"},
            {"aperture", "0.0108"},
            {"floor_y", "0.0"},
            {"material", "\"a\""}}},
          {"[sieve.motion]", {{"alpha", "0.5"}, {"vn2", "3.0"}, {"gamma", "30.0"}, {"g", "9.81"}, {"phase", "[0.0, 0.0, 0.0]"}}},
          {"[pour]",
           {{"count", "20"},
            {"diameter", "0.01"},
            {"material", "\"a\""},
            {"seed", "1"},
            {"aperture", "0.009"},
            {"height", "0.05"},
            {"kinetic_energy_threshold", "1e-9"},
            {"max_time", "0.1"},
            {"growth_time", "0.01"}}},
          {"[integrator]", {{"steps_per_collision", "25"}}},
          {"[run]", {{"duration", "0.1"}, {"procedure", "\"pour_and_shake\""}}}};
}

// An inclined deck fed continuously ([deck], [feed]; no top-level gravity: the deck tilts it).
Base deck_base() {
  return {{"", {}},
          kMaterial,
          {"[sieve]",
           {{"lattice", "\"rectangular\""},
            {"pitch", "0.01"},
            {"apertures", "3"},
            {"aperture", "0.0108"},
            {"floor_y", "0.0"},
            {"material", "\"a\""}}},
          {"[sieve.motion]",
           {{"velocity_amplitude", "[0.2, 0.3836, 0.0]"}, {"frequency", "[122.1, 122.1, 0.0]"}, {"phase", "[0.0, 0.0, 0.0]"}}},
          {"[deck]", {{"inclination", "10.0"}, {"g", "9.81"}, {"apertures_along", "8"}}},
          {"[feed]",
           {{"rate", "0.02"},
            {"length", "0.03"},
            {"heights", "[0.01, 0.05]"},
            {"velocity", "[0.0, 0.0, 0.0]"},
            {"seed", "1"},
            {"window_start", "0.05"},
            {"diameter", "0.006"},
            {"material", "\"a\""}}},
          {"[integrator]", {{"kind", "\"fixed\""}, {"steps_per_collision", "25"}}},
          {"[run]", {{"duration", "0.1"}}}};
}

Base base_named(const std::string& name) {
  if (name == "particles") return particles_base();
  if (name == "cvode") return cvode_base();
  if (name == "deck") return deck_base();
  return sieve_base();
}

struct Rendered {
  std::string text;
  std::map<std::pair<std::string, std::string>, int> line;  // (header, key) → line number
};

Rendered render(const Base& b) {
  Rendered r;
  int n = 0;
  for (const auto& s : b) {
    if (!s.header.empty()) {
      r.text += "\n" + s.header + "\n";
      n += 2;
    }
    for (const auto& [k, v] : s.keys) {
      r.text += k + " = " + v + "\n";
      r.line[{s.header, k}] = ++n;
    }
  }
  return r;
}

// Sets (or, with value nullptr, removes) key in the section with this header; adds the key, or the
// section, when absent.
void edit(Base& b, const std::string& header, const std::string& key, const char* value) {
  for (auto& s : b)
    if (s.header == header) {
      auto it = std::find_if(s.keys.begin(), s.keys.end(), [&](const auto& kv) { return kv.first == key; });
      if (!value) {
        if (it != s.keys.end()) s.keys.erase(it);
      } else if (it != s.keys.end()) {
        it->second = value;
      } else {
        s.keys.emplace_back(key, value);
      }
      return;
    }
  if (value) b.push_back({header, {{key, value}}});
}
// Removes a section and its sub-tables ([[wall]] takes [wall.motion] with it).
void drop_section(Base& b, const std::string& header) {
  auto name = [](const std::string& h) { return h.substr(h.find_first_not_of('['), h.find(']') - h.find_first_not_of('[')); };
  const std::string n = name(header);
  b.erase(std::remove_if(b.begin(), b.end(),
                         [&](const Section& s) { return !s.header.empty() && (name(s.header) == n || name(s.header).rfind(n + ".", 0) == 0); }),
          b.end());
}

// ---------------------------------------------------------------------------------------------------
// The table of bad inputs.

enum class Kind { type, range, unknown, consistency };

struct Edit {
  const char* header;
  const char* key;
  const char* value;  // nullptr: remove
};

struct Case {
  const char* base;     // particles | cvode | sieve
  const char* table;    // which keys:: list the key belongs to (for the coverage check)
  Kind kind;
  const char* header;   // section of the bad key ("" = top level)
  const char* key;
  const char* value;    // TOML text
  const char* expect_key;  // the key as the message names it
  const char* expect;      // a fragment of the message (the value, or the reason)
  std::vector<Edit> also = {};  // further edits (removals, a second key) the case needs
  const char* drop = nullptr;   // a section removed first (a table given as a plain value)
  int line = -1;                // -1: the bad key's line; 0: not checked (a cross-key rule)
};

const char* kNotNumber = "is not a number";
const char* kNotString = "is not a string";
const char* kNotInteger = "is not an integer";
const char* kVec = "array of 3 numbers";

const std::vector<Case>& cases() {
  static const std::vector<Case> c = {
      // top level
      {"particles", "top", Kind::type, "", "gravity", "\"down\"", "gravity", kVec},
      {"particles", "top", Kind::type, "", "gravity", "[0.0, -9.81]", "gravity", kVec},
      {"particles", "top", Kind::range, "", "gravity", "[0.0, -2000.0, 0.0]", "gravity", "-2000"},
      {"particles", "top", Kind::type, "", "material", "5", "material", "array of tables ([[material]])", {}, "[[material]]"},
      {"particles", "top", Kind::type, "", "particle", "\"one\"", "particle", "array of tables ([[particle]])", {}, "[[particle]]"},
      {"particles", "top", Kind::type, "", "wall", "1", "wall", "array of tables ([[wall]])", {}, "[[wall]]"},
      {"particles", "top", Kind::type, "", "box", "1", "box", "is not a table", {}, "[box]"},
      {"particles", "top", Kind::type, "", "integrator", "\"fixed\"", "integrator", "is not a table", {}, "[integrator]"},
      {"particles", "top", Kind::type, "", "run", "1.0", "run", "is not a table", {}, "[run]"},
      {"particles", "top", Kind::type, "", "neighbor", "[1, 2]", "neighbor", "is not a table", {}, "[neighbor]"},
      {"sieve", "top", Kind::type, "", "sieve", "1", "sieve", "is not a table", {}, "[sieve]"},
      {"sieve", "top", Kind::type, "", "pour", "1", "pour", "is not a table", {}, "[pour]"},
      {"particles", "top", Kind::type, "", "output", "true", "output", "is not a table", {}, "[output]"},
      {"particles", "top", Kind::type, "", "watchdog", "true", "watchdog", "is not a table", {}, "[watchdog]"},
      {"particles", "top", Kind::unknown, "", "gravty", "[0.0, 0.0, 0.0]", "gravty", "did you mean 'gravity'"},
      {"particles", "top", Kind::unknown, "", "partcle", "1", "partcle", "did you mean 'particle'"},

      // [[material]]
      {"particles", "material", Kind::type, "[[material]]", "name", "5", "material[0].name", kNotString},
      {"particles", "material", Kind::range, "[[material]]", "name", "\"\"", "material[0].name", "non-empty"},
      {"particles", "material", Kind::type, "[[material]]", "density", "\"heavy\"", "material[0].density", kNotNumber},
      {"particles", "material", Kind::range, "[[material]]", "density", "0.5", "material[0].density", "1 <= value <= 100000 (kg/m^3)"},
      {"particles", "material", Kind::range, "[[material]]", "density", "nan", "material[0].density", "nan"},
      {"particles", "material", Kind::type, "[[material]]", "stiffness", "[1.0]", "material[0].stiffness", kNotNumber},
      {"particles", "material", Kind::range, "[[material]]", "stiffness", "0.0", "material[0].stiffness", "(N/m)"},
      {"particles", "material", Kind::range, "[[material]]", "stiffness", "inf", "material[0].stiffness", "inf"},
      {"particles", "material", Kind::type, "[[material]]", "restitution", "true", "material[0].restitution", kNotNumber},
      {"particles", "material", Kind::range, "[[material]]", "restitution", "1.5", "material[0].restitution", "0 < value <= 1"},
      {"particles", "material", Kind::range, "[[material]]", "restitution", "0.0", "material[0].restitution", "0 < value <= 1"},
      {"particles", "material", Kind::type, "[[material]]", "friction", "\"rough\"", "material[0].friction", kNotNumber},
      {"particles", "material", Kind::range, "[[material]]", "friction", "-0.1", "material[0].friction", "0 <= value <= 10"},
      {"particles", "material", Kind::type, "[[material]]", "tangential_stiffness_ratio", "\"x\"", "material[0].tangential_stiffness_ratio", kNotNumber},
      {"particles", "material", Kind::range, "[[material]]", "tangential_stiffness_ratio", "-1.0", "material[0].tangential_stiffness_ratio", "0 <= value <= 10"},
      {"particles", "material", Kind::type, "[[material]]", "normal_model", "1", "material[0].normal_model", kNotString},
      {"particles", "material", Kind::range, "[[material]]", "normal_model", "\"hertzian\"", "material[0].normal_model", "\"walton\""},
      // the peers' laws (normal_model hooke / hertz; tangential_model history / mindlin)
      {"particles", "material", Kind::type, "[[material]]", "tangential_model", "1", "material[0].tangential_model", kNotString},
      {"particles", "material", Kind::range, "[[material]]", "tangential_model", "\"coulomb\"", "material[0].tangential_model", "\"walton_braun\""},
      {"particles", "material", Kind::consistency, "[[material]]", "tangential_model", "\"mindlin\"", "material[0].tangential_model", "normal_model = \"hertz\""},
      {"particles", "material", Kind::type, "[[material]]", "gamma_n", "\"x\"", "material[0].gamma_n", kNotNumber, {{"[[material]]", "normal_model", "\"hooke\""}, {"[[material]]", "restitution", nullptr}}},
      {"particles", "material", Kind::range, "[[material]]", "gamma_n", "-1.0", "material[0].gamma_n", "0 <= value", {{"[[material]]", "normal_model", "\"hooke\""}, {"[[material]]", "restitution", nullptr}}},
      {"particles", "material", Kind::consistency, "[[material]]", "gamma_n", "10.0", "material[0].gamma_n", "given with normal_model = \"walton\""},
      {"particles", "material", Kind::consistency, "[[material]]", "restitution", "0.9", "material[0].restitution", "gamma_n", {{"[[material]]", "normal_model", "\"hooke\""}}},
      {"particles", "material", Kind::type, "[[material]]", "gamma_t", "\"x\"", "material[0].gamma_t", kNotNumber, {{"[[material]]", "normal_model", "\"hooke\""}, {"[[material]]", "restitution", nullptr}}},
      {"particles", "material", Kind::range, "[[material]]", "gamma_t", "-1.0", "material[0].gamma_t", "0 <= value", {{"[[material]]", "normal_model", "\"hooke\""}, {"[[material]]", "restitution", nullptr}}},
      {"particles", "material", Kind::type, "[[material]]", "dampflag", "\"x\"", "material[0].dampflag", kNotInteger, {{"[[material]]", "normal_model", "\"hooke\""}, {"[[material]]", "restitution", nullptr}}},
      {"particles", "material", Kind::range, "[[material]]", "dampflag", "2", "material[0].dampflag", "0 <= value <= 1", {{"[[material]]", "normal_model", "\"hooke\""}, {"[[material]]", "restitution", nullptr}}},
      {"particles", "material", Kind::type, "[[material]]", "youngs_modulus", "\"x\"", "material[0].youngs_modulus", kNotNumber, {{"[[material]]", "normal_model", "\"hertz\""}, {"[[material]]", "stiffness", nullptr}, {"[[material]]", "tangential_stiffness_ratio", nullptr}, {"[[material]]", "youngs_modulus", "4.8e10"}, {"[[material]]", "poisson_ratio", "0.2"}}},
      {"particles", "material", Kind::range, "[[material]]", "youngs_modulus", "0.0", "material[0].youngs_modulus", "1 <= value", {{"[[material]]", "normal_model", "\"hertz\""}, {"[[material]]", "stiffness", nullptr}, {"[[material]]", "tangential_stiffness_ratio", nullptr}, {"[[material]]", "youngs_modulus", "4.8e10"}, {"[[material]]", "poisson_ratio", "0.2"}}},
      {"particles", "material", Kind::type, "[[material]]", "poisson_ratio", "\"x\"", "material[0].poisson_ratio", kNotNumber, {{"[[material]]", "normal_model", "\"hertz\""}, {"[[material]]", "stiffness", nullptr}, {"[[material]]", "tangential_stiffness_ratio", nullptr}, {"[[material]]", "youngs_modulus", "4.8e10"}, {"[[material]]", "poisson_ratio", "0.2"}}},
      {"particles", "material", Kind::range, "[[material]]", "poisson_ratio", "0.5", "material[0].poisson_ratio", "value < 0.5", {{"[[material]]", "normal_model", "\"hertz\""}, {"[[material]]", "stiffness", nullptr}, {"[[material]]", "tangential_stiffness_ratio", nullptr}, {"[[material]]", "youngs_modulus", "4.8e10"}, {"[[material]]", "poisson_ratio", "0.2"}}},
      {"particles", "material", Kind::type, "[[material]]", "tangential_damping_ratio", "\"x\"", "material[0].tangential_damping_ratio", kNotNumber, {{"[[material]]", "normal_model", "\"hertz\""}, {"[[material]]", "stiffness", nullptr}, {"[[material]]", "tangential_stiffness_ratio", nullptr}, {"[[material]]", "youngs_modulus", "4.8e10"}, {"[[material]]", "poisson_ratio", "0.2"}}},
      {"particles", "material", Kind::range, "[[material]]", "tangential_damping_ratio", "-1.0", "material[0].tangential_damping_ratio", "0 <= value", {{"[[material]]", "normal_model", "\"hertz\""}, {"[[material]]", "stiffness", nullptr}, {"[[material]]", "tangential_stiffness_ratio", nullptr}, {"[[material]]", "youngs_modulus", "4.8e10"}, {"[[material]]", "poisson_ratio", "0.2"}}},
      {"particles", "material", Kind::type, "[[material]]", "limit_damping", "1", "material[0].limit_damping", "is not a boolean", {{"[[material]]", "normal_model", "\"hooke\""}, {"[[material]]", "restitution", nullptr}}},
      {"particles", "material", Kind::consistency, "[[material]]", "limit_damping", "true", "material[0].limit_damping", "hooke or hertz"},
      {"particles", "material", Kind::unknown, "[[material]]", "densty", "1200.0", "material[0].densty", "did you mean 'density'", {{"[[material]]", "density", nullptr}}},

      // [[particle]]
      {"particles", "particle", Kind::type, "[[particle]]", "id", "1.5", "particle[0].id", kNotInteger},
      {"particles", "particle", Kind::range, "[[particle]]", "id", "-1", "particle[0].id", "integer 0 <= value <= 2147483647"},
      {"particles", "particle", Kind::type, "[[particle]]", "material", "1", "particle[0].material", kNotString},
      {"particles", "particle", Kind::range, "[[particle]]", "material", "\"steel\"", "particle[0].material", "is not a [[material]] name"},
      {"particles", "particle", Kind::type, "[[particle]]", "diameter", "\"big\"", "particle[0].diameter", kNotNumber},
      {"particles", "particle", Kind::range, "[[particle]]", "diameter", "0.0", "particle[0].diameter", "1e-09 < value <= 100 (m)"},
      // Beyond a double: shown as written (was 1.79769e+308), refused as out of range (was 0 / accepted).
      {"particles", "particle", Kind::range, "[[particle]]", "diameter", "1e400", "particle[0].diameter", "1e400 is out of the range of a double"},
      {"particles", "particle", Kind::range, "[[particle]]", "diameter", "1e-400", "particle[0].diameter", "1e-400 is out of the range of a double"},
      {"particles", "particle", Kind::type, "[[particle]]", "position", "\"here\"", "particle[0].position", kVec},
      {"particles", "particle", Kind::type, "[[particle]]", "position", "[0.01, \"y\", 0.01]", "particle[0].position", kVec},
      {"particles", "particle", Kind::range, "[[particle]]", "position", "[0.01, 2e6, 0.01]", "particle[0].position", "2e+06"},
      {"particles", "particle", Kind::type, "[[particle]]", "velocity", "{ x = 1.0 }", "particle[0].velocity", kVec},
      {"particles", "particle", Kind::range, "[[particle]]", "velocity", "[2e4, 0.0, 0.0]", "particle[0].velocity", "-10000 <= value <= 10000 (m/s)"},
      {"particles", "particle", Kind::type, "[[particle]]", "angular_velocity", "0.0", "particle[0].angular_velocity", kVec},
      {"particles", "particle", Kind::range, "[[particle]]", "angular_velocity", "[0.0, 0.0, 1e8]", "particle[0].angular_velocity", "(rad/s)"},
      {"particles", "particle", Kind::unknown, "[[particle]]", "positon", "[0.01, 0.02, 0.01]", "particle[0].positon", "did you mean 'position'", {{"[[particle]]", "position", nullptr}}},

      // [[wall]] and its motion
      {"particles", "wall", Kind::type, "[[wall]]", "kind", "1", "wall[0].kind", kNotString},
      {"particles", "wall", Kind::range, "[[wall]]", "kind", "\"sphere\"", "wall[0].kind", "\"plane\""},
      {"particles", "wall", Kind::type, "[[wall]]", "point", "[0.0, 0.0]", "wall[0].point", kVec},
      {"particles", "wall", Kind::range, "[[wall]]", "point", "[0.0, -2e6, 0.0]", "wall[0].point", "(m)"},
      {"particles", "wall", Kind::type, "[[wall]]", "normal", "\"up\"", "wall[0].normal", kVec},
      {"particles", "wall", Kind::range, "[[wall]]", "normal", "[0.0, 0.0, 0.0]", "wall[0].normal", "zero vector"},
      {"particles", "wall", Kind::type, "[[wall]]", "material", "2", "wall[0].material", kNotString},
      {"particles", "wall", Kind::range, "[[wall]]", "material", "\"none\"", "wall[0].material", "is not a [[material]] name"},
      {"particles", "wall", Kind::type, "[[wall]]", "motion", "5", "wall[0].motion", "is not a table", {}, "[wall.motion]"},
      {"particles", "wall", Kind::unknown, "[[wall]]", "normale", "[0.0, 1.0, 0.0]", "wall[0].normale", "did you mean 'normal'", {{"[[wall]]", "normal", nullptr}}},
      {"particles", "motion", Kind::type, "[wall.motion]", "velocity_amplitude", "1.0", "wall[0].motion.velocity_amplitude", kVec},
      {"particles", "motion", Kind::range, "[wall.motion]", "velocity_amplitude", "[0.0, 200.0, 0.0]", "wall[0].motion.velocity_amplitude", "-100 <= value <= 100 (m/s)"},
      {"particles", "motion", Kind::type, "[wall.motion]", "frequency", "\"50 Hz\"", "wall[0].motion.frequency", kVec},
      {"particles", "motion", Kind::range, "[wall.motion]", "frequency", "[-1.0, 0.0, 0.0]", "wall[0].motion.frequency", "0 <= value <= 1e+06 (Hz)"},
      {"particles", "motion", Kind::type, "[wall.motion]", "phase", "[true, 0.0, 0.0]", "wall[0].motion.phase", kVec},
      {"particles", "motion", Kind::range, "[wall.motion]", "phase", "[0.0, 0.0, 7.0]", "wall[0].motion.phase", "(rad)"},
      {"particles", "motion", Kind::unknown, "[wall.motion]", "frequence", "[0.0, 0.0, 0.0]", "wall[0].motion.frequence", "did you mean 'frequency'"},
      {"particles", "motion", Kind::consistency, "[wall.motion]", "g", "9.81", "wall[0].motion.g", "only with the thesis's alpha, vn2, gamma"},
      // A moving boundary the fixed step does not resolve (n = 50, dt = 2.7e-6 s): 1 MHz was accepted.
      {"particles", "motion", Kind::consistency, "[wall.motion]", "frequency", "[0.0, 1e6, 0.0]", "wall[0].motion.frequency", "steps per period", {{"[wall.motion]", "velocity_amplitude", "[0.0, 0.1, 0.0]"}}},
      {"particles", "motion", Kind::consistency, "[wall.motion]", "frequency", "[0.0, 5000.0, 0.0]", "wall[0].motion.frequency", "frequency <= ", {{"[wall.motion]", "velocity_amplitude", "[0.0, 0.1, 0.0]"}}},
      {"particles", "motion", Kind::consistency, "[wall.motion]", "velocity_amplitude", "[0.0, 100.0, 0.0]", "wall[0].motion.velocity_amplitude", "of the smallest sphere's diameter per step", {{"[wall.motion]", "frequency", "[0.0, 10.0, 0.0]"}}},
      {"particles", "motion", Kind::range, "[wall.motion]", "velocity_amplitude", "[0.0, 1e400, 0.0]", "wall[0].motion.velocity_amplitude", "1e400 is out of the range of a double"},

      // [sieve.motion] in the thesis's parameters
      {"sieve", "motion_thesis", Kind::type, "[sieve.motion]", "alpha", "\"half\"", "sieve.motion.alpha", kNotNumber},
      {"sieve", "motion_thesis", Kind::range, "[sieve.motion]", "alpha", "0.0", "sieve.motion.alpha", "0 < value"},
      {"sieve", "motion_thesis", Kind::type, "[sieve.motion]", "vn2", "[3.0]", "sieve.motion.vn2", kNotNumber},
      {"sieve", "motion_thesis", Kind::range, "[sieve.motion]", "vn2", "3.5", "sieve.motion.vn2", "0 <= value <= 3"},
      {"sieve", "motion_thesis", Kind::type, "[sieve.motion]", "gamma", "false", "sieve.motion.gamma", kNotNumber},
      {"sieve", "motion_thesis", Kind::range, "[sieve.motion]", "gamma", "-1.0", "sieve.motion.gamma", "0 < value"},
      // The runaway floor: alpha = 1e6 ran to 7.7e5 m/s and 7.7 km above the bed, "all passed";
      // Gamma = 1e9 was accepted.
      {"sieve", "motion_thesis", Kind::range, "[sieve.motion]", "alpha", "1e6", "sieve.motion.alpha", "0 < value <= 100 (1)"},
      {"sieve", "motion_thesis", Kind::range, "[sieve.motion]", "gamma", "1e9", "sieve.motion.gamma", "0 < value <= 1000 (1)"},
      {"sieve", "motion_thesis", Kind::consistency, "[sieve.motion]", "alpha", "90.0", "sieve.motion.alpha", "moves the mesh"},
      {"sieve", "motion_thesis", Kind::consistency, "[sieve.motion]", "alpha", "50.0", "sieve.motion.alpha", "% of the bump diameter", {{"[sieve.motion]", "gamma", "1.0"}}},
      {"sieve", "motion_thesis", Kind::consistency, "[sieve.motion]", "gamma", "500.0", "sieve.motion.gamma", "steps per period"},
      {"sieve", "motion_thesis", Kind::type, "[sieve.motion]", "g", "\"earth\"", "sieve.motion.g", kNotNumber},
      {"sieve", "motion_thesis", Kind::range, "[sieve.motion]", "g", "0.0", "sieve.motion.g", "(m/s^2)"},
      {"sieve", "motion_thesis", Kind::type, "[sieve.motion]", "phase", "0.5", "sieve.motion.phase", kVec},
      {"sieve", "motion_thesis", Kind::range, "[sieve.motion]", "phase", "[0.0, 7.0, 0.0]", "sieve.motion.phase", "(rad)"},
      {"sieve", "motion_thesis", Kind::unknown, "[sieve.motion]", "gama", "30.0", "sieve.motion.gama", "did you mean 'gamma'", {{"[sieve.motion]", "gamma", nullptr}}},

      // [box]
      {"particles", "box", Kind::type, "[box]", "periodic", "\"x\"", "box.periodic", "array of axis names"},
      {"particles", "box", Kind::range, "[box]", "periodic", "[\"x\", \"w\"]", "box.periodic", "array of axis names"},
      {"particles", "box", Kind::type, "[box]", "lo", "0.0", "box.lo", kVec},
      {"particles", "box", Kind::range, "[box]", "lo", "[-2e6, 0.0, 0.0]", "box.lo", "-1e+06 <= value <= 1e+06 (m)"},
      {"particles", "box", Kind::type, "[box]", "hi", "[\"a\", \"b\", \"c\"]", "box.hi", kVec},
      {"particles", "box", Kind::range, "[box]", "hi", "[0.05, 2e6, 0.05]", "box.hi", "(m)"},
      {"particles", "box", Kind::consistency, "[box]", "hi", "[-0.01, 0.1, 0.05]", "box.hi", "hi <= lo on periodic axis x"},
      {"particles", "box", Kind::consistency, "[box]", "hi", "[0.05, -0.1, 0.05]", "box.hi", "hi < lo on axis y"},
      {"particles", "box", Kind::consistency, "[box]", "hi", "[0.015, 0.1, 0.05]", "box", "more than two largest diameters"},
      {"particles", "box", Kind::unknown, "[box]", "periodc", "[\"x\"]", "box.periodc", "did you mean 'periodic'", {{"[box]", "periodic", nullptr}}},

      // [integrator], fixed step
      {"particles", "integrator_fixed", Kind::type, "[integrator]", "kind", "1", "integrator.kind", kNotString},
      {"particles", "integrator_fixed", Kind::range, "[integrator]", "kind", "\"rk4\"", "integrator.kind", "\"fixed\" | \"cvode\""},
      {"particles", "integrator_fixed", Kind::type, "[integrator]", "scheme", "1", "integrator.scheme", kNotString},
      {"particles", "integrator_fixed", Kind::range, "[integrator]", "scheme", "\"euler\"", "integrator.scheme", "\"symplectic_euler\" | \"velocity_verlet\""},
      {"particles", "integrator_fixed", Kind::type, "[integrator]", "steps_per_collision", "\"many\"", "integrator.steps_per_collision", kNotNumber},
      {"particles", "integrator_fixed", Kind::range, "[integrator]", "steps_per_collision", "0.5", "integrator.steps_per_collision", "1 <= value <= 1e+08"},
      {"particles", "integrator_fixed", Kind::consistency, "[integrator]", "steps_per_collision", "1.5", "integrator.steps_per_collision", "stability bound"},
      // Accuracy (issue 14 item 3): e = 1 at n = 2 ran to e = 1.216 (energy +48 %); the bound
      // (ω1dt)²/4·(1 + 1/e²) with ω1dt = π/2 predicts π²/8 = 123 % and allows n ≥ π/√0.2 = 7.025
      // (friction 0: the K0 spring's own stability bound would refuse n = 2 first).
      {"particles", "integrator_fixed", Kind::consistency, "[integrator]", "steps_per_collision", "2", "integrator.steps_per_collision", "predicted restitution error 123 %", {{"[[material]]", "restitution", "1.0"}, {"[[material]]", "friction", "0.0"}}},
      {"particles", "integrator_fixed", Kind::consistency, "[integrator]", "steps_per_collision", "2", "integrator.steps_per_collision", "n >= 7.025 steps", {{"[[material]]", "restitution", "1.0"}, {"[[material]]", "friction", "0.0"}}},
      // e = 0.9, dt = 4.4e-5 s: n = 3.05 sphere-sphere steps, 53 % predicted; stable (n > 2.45).
      {"particles", "integrator_fixed", Kind::consistency, "[integrator]", "dt", "4.4e-05", "integrator.dt", "sphere-sphere contact (e = 0.9", {{"[integrator]", "steps_per_collision", nullptr}}},
      // Every dt in {:g}: a stiff material's step used to read "dt = 0.000000 s".
      {"particles", "integrator_fixed", Kind::consistency, "[integrator]", "dt", "1e-06", "integrator.dt", "dt = 1e-06 s (n = ", {{"[integrator]", "steps_per_collision", nullptr}, {"[[material]]", "stiffness", "1e12"}}},
      {"particles", "integrator_fixed", Kind::type, "[integrator]", "dt", "\"small\"", "integrator.dt", kNotNumber, {{"[integrator]", "steps_per_collision", nullptr}}},
      {"particles", "integrator_fixed", Kind::range, "[integrator]", "dt", "0.0", "integrator.dt", "0 < value <= 1 (s)", {{"[integrator]", "steps_per_collision", nullptr}}},
      {"particles", "integrator_fixed", Kind::range, "[integrator]", "dt", "2.0", "integrator.dt", "0 < value <= 1 (s)", {{"[integrator]", "steps_per_collision", nullptr}}},
      {"particles", "integrator_fixed", Kind::consistency, "[integrator]", "dt", "1e-3", "integrator.dt", "stability bound", {{"[integrator]", "steps_per_collision", nullptr}}},
      {"particles", "integrator_fixed", Kind::consistency, "[integrator]", "dt", "1e-6", "integrator.dt", "not both"},
      {"particles", "integrator_fixed", Kind::unknown, "[integrator]", "step_per_collision", "50", "integrator.step_per_collision", "did you mean 'steps_per_collision'", {{"[integrator]", "steps_per_collision", nullptr}}},
      {"particles", "integrator_fixed", Kind::unknown, "[integrator]", "rtol", "1e-6", "integrator.rtol", "unknown key"},

      // [integrator], CVODE
      {"cvode", "integrator_cvode", Kind::type, "[integrator]", "kind", "[\"cvode\"]", "integrator.kind", kNotString},
      {"cvode", "integrator_cvode", Kind::range, "[integrator]", "kind", "\"cvodes\"", "integrator.kind", "\"fixed\" | \"cvode\""},
      {"cvode", "integrator_cvode", Kind::type, "[integrator]", "method", "2", "integrator.method", kNotString},
      {"cvode", "integrator_cvode", Kind::range, "[integrator]", "method", "\"rk\"", "integrator.method", "\"adams\" | \"bdf\" | \"erk\""},
      // method = "erk" (ARKODE): the same tolerance bounds (scene/read_settings.cpp says why), and a
      // tighter loosest rtol (kErkMaxRtol: at 7e-3 and 1e-2 an oblique pair gained energy, exit 0).
      {"cvode", "integrator_cvode", Kind::range, "[integrator]", "rtol", "0.005", "integrator.rtol", "rtol <= 0.001 with method = \"erk\"", {{"[integrator]", "method", "\"erk\""}}},
      {"cvode", "integrator_cvode", Kind::range, "[integrator]", "rtol", "0.1", "integrator.rtol", "resolves no contact", {{"[integrator]", "method", "\"erk\""}}},
      {"cvode", "integrator_cvode", Kind::range, "[integrator]", "rtol", "1e-14", "integrator.rtol", "CVODE cannot deliver it", {{"[integrator]", "method", "\"erk\""}}},
      {"cvode", "integrator_cvode", Kind::range, "[integrator]", "atol", "1e-15", "integrator.atol", "2.22045e-14 <= value <= 1", {{"[integrator]", "method", "\"erk\""}}},
      {"cvode", "integrator_cvode", Kind::type, "[integrator]", "rtol", "\"tight\"", "integrator.rtol", kNotNumber},
      {"cvode", "integrator_cvode", Kind::range, "[integrator]", "rtol", "0.5", "integrator.rtol", "2.22045e-14 <= value <= 0.01"},
      // 0.1 was accepted and gained 1-14 % energy on oblique pairs (verification/extremes): refused.
      {"cvode", "integrator_cvode", Kind::range, "[integrator]", "rtol", "0.1", "integrator.rtol", "resolves no contact"},
      // Issue 14 item 3: 1e-14 failed in CVODE at t = 0 (CV_TOO_MUCH_ACC); the floor is 100·DBL_EPSILON.
      {"cvode", "integrator_cvode", Kind::range, "[integrator]", "rtol", "1e-14", "integrator.rtol", "CVODE cannot deliver it"},
      {"cvode", "integrator_cvode", Kind::range, "[integrator]", "atol", "1e-15", "integrator.atol", "2.22045e-14 <= value <= 1"},
      {"cvode", "integrator_cvode", Kind::type, "[integrator]", "atol", "{}", "integrator.atol", kNotNumber},
      {"cvode", "integrator_cvode", Kind::range, "[integrator]", "atol", "0.0", "integrator.atol", "2.22045e-14 <= value <= 1"},
      {"cvode", "integrator_cvode", Kind::type, "[integrator]", "max_step", "\"1 ms\"", "integrator.max_step", kNotNumber},
      {"cvode", "integrator_cvode", Kind::range, "[integrator]", "max_step", "-1.0", "integrator.max_step", "0 <= value (s)"},
      {"cvode", "integrator_cvode", Kind::type, "[integrator]", "events", "\"yes\"", "integrator.events", "is not a boolean"},
      {"cvode", "integrator_cvode", Kind::unknown, "[integrator]", "rtoll", "1e-6", "integrator.rtoll", "did you mean 'rtol'"},
      {"cvode", "integrator_cvode", Kind::unknown, "[integrator]", "steps_per_collision", "50", "integrator.steps_per_collision", "unknown key"},

      // [neighbor]
      {"particles", "neighbor", Kind::type, "[neighbor]", "skin", "\"thin\"", "neighbor.skin", kNotNumber},
      {"particles", "neighbor", Kind::range, "[neighbor]", "skin", "0.0", "neighbor.skin", "0 < value <= 100 (m)"},
      {"particles", "neighbor", Kind::type, "[neighbor]", "rule", "1", "neighbor.rule", kNotString},
      {"particles", "neighbor", Kind::range, "[neighbor]", "rule", "\"lazy\"", "neighbor.rule", "\"safe\" | \"thesis\""},
      {"particles", "neighbor", Kind::type, "[neighbor]", "search", "false", "neighbor.search", kNotString},
      {"particles", "neighbor", Kind::range, "[neighbor]", "search", "\"octree\"", "neighbor.search", "\"cells\" | \"all_pairs\""},
      {"particles", "neighbor", Kind::unknown, "[neighbor]", "skn", "0.001", "neighbor.skn", "did you mean 'skin'"},
      {"particles", "neighbor", Kind::type, "[neighbor]", "sort_every", "10.5", "neighbor.sort_every", kNotInteger},
      {"particles", "neighbor", Kind::range, "[neighbor]", "sort_every", "-1", "neighbor.sort_every", "integer 0 <= value <= 1000000000"},
      {"cvode", "neighbor", Kind::consistency, "[neighbor]", "sort_every", "100", "neighbor.sort_every", "integrator.kind = \"cvode\""},

      // [run]
      {"particles", "run", Kind::type, "[run]", "duration", "\"1 s\"", "run.duration", kNotNumber},
      {"particles", "run", Kind::range, "[run]", "duration", "-1.0", "run.duration", "0 <= value <= 1e+07 (s)"},
      {"particles", "run", Kind::consistency, "[run]", "duration", "0.0", "run.duration", "duration > 0"},
      {"particles", "run", Kind::type, "[run]", "procedure", "1", "run.procedure", kNotString},
      {"particles", "run", Kind::range, "[run]", "procedure", "\"sieve\"", "run.procedure", "\"run\" | \"pour\" | \"shake\" | \"pour_and_shake\""},
      {"particles", "run", Kind::consistency, "[run]", "procedure", "\"pour\"", "run.procedure", "without a [pour] table"},
      {"particles", "run", Kind::type, "[run]", "packing", "5", "run.packing", kNotString},
      {"particles", "run", Kind::unknown, "[run]", "duraton", "0.01", "run.duraton", "did you mean 'duration'", {{"[run]", "duration", nullptr}}},

      // [sieve]
      {"sieve", "sieve", Kind::type, "[sieve]", "lattice", "4", "sieve.lattice", kNotString},
      {"sieve", "sieve", Kind::range, "[sieve]", "lattice", "\"hexagonal\"", "sieve.lattice", "\"rectangular\" | \"triangular\""},
      {"sieve", "sieve", Kind::consistency, "[sieve]", "apertures", "3", "sieve.apertures", "even count", {{"[sieve]", "lattice", "\"triangular\""}}},
      {"sieve", "sieve", Kind::type, "[sieve]", "pitch", "\"1 cm\"", "sieve.pitch", kNotNumber},
      {"sieve", "sieve", Kind::range, "[sieve]", "pitch", "0.0", "sieve.pitch", "1e-06 <= value <= 10 (m)"},
      {"sieve", "sieve", Kind::type, "[sieve]", "apertures", "4.5", "sieve.apertures", kNotInteger},
      {"sieve", "sieve", Kind::range, "[sieve]", "apertures", "0", "sieve.apertures", "integer 1 <= value <= 1000"},
      {"sieve", "sieve", Kind::range, "[sieve]", "apertures", "2000", "sieve.apertures", "integer 1 <= value <= 1000"},
      {"sieve", "sieve", Kind::type, "[sieve]", "aperture", "\"wide\"", "sieve.aperture", kNotNumber},
      {"sieve", "sieve", Kind::range, "[sieve]", "aperture", "0.0", "sieve.aperture", "0 < value < 0.0141421 (m)"},
      {"sieve", "sieve", Kind::range, "[sieve]", "aperture", "0.02", "sieve.aperture", "0 < value < 0.0141421 (m)"},
      {"sieve", "sieve", Kind::consistency, "[sieve]", "aperture", "0.003", "sieve.aperture", "overlap at pitch"},
      {"sieve", "sieve", Kind::type, "[sieve]", "bump_diameter", "[0.003]", "sieve.bump_diameter", kNotNumber, {{"[sieve]", "aperture", nullptr}}},
      {"sieve", "sieve", Kind::range, "[sieve]", "bump_diameter", "0.0", "sieve.bump_diameter", "0 < value < 0.0141421 (m)", {{"[sieve]", "aperture", nullptr}}},
      {"sieve", "sieve", Kind::range, "[sieve]", "bump_diameter", "0.012", "sieve.bump_diameter", "overlap at pitch", {{"[sieve]", "aperture", nullptr}}},
      {"sieve", "sieve", Kind::consistency, "[sieve]", "bump_diameter", "0.003", "sieve.bump_diameter", "not both"},
      {"sieve", "sieve", Kind::type, "[sieve]", "floor_y", "\"ground\"", "sieve.floor_y", kNotNumber},
      {"sieve", "sieve", Kind::range, "[sieve]", "floor_y", "2e6", "sieve.floor_y", "-1e+06 <= value <= 1e+06 (m)"},
      {"sieve", "sieve", Kind::type, "[sieve]", "material", "0", "sieve.material", kNotString},
      {"sieve", "sieve", Kind::range, "[sieve]", "material", "\"b\"", "sieve.material", "is not a [[material]] name"},
      {"sieve", "sieve", Kind::type, "[sieve]", "motion", "5", "sieve.motion", "is not a table", {}, "[sieve.motion]"},
      {"sieve", "sieve", Kind::consistency, "[sieve]", "motion", "{ velocity_amplitude = [0.0, 0.1, 0.0] }", "sieve.motion.frequency", "no vibration", {}, "[sieve.motion]", 0},
      {"sieve", "sieve", Kind::unknown, "[sieve]", "aperature", "0.0108", "sieve.aperature", "did you mean 'aperture'"},

      // [pour]
      {"sieve", "pour", Kind::type, "[pour]", "count", "20.0", "pour.count", kNotInteger},
      {"sieve", "pour", Kind::range, "[pour]", "count", "0", "pour.count", "integer 1 <= value <= 10000000"},
      {"sieve", "pour", Kind::type, "[pour]", "diameter", "\"1 cm\"", "pour.diameter", kNotNumber},
      {"sieve", "pour", Kind::range, "[pour]", "diameter", "0.0", "pour.diameter", "1e-09 < value <= 100 (m)"},
      {"sieve", "pour", Kind::type, "[pour]", "material", "1", "pour.material", kNotString},
      {"sieve", "pour", Kind::range, "[pour]", "material", "\"glass\"", "pour.material", "is not a [[material]] name"},
      {"sieve", "pour", Kind::type, "[pour]", "seed", "1.5", "pour.seed", kNotInteger},
      {"sieve", "pour", Kind::range, "[pour]", "seed", "-1", "pour.seed", "integer 0 <= value"},
      {"sieve", "pour", Kind::type, "[pour]", "aperture", "true", "pour.aperture", kNotNumber},
      {"sieve", "pour", Kind::range, "[pour]", "aperture", "0.01", "pour.aperture", "below the pour diameter"},
      {"sieve", "pour", Kind::consistency, "[pour]", "aperture", "0.009", "pour.aperture", "wider than the shaking aperture", {{"[sieve]", "aperture", "0.0085"}}},
      {"sieve", "pour", Kind::type, "[pour]", "height", "\"tall\"", "pour.height", kNotNumber},
      {"sieve", "pour", Kind::range, "[pour]", "height", "-1.0", "pour.height", "0 <= value (m)"},
      {"sieve", "pour", Kind::consistency, "[pour]", "height", "0.001", "pour.height", "random close packing"},
      {"sieve", "pour", Kind::range, "[pour]", "height", "1e400", "pour.height", "1e400 is out of the range of a double"},
      // A count that cannot settle (pour.count = 1e7 ran without end): the column cannot fall to the
      // floor in max_time (0.1 s: at most 59 spheres), or (a closed box) does not fit above the floor.
      {"sieve", "pour", Kind::consistency, "[pour]", "count", "1000", "pour.count", "pour.count <= 59 (a column that falls within pour.max_time = 0.1 s)", {{"[pour]", "height", nullptr}}},
      {"sieve", "pour", Kind::consistency, "[pour]", "count", "10000000", "pour.count", "insertion column", {{"[pour]", "height", nullptr}}},
      {"sieve", "pour", Kind::consistency, "[pour]", "count", "100", "pour.count", "pour.count <= 92 (random close packing", {{"[pour]", "height", nullptr}, {"[box]", "hi", "[0.0, 0.05, 0.0]"}}},
      {"sieve", "pour", Kind::type, "[pour]", "kinetic_energy_threshold", "\"low\"", "pour.kinetic_energy_threshold", kNotNumber},
      {"sieve", "pour", Kind::range, "[pour]", "kinetic_energy_threshold", "-1.0", "pour.kinetic_energy_threshold", "(J per particle)"},
      {"sieve", "pour", Kind::type, "[pour]", "max_time", "[2.0]", "pour.max_time", kNotNumber},
      {"sieve", "pour", Kind::range, "[pour]", "max_time", "-1.0", "pour.max_time", "0 <= value (s)"},
      {"sieve", "pour", Kind::type, "[pour]", "growth_time", "\"fast\"", "pour.growth_time", kNotNumber},
      {"sieve", "pour", Kind::range, "[pour]", "growth_time", "-0.01", "pour.growth_time", "0 <= value (s)"},
      {"sieve", "pour", Kind::unknown, "[pour]", "cout", "20", "pour.cout", "did you mean 'count'", {{"[pour]", "count", nullptr}}},
      // A size distribution (issue 18) instead of pour.diameter.
      {"sieve", "pour", Kind::type, "[pour]", "diameters", "0.01", "pour.diameters", "an array of at least 1 numbers", {{"[pour]", "diameter", nullptr}}},
      {"sieve", "pour", Kind::range, "[pour]", "diameters", "[0.0]", "pour.diameters", "1e-09 < value <= 100 (m)", {{"[pour]", "diameter", nullptr}}},
      {"sieve", "pour", Kind::type, "[pour]", "mass_fractions", "0.5", "pour.mass_fractions", "an array of at least 1 numbers", {{"[pour]", "diameter", nullptr}, {"[pour]", "diameters", "[0.01]"}}},
      {"sieve", "pour", Kind::range, "[pour]", "mass_fractions", "[1.5]", "pour.mass_fractions", "0 <= value <= 1 (1)", {{"[pour]", "diameter", nullptr}, {"[pour]", "diameters", "[0.01]"}}},
      {"sieve", "pour", Kind::type, "[pour]", "number_fractions", "[\"all\"]", "pour.number_fractions", "is not a number", {{"[pour]", "diameter", nullptr}, {"[pour]", "diameters", "[0.01]"}}},
      {"sieve", "pour", Kind::range, "[pour]", "number_fractions", "[0.9]", "pour.number_fractions", "fractions summing to 1", {{"[pour]", "diameter", nullptr}, {"[pour]", "diameters", "[0.01]"}}},
      {"sieve", "pour", Kind::type, "[pour]", "materials", "\"a\"", "pour.materials", "an array of 1 [[material]] names", {{"[pour]", "diameter", nullptr}, {"[pour]", "diameters", "[0.01]"}, {"[pour]", "number_fractions", "[1.0]"}}},
      {"sieve", "pour", Kind::range, "[pour]", "materials", "[\"glass\"]", "pour.materials", "[[material]] names", {{"[pour]", "diameter", nullptr}, {"[pour]", "diameters", "[0.01]"}, {"[pour]", "number_fractions", "[1.0]"}}},
      {"sieve", "pour", Kind::type, "[pour]", "distribution", "1", "pour.distribution", "is not a table", {{"[pour]", "diameter", nullptr}}},
      {"sieve", "pour", Kind::range, "[pour]", "distribution", "{ kind = \"lognormal\", median = 0.01, geometric_sd = 0.5, min = 0.005, max = 0.015 }", "pour.distribution.geometric_sd", "1 < value <= 10 (1)", {{"[pour]", "diameter", nullptr}}},
      {"sieve", "pour", Kind::type, "[pour]", "classes", "0.01", "pour.classes", "an array of at least 2 numbers", {{"[pour]", "diameter", nullptr}, {"[pour]", "distribution", "{ kind = \"rosin_rammler\", d63 = 0.01, spread = 4, min = 0.005, max = 0.015 }"}}},
      {"sieve", "pour", Kind::range, "[pour]", "classes", "[0.006, 0.015]", "pour.classes", "does not cover the bounds", {{"[pour]", "diameter", nullptr}, {"[pour]", "distribution", "{ kind = \"rosin_rammler\", d63 = 0.01, spread = 4, min = 0.005, max = 0.015 }"}}},
      {"sieve", "output", Kind::type, "[output]", "partition_times", "0.1", "output.partition_times", "an array of increasing times"},
      {"sieve", "output", Kind::range, "[output]", "partition_times", "[0.05, 0.2]", "output.partition_times", "an array of increasing times 0 <= t <= run.duration = 0.1 s", {{"[pour]", "diameter", nullptr}, {"[pour]", "diameters", "[0.01]"}, {"[pour]", "number_fractions", "[1.0]"}}},
      {"sieve", "output", Kind::consistency, "[output]", "partition_times", "[0.05]", "output.partition_times", "given without a pour size distribution"},
      {"sieve", "pour", Kind::consistency, "[integrator]", "steps_per_collision", "1.2", "integrator.steps_per_collision", "stability bound"},

      // [output]
      {"particles", "output", Kind::type, "[output]", "interval", "\"often\"", "output.interval", kNotNumber},
      {"particles", "output", Kind::range, "[output]", "interval", "-1.0", "output.interval", "0 <= value (s)"},
      {"particles", "output", Kind::consistency, "[output]", "interval", "1e-9", "output.interval", "shorter than one time step"},
      {"particles", "output", Kind::type, "[output]", "checkpoint_interval", "true", "output.checkpoint_interval", kNotNumber},
      {"particles", "output", Kind::range, "[output]", "checkpoint_interval", "-0.5", "output.checkpoint_interval", "0 <= value (s)"},
      {"particles", "output", Kind::consistency, "[output]", "checkpoint_interval", "1e-9", "output.checkpoint_interval", "shorter than one time step"},
      {"particles", "output", Kind::type, "[output]", "snapshot_interval", "[0.1]", "output.snapshot_interval", kNotNumber},
      {"particles", "output", Kind::range, "[output]", "snapshot_interval", "-0.1", "output.snapshot_interval", "0 <= value (s)"},
      {"particles", "output", Kind::type, "[output]", "zones", "10.0", "output.zones", kNotInteger},
      {"particles", "output", Kind::range, "[output]", "zones", "-1", "output.zones", "integer 0 <= value <= 10000"},
      {"particles", "output", Kind::range, "[output]", "zones", "20000", "output.zones", "integer 0 <= value <= 10000"},
      {"particles", "output", Kind::type, "[output]", "zone_height", "\"1 d\"", "output.zone_height", kNotNumber},
      {"particles", "output", Kind::range, "[output]", "zone_height", "-0.01", "output.zone_height", "0 <= value (m)"},
      {"particles", "output", Kind::type, "[output]", "samples_per_interval", "1.5", "output.samples_per_interval", kNotInteger},
      {"particles", "output", Kind::range, "[output]", "samples_per_interval", "0", "output.samples_per_interval", "integer 1 <= value"},
      {"particles", "output", Kind::type, "[output]", "progress", "1", "output.progress", kNotString},
      {"particles", "output", Kind::range, "[output]", "progress", "\"fancy\"", "output.progress", "\"auto\" | \"bar\" | \"lines\" | \"none\""},
      {"particles", "output", Kind::type, "[output]", "dump", "1", "output.dump", kNotString},
      {"particles", "output", Kind::range, "[output]", "dump", "\"one\"", "output.dump", "\"none\" | \"single\" | \"per_snapshot\""},
      {"particles", "output", Kind::unknown, "[output]", "intervall", "0.001", "output.intervall", "did you mean 'interval'"},
      {"particles", "watchdog", Kind::type, "[watchdog]", "max_overlap", "\"small\"", "watchdog.max_overlap", kNotNumber},
      {"particles", "watchdog", Kind::range, "[watchdog]", "max_overlap", "0.6", "watchdog.max_overlap", "0 < value <= 0.5 (of the sphere diameter, the smaller of a pair)"},
      {"particles", "watchdog", Kind::range, "[watchdog]", "max_overlap", "0.0", "watchdog.max_overlap", "0 < value <= 0.5 (of the sphere diameter, the smaller of a pair)"},
      {"particles", "watchdog", Kind::type, "[watchdog]", "max_energy_rise", "true", "watchdog.max_energy_rise", kNotNumber},
      {"particles", "watchdog", Kind::range, "[watchdog]", "max_energy_rise", "-1.0", "watchdog.max_energy_rise", "0 <= value (of the energy scale; 0 = no check)"},
      {"particles", "watchdog", Kind::unknown, "[watchdog]", "max_overlapp", "0.1", "watchdog.max_overlapp", "did you mean 'max_overlap'"},

      // [deck] and [feed] (an inclined, fed screen)
      {"deck", "top", Kind::type, "", "deck", "1", "deck", "is not a table", {}, "[deck]"},
      {"deck", "top", Kind::type, "", "feed", "1", "feed", "is not a table", {}, "[feed]"},
      {"deck", "deck", Kind::type, "[deck]", "inclination", "\"steep\"", "deck.inclination", kNotNumber},
      {"deck", "deck", Kind::range, "[deck]", "inclination", "50.0", "deck.inclination", "0 <= value <= 45 (deg)"},
      {"deck", "deck", Kind::type, "[deck]", "g", "\"earth\"", "deck.g", kNotNumber},
      {"deck", "deck", Kind::range, "[deck]", "g", "0.0", "deck.g", "0 < value <= 1000 (m/s^2)"},
      {"deck", "deck", Kind::type, "[deck]", "apertures_along", "8.5", "deck.apertures_along", kNotInteger},
      {"deck", "deck", Kind::range, "[deck]", "apertures_along", "0", "deck.apertures_along", "integer 1 <= value <= 100000"},
      {"deck", "deck", Kind::unknown, "[deck]", "inclinaton", "10.0", "deck.inclinaton", "did you mean 'inclination'", {{"[deck]", "inclination", nullptr}}},
      {"deck", "deck", Kind::consistency, "", "gravity", "[0.0, -9.81, 0.0]", "deck.inclination", "given together with the top-level gravity vector", {}, nullptr, 0},
      {"deck", "feed", Kind::type, "[feed]", "rate", "\"fast\"", "feed.rate", kNotNumber},
      {"deck", "feed", Kind::range, "[feed]", "rate", "0.0", "feed.rate", "0 < value <= 100 (kg/s)"},
      {"deck", "feed", Kind::consistency, "[output]", "checkpoint_interval", "0.05", "feed.rate", "a fed run cannot be checkpointed", {}, nullptr, 0},
      {"deck", "feed", Kind::consistency, "[integrator]", "kind", "\"cvode\"", "feed.rate", "integrator.kind = \"fixed\"", {{"[integrator]", "steps_per_collision", nullptr}}, nullptr, 0},
      {"deck", "feed", Kind::type, "[feed]", "length", "true", "feed.length", kNotNumber},
      {"deck", "feed", Kind::range, "[feed]", "length", "0.5", "feed.length", "within the deck length L = 0.08 m"},
      {"deck", "feed", Kind::consistency, "[feed]", "length", "0.004", "feed.length", "the back plate's x excursion"},
      {"deck", "feed", Kind::type, "[feed]", "heights", "0.01", "feed.heights", "[lo, hi] m above sieve.floor_y"},
      {"deck", "feed", Kind::range, "[feed]", "heights", "[0.0, 0.05]", "feed.heights", "[lo, hi] m above sieve.floor_y"},
      {"deck", "feed", Kind::type, "[feed]", "velocity", "\"down\"", "feed.velocity", kVec},
      {"deck", "feed", Kind::range, "[feed]", "velocity", "[0.0, -200.0, 0.0]", "feed.velocity", "-200"},
      {"deck", "feed", Kind::type, "[feed]", "seed", "1.5", "feed.seed", kNotInteger},
      {"deck", "feed", Kind::range, "[feed]", "seed", "-1", "feed.seed", "integer 0 <= value"},
      {"deck", "feed", Kind::type, "[feed]", "window_start", "\"late\"", "feed.window_start", kNotNumber},
      {"deck", "feed", Kind::range, "[feed]", "window_start", "0.1", "feed.window_start", "0 <= value < 0.1 (s, within run.duration = 0.1 s)"},
      {"deck", "feed", Kind::type, "[feed]", "diameter", "\"6 mm\"", "feed.diameter", kNotNumber},
      {"deck", "feed", Kind::range, "[feed]", "diameter", "0.0", "feed.diameter", "1e-09 < value <= 100 (m)"},
      {"deck", "feed", Kind::type, "[feed]", "material", "1", "feed.material", kNotString},
      {"deck", "feed", Kind::range, "[feed]", "material", "\"glass\"", "feed.material", "is not a [[material]] name"},
      {"deck", "feed", Kind::type, "[feed]", "diameters", "0.01", "feed.diameters", "an array of at least 1 numbers", {{"[feed]", "diameter", nullptr}}},
      {"deck", "feed", Kind::range, "[feed]", "diameters", "[0.0]", "feed.diameters", "1e-09 < value <= 100 (m)", {{"[feed]", "diameter", nullptr}}},
      {"deck", "feed", Kind::type, "[feed]", "mass_fractions", "0.5", "feed.mass_fractions", "an array of at least 1 numbers", {{"[feed]", "diameter", nullptr}, {"[feed]", "diameters", "[0.006]"}}},
      {"deck", "feed", Kind::range, "[feed]", "mass_fractions", "[1.5]", "feed.mass_fractions", "0 <= value <= 1 (1)", {{"[feed]", "diameter", nullptr}, {"[feed]", "diameters", "[0.006]"}}},
      {"deck", "feed", Kind::type, "[feed]", "number_fractions", "[\"all\"]", "feed.number_fractions", "is not a number", {{"[feed]", "diameter", nullptr}, {"[feed]", "diameters", "[0.006]"}}},
      {"deck", "feed", Kind::range, "[feed]", "number_fractions", "[0.9]", "feed.number_fractions", "fractions summing to 1", {{"[feed]", "diameter", nullptr}, {"[feed]", "diameters", "[0.006]"}}},
      {"deck", "feed", Kind::type, "[feed]", "materials", "\"a\"", "feed.materials", "an array of 1 [[material]] names", {{"[feed]", "diameter", nullptr}, {"[feed]", "diameters", "[0.006]"}, {"[feed]", "number_fractions", "[1.0]"}}},
      {"deck", "feed", Kind::range, "[feed]", "materials", "[\"glass\"]", "feed.materials", "[[material]] names", {{"[feed]", "diameter", nullptr}, {"[feed]", "diameters", "[0.006]"}, {"[feed]", "number_fractions", "[1.0]"}}},
      {"deck", "feed", Kind::type, "[feed]", "distribution", "1", "feed.distribution", "is not a table", {{"[feed]", "diameter", nullptr}}},
      {"deck", "feed", Kind::range, "[feed]", "distribution", "{ kind = \"lognormal\", median = 0.008, geometric_sd = 0.5, min = 0.005, max = 0.01 }", "feed.distribution.geometric_sd", "1 < value <= 10 (1)", {{"[feed]", "diameter", nullptr}}},
      {"deck", "feed", Kind::type, "[feed]", "classes", "0.01", "feed.classes", "an array of at least 2 numbers", {{"[feed]", "diameter", nullptr}, {"[feed]", "distribution", "{ kind = \"rosin_rammler\", d63 = 0.008, spread = 4, min = 0.005, max = 0.01 }"}}},
      {"deck", "feed", Kind::range, "[feed]", "classes", "[0.006, 0.01]", "feed.classes", "does not cover the bounds", {{"[feed]", "diameter", nullptr}, {"[feed]", "distribution", "{ kind = \"rosin_rammler\", d63 = 0.008, spread = 4, min = 0.005, max = 0.01 }"}}},
      {"deck", "feed", Kind::unknown, "[feed]", "rat", "0.02", "feed.rat", "did you mean 'rate'", {{"[feed]", "rate", nullptr}}},

      // Start state of [[particle]] entries.
      {"particles", "particle", Kind::consistency, "[[particle]]", "position", "[0.01, 0.004, 0.01]", "particle[0].position", "overlaps wall[0]"},
      {"particles", "particle", Kind::consistency, "[[particle]]", "position", "[0.01, -0.02, 0.01]", "particle[0].position", "outside the box"},
      {"particles", "particle", Kind::consistency, "[[particle]]", "position", "[0.01, 0.2, 0.01]", "particle[0].position", "box.lo.y <= y <= box.hi.y"},
  };
  return c;
}

std::string describe(const Case& c) {
  return std::string(c.base) + ": " + (c.header[0] ? std::string(c.header) + " " : "") + c.key + " = " + c.value;
}

// Builds the case's scene text; *line is the bad key's line.
std::string scene_text(const Case& c, int* line) {
  Base b = base_named(c.base);
  if (c.drop) drop_section(b, c.drop);
  for (const Edit& e : c.also) edit(b, e.header, e.key, e.value);
  edit(b, c.header, c.key, c.value);
  const Rendered r = render(b);
  *line = r.line.at({c.header, c.key});
  return r.text;
}

TEST(SceneValidation, BaseScenesAreValid) {
  for (const char* name : {"particles", "cvode", "sieve", "deck"}) {
    const std::string text = render(base_named(name)).text;
    EXPECT_NO_THROW(parse_scene(text, "test.toml")) << name << ":\n" << text;
  }
}

TEST(SceneValidation, EveryBadInputIsRefusedNamingFileLineKeyValueAndAllowed) {
  int tried = 0;
  for (const Case& c : cases()) {
    ++tried;
    int line = 0;
    const std::string text = scene_text(c, &line);
    try {
      parse_scene(text, "test.toml");
      ADD_FAILURE() << describe(c) << ": accepted\n" << text;
    } catch (const SceneError& e) {
      const std::string m = e.what();
      EXPECT_EQ(e.file(), "test.toml") << describe(c) << ": " << m;
      EXPECT_EQ(e.key(), c.expect_key) << describe(c) << ": " << m;
      if (c.line != 0) EXPECT_EQ(e.line(), c.line < 0 ? line : c.line) << describe(c) << ": " << m;
      EXPECT_EQ(m.rfind("test.toml", 0), 0u) << m;
      EXPECT_NE(m.find(c.expect), std::string::npos) << describe(c) << ": expected \"" << c.expect << "\" in\n  " << m;
      EXPECT_NE(m.find("; allowed: "), std::string::npos) << describe(c) << ": " << m;
    } catch (const std::exception& e) {
      ADD_FAILURE() << describe(c) << ": not a SceneError: " << e.what();
    }
  }
  std::printf("[ scene validation ] %d bad inputs tried in the table\n", tried);
}

// Every key of scene_keys.hpp has a wrong-type case, every key with a range an out-of-range case, and
// every table an unknown-key case: a key added without its cases fails here.
TEST(SceneValidation, TheTableCoversEveryKeyOfSceneKeys) {
  const std::map<std::string, const std::vector<std::string>*> tables = {
      {"top", &keys::top},           {"material", &keys::material},
      {"particle", &keys::particle}, {"wall", &keys::wall},
      {"box", &keys::box},           {"integrator_fixed", &keys::integrator_fixed},
      {"integrator_cvode", &keys::integrator_cvode}, {"neighbor", &keys::neighbor},
      {"run", &keys::run},           {"sieve", &keys::sieve},
      {"pour", &keys::pour},         {"output", &keys::output},     {"watchdog", &keys::watchdog},
      {"motion", &keys::motion},     {"motion_thesis", &keys::motion_thesis},
      {"deck", &keys::deck},         {"feed", &keys::feed}};
  // Keys with no range: tables, free text, booleans.
  const std::set<std::string> rangeless = {"top.material", "top.particle", "top.wall", "top.box", "top.integrator",
                                           "top.run", "top.neighbor", "top.sieve", "top.pour", "top.output", "top.watchdog", "top.deck", "top.feed",
                                           "wall.motion", "sieve.motion", "run.packing", "integrator_cvode.events"};
  std::set<std::string> typed, ranged, unknown;
  for (const Case& c : cases()) {
    const std::string k = std::string(c.table) + "." + c.key;
    if (c.kind == Kind::type) typed.insert(k);
    if (c.kind == Kind::range || c.kind == Kind::consistency) ranged.insert(k);
    if (c.kind == Kind::unknown) unknown.insert(c.table);
  }
  for (const auto& [table, list] : tables) {
    EXPECT_TRUE(unknown.count(table)) << table << ": no unknown-key case";
    for (const std::string& key : *list) {
      const std::string k = table + "." + key;
      EXPECT_TRUE(typed.count(k)) << k << ": no wrong-type case";
      if (!rangeless.count(k)) EXPECT_TRUE(ranged.count(k)) << k << ": no out-of-range case";
    }
  }
}

// ---------------------------------------------------------------------------------------------------
// Rules across several entries, and the TOML and --set layers.




TEST(SceneValidation, ASphereInsideASieveBumpIsRefused) {
  const std::string text = render(sieve_base()).text +
                           "\n[[particle]]\ndiameter = 0.01\nposition = [0.0, 0.004, 0.0]\n";
  const SceneError e = refusal(text, {"run.procedure=\"shake\""});
  EXPECT_NE(std::string(e.what()).find("overlaps sieve bump"), std::string::npos) << e.what();
  EXPECT_EQ(e.key(), "particle[0].position");
}

TEST(SceneValidation, APourWithoutAFloorOrACrossSectionIsRefused) {
  const std::string pour = R"(
[[material]]
name = "a"
density = 1200.0
stiffness = 1.55e5
restitution = 0.9
[pour]
count = 5
diameter = 0.01
[run]
procedure = "pour"
)";
  EXPECT_NE(std::string(refusal(pour).what()).find("pouring without a floor"), std::string::npos);
  const std::string on_wall = pour + "[[wall]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\n";
  const SceneError e = refusal(on_wall);
  EXPECT_NE(std::string(e.what()).find("without an x-z cross-section"), std::string::npos) << e.what();
  EXPECT_EQ(e.key(), "pour.count");
  EXPECT_NO_THROW(parse_scene(on_wall + "[box]\nperiodic = [\"x\", \"z\"]\nlo = [0.0, 0.0, 0.0]\nhi = [0.05, 0.0, 0.05]\n",
                              "test.toml"));
}

TEST(SceneValidation, ThePourApertureDefaultsBelowTheShakingOne) {
  // With no pour.aperture the pour uses 0.9 σ, or the sieve's own aperture when that is smaller.
  const Scene a = parse_scene(render(sieve_base()).text, "test.toml", {});
  EXPECT_DOUBLE_EQ(a.pour->aperture, 0.009);
  Base b = sieve_base();
  edit(b, "[pour]", "aperture", nullptr);
  edit(b, "[sieve]", "aperture", "0.0085");
  const Scene s = parse_scene(render(b).text, "test.toml");
  EXPECT_DOUBLE_EQ(s.pour->aperture, 0.0085);
  // A closed shaking mesh is allowed, and noted.
  bool noted = false;
  for (const auto& n : s.notes) noted |= n.find("no sphere can pass") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(SceneValidation, NoParticlesAtAllIsRefused) {
  std::string text = kTwo;
  text = text.substr(0, text.find("[[particle]]")) + "[run]\nduration = 0.001\n";
  const SceneError e = refusal(text);
  EXPECT_EQ(e.key(), "particle");
  EXPECT_NE(std::string(e.what()).find("no particles"), std::string::npos);
}

TEST(SceneValidation, DuplicateIdsAndNamesAreRefused) {
  std::string text = kTwo;
  text.replace(text.find("[0.0098, 0.0, 0.0]"), 18, "[0.02, 0.0, 0.0]\nid = 0");
  EXPECT_NE(std::string(refusal(text).what()).find("0 used twice"), std::string::npos);
  const std::string two_names = std::string(kTwo) + "[[material]]\nname = \"a\"\ndensity = 1.0\nstiffness = 1.0\nrestitution = 1.0\n";
  EXPECT_NE(std::string(refusal(two_names).what()).find("\"a\" used twice"), std::string::npos);
}

TEST(SceneValidation, TomlSyntaxErrorsAreSceneErrors) {
  const char* bad[] = {"density = ", "[[material]\nname = \"a\"", "x = 1\nx = 2", "a = \"unterminated",
                       "[run]\nduration = 1.0.0", "v = [1, 2", "t = {a = 1", "= 5"};
  for (const char* text : bad) {
    const SceneError e = refusal(text);
    EXPECT_EQ(e.key(), "(file)") << text;
    EXPECT_NE(std::string(e.what()).find("TOML syntax error"), std::string::npos) << e.what();
  }
}

// Found by fuzz_scene: toml11 3.7 read past its buffer on `'\xa1'` (invalid UTF-8 in a literal string)
// and then asked for a huge string (std::length_error, exit 1). The text is checked first.
TEST(SceneValidation, InvalidUtf8AndControlCharactersAreRefusedBeforeTomlParses) {
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"'\xa1'", "byte 0xa1 at column 2 is not UTF-8"},
      {"x = 1\n'\xa1\xa1stiffness\xe0 \x00*\x11\n", "byte 0xa1 at column 2 is not UTF-8"},
      {"x = \"\xe0\"", "byte 0xe0 at column 6 is not UTF-8"},
      {"x = \"abc\xe2\x82", "byte 0xe2 at column 9 is not UTF-8"},
      {"x = \"\xc0\xaf\"", "byte 0xc0 at column 6 is not UTF-8"},          // overlong '/'
      {"x = \"\xed\xa0\x80\"", "byte 0xed at column 6 is not UTF-8"},      // a surrogate
      {"x = \"\xf4\x90\x80\x80\"", "byte 0xf4 at column 6 is not UTF-8"},  // beyond U+10FFFF
      {"\n\nx = 1\x01", "control character 0x01 at column 6"},
      {std::string("x = 1 # \0", 9), "control character 0x00 at column 9"},
      {"x = 1\x7f", "control character 0x7f at column 6"},
  };
  int n = 0;
  for (const auto& [text, fragment] : bad) {
    const SceneError e = refusal(text);
    EXPECT_EQ(e.key(), "(file)") << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << "\"" << fragment << "\" not in " << e.what();
    ++n;
  }
  EXPECT_EQ(refusal(kTwo).line(), 10);  // valid text still reaches the checks beyond TOML
  const SceneError line3 = refusal("\n\nx = 1\x01");
  EXPECT_EQ(line3.line(), 3);
  const SceneError set = refusal(kTwo, {"run.duration=\"\xff\""});
  EXPECT_EQ(set.file(), "--set");
  EXPECT_NE(std::string(set.what()).find("byte 0xff"), std::string::npos) << set.what();
  // Valid multi-byte text (σ, μ, ², a 4-byte emoji) passes.
  EXPECT_NO_THROW(parse_scene(render(particles_base()).text + "# σ μ ² \xf0\x9f\x99\x82\tend\r\n", "test.toml"));
}

TEST(SceneValidation, BadSetOverridesAreRefusedNamingTheSet) {
  const std::string two = render(particles_base()).text;
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"run.duration", "not of the form key.path=value"},
      {"=0.1", "not of the form key.path=value"},
      {"run.duration=1 s", "value is not TOML"},
      {"run.duration.x=1.0", "is not a table"},
      {"material.5.density=1.0", "no such array element"},
      {"material.x.density=1.0", "no such array element"},
  };
  for (const auto& [set, fragment] : bad) {
    const SceneError e = refusal(two, {set});
    EXPECT_EQ(e.file(), "--set") << set << ": " << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << set << ": " << e.what();
  }
  // A value given by --set that is then refused names the --set, not a line of the scene file.
  const SceneError e = refusal(two, {"material.0.density=-1.0"});
  EXPECT_EQ(e.file(), "--set material.0.density") << e.what();
  EXPECT_EQ(e.line(), 0);
  EXPECT_EQ(e.key(), "material[0].density");
  const SceneError u = refusal(two, {"run.duraton=1.0"});
  EXPECT_NE(std::string(u.what()).find("did you mean 'duration'"), std::string::npos) << u.what();
}

TEST(SceneValidation, MissingRequiredKeysNameTheKeyAndTheRange) {
  Base b = particles_base();
  edit(b, "[[material]]", "density", nullptr);
  const SceneError e = refusal(render(b).text);
  EXPECT_EQ(e.key(), "material[0].density");
  EXPECT_NE(std::string(e.what()).find("missing; allowed: 1 <= value <= 100000 (kg/m^3)"), std::string::npos) << e.what();
}

// Issue 12 item 6: the parser's stack and time. `x = ` and 100 000 '[' (or 50 000 nested inline
// tables, a 50 000-part dotted key) overflowed the stack (exit 139); a 1 MB key took over a minute.
// Refused before toml11 sees the text, naming the line and the limit; strings and comments are skipped.
TEST(SceneValidation, DeepNestingLongKeysAndHugeTextsAreRefusedBeforeParsing) {
  auto repeat = [](const std::string& s, int n) {
    std::string out;
    out.reserve(s.size() * n);
    for (int i = 0; i < n; ++i) out += s;
    return out;
  };
  const std::string head = "# a scene\n\n";  // the bad line is line 3
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"x = " + repeat("[", 100000), "nested more than 32 deep"},
      {"x = " + repeat("{a = ", 50000) + "1" + repeat("}", 50000), "nested more than 32 deep"},
      {"x = " + repeat("[", 33) + repeat("]", 33), "nested more than 32 deep"},
      {"x = [\n" + repeat("[\n", 40), "nested more than 32 deep"},
      {"a" + repeat(".a", 50000) + " = 1", "a dotted key of more than 32 parts"},
      {"[a" + repeat(".a", 40) + "]", "a dotted key of more than 32 parts"},
      {"t = {" + std::string("a") + repeat(".a", 40) + " = 1}", "a dotted key of more than 32 parts"},
      {std::string(1 << 20, 'k') + " = 1", "a key longer than 256 characters"},
      {"\"" + std::string(300, 'k') + "\" = 1", "a key longer than 256 characters"},
  };
  for (const auto& [body, fragment] : bad) {
    const auto t0 = std::chrono::steady_clock::now();
    const SceneError e = refusal(head + body);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string m = e.what();
    EXPECT_NE(m.find(fragment), std::string::npos) << body.substr(0, 40) << ": " << m.substr(0, 300);
    EXPECT_EQ(e.line() >= 3, true) << m.substr(0, 300);
    EXPECT_EQ(e.key(), "(file)");
    EXPECT_NE(m.find("allowed: "), std::string::npos) << m.substr(0, 300);
    EXPECT_LT(s, 5.0) << body.substr(0, 40);
  }
  EXPECT_EQ(refusal(head + "x = " + repeat("[", 100000)).line(), 3);
  // The limit is on nesting, not on count; brackets in strings and comments do not count.
  const std::string fine = render(particles_base()).text;
  EXPECT_NO_THROW(parse_scene(fine + "# " + repeat("[", 1000) + "\n", "test.toml"));
  EXPECT_EQ(refusal("s = '" + repeat("[{", 1000) + "'\n" + fine).key(), "s");  // unknown key, not a limit
  EXPECT_EQ(refusal("s = \"\"\"" + repeat("[\\\"", 1000) + "\n\"\"\"\n" + fine).key(), "s");  // unknown key, not a limit
  EXPECT_EQ(refusal("v = " + repeat("[", 32) + repeat("]", 32) + "\n" + fine).key(), "v");
  EXPECT_EQ(refusal("v = [" + repeat("[1.5, 2.5], ", 5000) + "]\n" + fine).key(), "v");
  EXPECT_EQ(refusal(std::string(kMaxSceneBytes + 1, '#')).key(), "(file)");
  EXPECT_NE(std::string(refusal(std::string(kMaxSceneBytes + 1, '#')).what()).find("at most 16777216 bytes (16 MiB)"), std::string::npos);
  // A --set value is held to the same limits.
  const SceneError set = refusal(fine, {"run.duration=" + repeat("[", 100000)});
  EXPECT_EQ(set.file(), "--set");
  EXPECT_NE(std::string(set.what()).find("nested more than 32 deep"), std::string::npos) << set.what();
  const SceneError parts = refusal(fine, {"a" + repeat(".a", 40) + "=1"});
  EXPECT_NE(std::string(parts.what()).find("more than 32 parts"), std::string::npos) << parts.what();
}

// Issue 12 item 6: reading was quadratic in the [[particle]] count (toml11's line number counted the
// newlines from the start for each particle): 2.3 s for 2 500, 27 s for 10 000. Compared as a ratio
// of 4 times the particles, since the machine is shared: quadratic gives ~16, linear ~4.
TEST(SceneValidation, ReadingIsLinearInTheParticleCount) {
  auto scene = [](int n) {
    std::string t = "[[material]]\nname = \"a\"\ndensity = 1200.0\nstiffness = 1.55e5\nrestitution = 0.9\n"
                    "[run]\nduration = 0.01\n[box]\nlo = [0.0, 0.0, 0.0]\nhi = [10.0, 10.0, 10.0]\n";
    for (int i = 0; i < n; ++i)
      t += fmt::format("[[particle]]\ndiameter = 0.01\nposition = [{:.4f}, {:.4f}, {:.4f}]\n", 0.02 * (i % 100) + 0.01,
                       0.02 * (i / 100 % 100) + 0.01, 0.02 * (i / 10000) + 0.01);
    return t;
  };
  const std::string small = scene(5000), large = scene(20000);
  auto best_of = [](const std::string& text, int tries) {
    double best = 1e30;
    for (int i = 0; i < tries; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      const Scene sc = parse_scene(text, "many.toml");
      best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      EXPECT_GT(sc.particles.size(), 4999u);
    }
    return best;
  };
  const double t_small = best_of(small, 3), t_large = best_of(large, 3);
  std::printf("[ scene validation ] parse_scene: 5 000 particles %.3f s, 20 000 %.3f s (ratio %.2f)\n", t_small, t_large,
              t_large / t_small);
  EXPECT_LT(t_large / t_small, 8.0);
  // Lines are still right after the change: the last particle's position.
  try {
    std::string text = scene(3000);
    text.replace(text.rfind("position = ["), 12, "position = [1e7, ");
    parse_scene(text, "many.toml");
    ADD_FAILURE();
  } catch (const SceneError& e) {
    EXPECT_EQ(e.line(), 10 + 3 * 3000) << e.what();
    EXPECT_EQ(e.key(), "particle[2999].position");
  }
}

// Issue 12 item 12: the lines of the keys to blame, the --set's own text, a scene that is not a
// regular file.
TEST(SceneValidation, RefusalsAfterReadingNameTheLineOfTheKeyToBlame) {
  Base b = particles_base();
  edit(b, "[[material]]", "normal_model", "\"walton\"");
  std::string text = render(b).text + "\n[[material]]\nname = \"b\"\ndensity = 1.0\nstiffness = 1.0\n"
                                      "normal_model = \"hooke\"\n";
  const SceneError e = refusal(text);
  EXPECT_NE(std::string(e.what()).find("same normal_model"), std::string::npos) << e.what();
  EXPECT_EQ(e.line(), std::count(text.begin(), text.end(), '\n')) << e.what();  // the second material's normal_model
  // No particles: the [run] keys that would have named a packing.
  const std::string none = "[[material]]\nname = \"a\"\ndensity = 1200.0\nstiffness = 1.55e5\nrestitution = 0.9\n"
                           "[run]\nduration = 0.001\npacking = \"\"\n";
  EXPECT_EQ(refusal(none).line(), 8) << refusal(none).what();
  // TOML syntax errors give toml11's line.
  EXPECT_EQ(refusal("a = 1\nb = 2\nc = 1.0.0\n").line(), 3);
  // The stability bound and the intervals named by the --set that set them.
  const SceneError set = refusal(render(particles_base()).text, {"integrator.steps_per_collision=1.5"});
  EXPECT_EQ(set.file(), "--set integrator.steps_per_collision") << set.what();
}

TEST(SceneValidation, SetOverridesAreOneLineOfBareKeysAndNameThemselves) {
  const std::string two = render(particles_base()).text;
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"run.duration=0.5\nrun.procedure = \"pour\"", "a line break"},
      {"run.duration=0.5\r", "a line break"},
      {"a..b=1", "an empty part in the key path"},
      {".a=1", "an empty part in the key path"},
      {"run.=1", "an empty part in the key path"},
      {"run.\"x y\"=1", "a space or quote"},
  };
  for (const auto& [set, fragment] : bad) {
    const SceneError e = refusal(two, {set});
    EXPECT_EQ(e.file(), "--set") << set << ": " << e.what();
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << set << ": " << e.what();
  }
  // Blamed on the --set, not on line 1 of the scene.
  const SceneError element = refusal(two, {"material.0=5"});
  EXPECT_EQ(element.file(), "--set material.0") << element.what();
  EXPECT_EQ(element.key(), "material[0]") << element.what();
  EXPECT_EQ(element.line(), 0);
  const SceneError fresh = refusal(two, {"a.b=1"});
  EXPECT_EQ(fresh.file(), "--set a.b") << fresh.what();
  EXPECT_EQ(fresh.line(), 0);
  const SceneError big = refusal(two, {"run.duration=1e400"});
  EXPECT_NE(std::string(big.what()).find("1e400 is out of the range of a double"), std::string::npos) << big.what();
}



// ---------------------------------------------------------------------------------------------------
// The command: exit code 2, one line naming file:line, key, value, allowed; the output folder untouched.

struct Command {
  int rc;
  std::string err;
};

Command run_cli(const std::string& args, const fs::path& dir) {
  const fs::path err = dir / "stderr.txt";
  const std::string cmd = std::string("'") + SIEVEDEM_BINARY + "' " + args + " > /dev/null 2> '" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  std::ifstream in(err);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ss.str()};
}

std::map<std::string, std::string> listing(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    out[fs::relative(e.path(), dir).string()] = ss.str();
  }
  return out;
}

class SceneValidationCli : public ::testing::Test {
 protected:
  void SetUp() override {
    tmp_ = fs::temp_directory_path() / ("sievedem-validation-" + std::to_string(::getpid()));
    fs::remove_all(tmp_);
    fs::create_directories(tmp_ / "existing");
    std::ofstream(tmp_ / "existing" / "keep.txt") << "results of an earlier run\n";
    std::ofstream(tmp_ / "existing" / "final.csv") << "id,diameter\n0,0.01\n";
  }
  void TearDown() override { fs::remove_all(tmp_); }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = tmp_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  fs::path tmp_;
};

TEST_F(SceneValidationCli, BadScenesExitTwoAndLeaveTheOutputFolderAsItWas) {
  const std::string packing = std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/thesis-sieve-packing.csv";
  const std::string thesis = std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/thesis-sieve.toml";
  auto line = [](const Base& b, const char* header, const char* key) {
    return std::to_string(render(b).line.at({header, key}));
  };
  Base b = particles_base();
  edit(b, "[[material]]", "restitution", "1.5");
  const std::string bad_range = write("range.toml", render(b).text);
  const std::string range_line = line(b, "[[material]]", "restitution");
  b = particles_base();
  edit(b, "[[material]]", "densty", "1.0");
  const std::string bad_key = write("key.toml", render(b).text);
  const std::string key_line = line(b, "[[material]]", "densty");
  const std::string bad_toml = write("syntax.toml", "[[material]\n");
  const std::string good = write("good.toml", render(particles_base()).text);
  b = particles_base();
  edit(b, "[[particle]]", "position", "[0.01, 0.001, 0.01]");
  const std::string bad_start = write("start.toml", render(b).text);
  const std::string start_line = line(b, "[[particle]]", "position");
  const std::string bad_packing = write("packing.csv", "id,diameter,x,y,z,vx,vy,vz,wx,wy,wz\n0,0.01,0,0.1,0,0,0,0,0,0,nan\n");
  const std::string dup_packing = write("dup.csv", "id,diameter,x,y,z,vx,vy,vz,wx,wy,wz\n0,0.01,0,0.1,0,0,0,0,0,0,0\n"
                                                   "0,0.01,0.02,0.1,0.02,0,0,0,0,0,0\n");
  struct Bad {
    std::string args, fragment;
  };
  const std::vector<Bad> bad = {
      {"run '" + bad_range + "'", "range.toml:" + range_line + ": material[0].restitution: 1.5; allowed: 0 < value <= 1"},
      {"run '" + bad_key + "'", "key.toml:" + key_line + ": material[0].densty: unknown key (did you mean 'density'?)"},
      {"run '" + bad_toml + "'", "syntax.toml:1: (file): TOML syntax error"},
      {"run '" + bad_start + "'", "start.toml:" + start_line + ": particle[0].position: sphere id 0 overlaps wall[0]"},
      {"run '" + good + "' --set run.duration=-1.0", "--set run.duration: run.duration: -1.0"},
      {"run '" + good + "' --set 'run.duration'", "not of the form key.path=value"},
      {"run '" + tmp_.string() + "/missing.toml'", "missing.toml: (file): cannot be opened"},
      {"pour '" + thesis + "' --set pour.height=0.001", "pour.height"},
      {"pour '" + thesis + "' --set integrator.steps_per_collision=1.2", "stability bound"},
      {"shake '" + thesis + "' --from '" + bad_packing + "'", "packing.csv:2: wz: \"nan\" is not a finite number"},
      {"shake '" + thesis + "' --from '" + packing + "' --set sieve.aperture=0.0085", "pour.aperture"},
      {"shake '" + thesis + "' --from '" + packing + "' --set output.checkpoint_interval=1e-9",
       "output.checkpoint_interval: 1e-09 s is shorter than one time step"},
      // Issue 12 item 12: a missing checkpoint exited 1, a directory as the scene said "material: missing".
      {"restart '" + tmp_.string() + "/missing.h5'", "missing.h5: (checkpoint): cannot be opened"},
      {"run '" + tmp_.string() + "'", ": (file): is a directory"},
      {"run '" + good + "' --set 'a..b=1'", "--set: a..b: an empty part in the key path"},
      {"shake '" + thesis + "' --from '" + dup_packing + "'", "dup.csv:3: id: 0 used twice"},
      {"run '" + thesis + "' --set run.duration=0.01 --set 'sieve.motion={alpha=1e6, vn2=3.0, gamma=30.0}'",
       "sieve.motion.alpha: 1e6; allowed: 0 < value <= 100"},
      {"pour '" + thesis + "' --set pour.count=10000000", "pour.count: 10000000 spheres"},
  };
  int tried = 0;
  for (const Bad& c : bad) {
    ++tried;
    for (const char* where : {"existing", "absent"}) {
      const fs::path out = tmp_ / where;
      const auto before = fs::exists(out) ? listing(out) : std::map<std::string, std::string>{};
      const Command r = run_cli(c.args + " -o '" + out.string() + "' --progress none --no-plot", tmp_);
      EXPECT_EQ(r.rc, 2) << c.args << "\n" << r.err;
      EXPECT_NE(r.err.find(c.fragment), std::string::npos) << c.args << ": expected \"" << c.fragment << "\" in\n" << r.err;
      EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
      if (r.err.find("TOML syntax") == std::string::npos)
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
      if (std::string(where) == "existing") EXPECT_EQ(listing(out), before) << c.args;
      else EXPECT_FALSE(fs::exists(out)) << c.args << ": created " << out;
    }
  }
  std::printf("[ scene validation ] %d bad command lines tried, each into an existing and an absent folder\n", tried);
}

// A packing is checked like [[particle]] entries, before the output folder exists.
TEST_F(SceneValidationCli, APackingInsideTheBumpsOrUnstableIsRefusedBeforeTheFolderExists) {
  const std::string thesis = std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/thesis-sieve.toml";
  const std::string inside = write("inside.csv", "id,diameter,x,y,z,vx,vy,vz,wx,wy,wz\n7,0.01,0,0.004,0,0,0,0,0,0,0\n");
  const std::string one = write("one.csv", "id,diameter,x,y,z,vx,vy,vz,wx,wy,wz\n0,0.01,0,0.1,0,0,0,0,0,0,0\n");
  const std::string heavy = write("heavy.toml", "[[material]]\nname = \"a\"\ndensity = 1200.0\nstiffness = 1.55e5\n"
                                                "restitution = 0.9\n[integrator]\nsteps_per_collision = 1.2\n"
                                                "[run]\nduration = 0.01\nprocedure = \"shake\"\npacking = \"one.csv\"\n"
                                                "[[wall]]\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\n");
  const struct {
    std::string args, fragment;
  } bad[] = {{"shake '" + thesis + "' --from '" + inside + "'", "inside.csv: particle id 7: sphere id 7 overlaps sieve bump"},
             {"shake '" + heavy + "' --from '" + one + "'", "stability bound"}};
  for (const auto& c : bad) {
    const fs::path out = tmp_ / "absent";
    const Command r = run_cli(c.args + " -o '" + out.string() + "' --progress none --no-plot", tmp_);
    EXPECT_EQ(r.rc, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.fragment), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
}

}  // namespace
}  // namespace sievedem
