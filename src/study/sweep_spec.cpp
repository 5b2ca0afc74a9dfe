// Sweep files: parsing (every refusal a SceneError naming file, line, key, value and what is allowed),
// expansion into cases and pours, and the check of every case's scene before anything runs.
#include "study/sweep_spec.hpp"

#include <fmt/format.h>
#include <toml.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "scene/scene.hpp"
#include "core/errors.hpp"
#include "scene/toml_text.hpp"

namespace sievedem::sweep {

namespace fs = std::filesystem;

namespace {

// Bad input in a sweep file: the scene's error type (exit 2), naming the file, the line where known,
// the key, what was found and what is allowed.
[[noreturn]] void bad(const std::string& file, const std::string& key, const std::string& what,
                      const std::string& allowed = "", int line = 0) {
  throw SceneError(file, line, key, what, allowed);
}

int line_of(const toml::value& v) { return static_cast<int>(v.location().line()); }

std::string max_cases_text() {
  return fmt::format("at most {} cases in one sweep, the product of its axes' lengths", kMaxCases);
}

std::string sanitize(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+') ? c : '_';
  return out.empty() ? std::string("_") : out;
}

std::string format_value(const toml::value& v, const std::string& file, const std::string& key) {
  if (v.is_floating()) return format_number(v.as_floating());
  if (v.is_integer()) return std::to_string(v.as_integer());
  if (v.is_boolean()) return v.as_boolean() ? "true" : "false";
  if (v.is_string()) {
    std::string out = "\"";
    for (char c : v.as_string().str) {
      if (c == '"' || c == '\\') out += '\\';
      out += c;
    }
    return out + "\"";
  }
  if (v.is_array()) {
    std::string out = "[";
    const auto& a = v.as_array();
    for (std::size_t i = 0; i < a.size(); ++i) out += (i ? ", " : "") + format_value(a[i], file, key);
    return out + "]";
  }
  if (v.is_table()) {
    std::string out = "{";
    bool first = true;
    for (const auto& [k, x] : v.as_table()) {
      out += (first ? " " : ", ") + k + " = " + format_value(x, file, key);
      first = false;
    }
    return out + " }";
  }
  bad(file, key, "a value of an unsupported TOML type (dates are not scene values)");
}

AxisValue make_value(const toml::value& v, const std::string& file, const std::string& key) {
  AxisValue a;
  a.toml = format_value(v, file, key);
  if (v.is_floating()) a.number = v.as_floating();
  else if (v.is_integer()) a.number = static_cast<double>(v.as_integer());
  else if (v.is_boolean()) a.number = v.as_boolean() ? 1 : 0;
  a.label = sanitize(v.is_string() ? std::string(v.as_string().str) : a.toml);
  return a;
}

// A finite number (TOML's nan and inf are refused: a range of them expands to nothing or for ever).
double as_number(const toml::value& v, const std::string& file, const std::string& key) {
  double x = 0;
  if (v.is_floating()) x = v.as_floating();
  else if (v.is_integer()) x = static_cast<double>(v.as_integer());
  else bad(file, key, "not a number", "a finite number", line_of(v));
  if (!std::isfinite(x)) bad(file, key, format_number(x), "a finite number", line_of(v));
  return x;
}

double round12(double x) { return std::stod(fmt::format("{:.12g}", x)); }

// Flattens a table of overrides into key.path=value strings (nested tables become dotted paths).
void flatten(const toml::value& t, const std::string& prefix, std::vector<std::string>& out, const std::string& file) {
  for (const auto& [k, v] : t.as_table()) {
    const std::string path = prefix.empty() ? k : prefix + "." + k;
    if (v.is_table()) flatten(v, path, out, file);
    else out.push_back(path + "=" + format_value(v, file, path));
  }
}

std::vector<std::string> read_sets(const toml::value& root, const std::string& k, const std::string& file) {
  std::vector<std::string> out;
  if (!root.contains(k)) return out;
  const toml::value& s = root.at(k);
  if (s.is_table()) flatten(s, "", out, file);
  else if (s.is_array()) {
    for (const auto& e : s.as_array()) {
      if (!e.is_string() || e.as_string().str.find('=') == std::string::npos)
        bad(file, k, "array entries must be \"key.path=TOML value\" strings");
      out.push_back(e.as_string().str);
    }
  } else {
    bad(file, k, "a table { \"key.path\" = value, ... } or an array of \"key.path=value\" strings");
  }
  return out;
}

void check_keys(const toml::value& t, const std::set<std::string>& valid, const std::string& file,
                const std::string& where) {
  for (const auto& [k, v] : t.as_table()) {
    (void)v;
    if (!valid.count(k)) {
      std::string allowed;
      for (const auto& s : valid) allowed += (allowed.empty() ? "" : ", ") + s;
      bad(file, where.empty() ? k : where + "." + k, "unknown key (one of " + allowed + ")");
    }
  }
}

}  // namespace

std::string format_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::string s = fmt::format("{}", x);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

Spec parse_spec(const std::string& text, const std::string& name, const std::string& base_dir) {
  const toml::value root = parse_toml_text(text, name);  // the scene reader's checks and errors
  check_keys(root, {"scene", "name", "set", "command", "axis", "pour", "replicas", "replica_seed"}, name, "");
  Spec sp;
  sp.path = name;
  if (!root.contains("scene") || !root.at("scene").is_string()) bad(name, "scene", "missing: the base scene file (a string)");
  fs::path scene = std::string(root.at("scene").as_string().str);
  if (scene.is_relative()) scene = fs::path(base_dir) / scene;
  sp.scene = fs::absolute(scene).lexically_normal().string();
  sp.name = fs::path(name).stem().string();
  if (root.contains("name")) {
    if (!root.at("name").is_string()) bad(name, "name", "not a string");
    sp.name = root.at("name").as_string().str;
  }
  if (root.contains("command")) {
    if (!root.at("command").is_string()) bad(name, "command", "not a string");
    sp.command = root.at("command").as_string().str;
    if (sp.command != "run" && sp.command != "shake") bad(name, "command", "\"" + sp.command + "\": one of run, shake");
  }
  sp.sets = read_sets(root, "set", name);

  if (root.contains("axis")) {
    const toml::value& arr = root.at("axis");
    if (!arr.is_array()) bad(name, "axis", "an array of tables ([[axis]])");
    std::set<std::string> names, keys;
    for (std::size_t i = 0; i < arr.as_array().size(); ++i) {
      const toml::value& t = arr.as_array()[i];
      const std::string where = fmt::format("axis[{}]", i);
      if (!t.is_table()) bad(name, where, "not a table");
      check_keys(t, {"key", "name", "values", "range", "zip"}, name, where);
      Axis ax;
      if (!t.contains("key") || !t.at("key").is_string()) bad(name, where + ".key", "missing: the scene key path (a string)");
      ax.key = t.at("key").as_string().str;
      if (ax.key.empty() || ax.key.find('=') != std::string::npos) bad(name, where + ".key", "not a key path");
      if (!keys.insert(ax.key).second) bad(name, where + ".key", "\"" + ax.key + "\" is varied by two axes");
      if (t.contains("name")) {
        if (!t.at("name").is_string()) bad(name, where + ".name", "not a string");
        ax.name = t.at("name").as_string().str;
      } else {
        const auto dot = ax.key.rfind('.');
        ax.name = dot == std::string::npos ? ax.key : ax.key.substr(dot + 1);
        if (names.count(ax.name)) ax.name = sanitize(ax.key);
      }
      ax.name = sanitize(ax.name);
      if (!names.insert(ax.name).second) bad(name, where + ".name", "\"" + ax.name + "\" names two axes");
      if (t.contains("zip")) {
        if (!t.at("zip").is_string()) bad(name, where + ".zip", "not a string");
        ax.zip = t.at("zip").as_string().str;
      }
      const bool has_values = t.contains("values"), has_range = t.contains("range");
      if (has_values == has_range) bad(name, where, "give exactly one of values = [...] or range = {from, to, step|count}");
      if (has_values) {
        const toml::value& v = t.at("values");
        if (!v.is_array() || v.as_array().empty()) bad(name, where + ".values", "not a non-empty array", "a non-empty array");
        if (v.as_array().size() > static_cast<std::size_t>(kMaxCases))
          bad(name, where + ".values", fmt::format("{} values", v.as_array().size()),
              fmt::format("1 <= values <= {}: {}", kMaxCases, max_cases_text()), line_of(v));
        for (const auto& e : v.as_array()) ax.values.push_back(make_value(e, name, where + ".values"));
      } else {
        const toml::value& r = t.at("range");
        if (!r.is_table()) bad(name, where + ".range", "a table {from, to, step} or {from, to, count}");
        check_keys(r, {"from", "to", "step", "count"}, name, where + ".range");
        if (!r.contains("from") || !r.contains("to")) bad(name, where + ".range", "needs from and to");
        const double from = as_number(r.at("from"), name, where + ".range.from");
        const double to = as_number(r.at("to"), name, where + ".range.to");
        if (r.contains("step") == r.contains("count")) bad(name, where + ".range", "give exactly one of step or count");
        std::vector<double> xs;
        bool integers = false;
        const std::string allowed_count = fmt::format("1 <= values <= {}: {}", kMaxCases, max_cases_text());
        if (r.contains("step")) {
          const double step = as_number(r.at("step"), name, where + ".range.step");
          if (step == 0 || (to - from) / step < -1e-9)
            bad(name, where + ".range.step", format_number(step), "a step of the sign of to - from, not 0", line_of(r.at("step")));
          const double n = std::floor((to - from) / step + 1e-9) + 1;  // values, both ends included
          if (!(n >= 1 && n <= kMaxCases))
            bad(name, where + ".range", fmt::format("{} values from {} to {} in steps of {}", n, format_number(from),
                                                    format_number(to), format_number(step)),
                allowed_count, line_of(r));
          for (long k = 0; k < static_cast<long>(n); ++k) xs.push_back(round12(from + k * step));
          integers = r.at("from").is_integer() && r.at("to").is_integer() && r.at("step").is_integer();
        } else {
          const toml::value& cv = r.at("count");
          if (!cv.is_integer() || cv.as_integer() < 1 || cv.as_integer() > kMaxCases)
            bad(name, where + ".range.count", cv.is_integer() ? std::to_string(cv.as_integer()) : "not an integer",
                fmt::format("an integer, 1 <= count <= {}: {}", kMaxCases, max_cases_text()), line_of(cv));
          const long n = static_cast<long>(cv.as_integer());
          if (n == 1) xs.push_back(from);
          for (long k = 0; n > 1 && k < n; ++k) xs.push_back(round12(from + (to - from) * k / (n - 1)));
        }
        for (double x : xs)
          ax.values.push_back(make_value(integers ? toml::value(static_cast<toml::integer>(std::llround(x))) : toml::value(x),
                                         name, where + ".range"));
      }
      sp.axes.push_back(std::move(ax));
    }
  }
  // Replicas: the last axis, over pour.seed, each value poured on its own, so that the spread of a case's
  // results over its replicas is the spread over independent packings (issue 16: one realisation per
  // cell could not carry a verdict).
  if (root.contains("replicas")) {
    const toml::value& r = root.at("replicas");
    if (!r.is_integer() || r.as_integer() < 1 || r.as_integer() > kMaxReplicas)
      bad(name, "replicas", r.is_integer() ? std::to_string(r.as_integer()) : "not an integer",
          fmt::format("an integer, 1 <= replicas <= {}", kMaxReplicas), line_of(r));
    sp.replicas = static_cast<int>(r.as_integer());
    toml::integer seed0 = 1;
    if (root.contains("replica_seed")) {
      const toml::value& s0 = root.at("replica_seed");
      // The scene's pour.seed range [0, 2^62], less the replicas that follow the first.
      const toml::integer top = (toml::integer{1} << 62) - (sp.replicas - 1);
      if (!s0.is_integer() || s0.as_integer() < 0 || s0.as_integer() > top)
        bad(name, "replica_seed", s0.is_integer() ? std::to_string(s0.as_integer()) : "not an integer",
            fmt::format("an integer, 0 <= replica_seed <= 2^62 - (replicas - 1) = {}", top), line_of(s0));
      seed0 = s0.as_integer();
    }
    auto sets_seed = [](const std::vector<std::string>& sets) {
      return std::any_of(sets.begin(), sets.end(), [](const std::string& s) { return s.rfind("pour.seed=", 0) == 0; });
    };
    for (const Axis& a : sp.axes)
      if (a.key == "pour.seed") bad(name, "replicas", "an axis varies pour.seed too", "replicas or a pour.seed axis, not both");
    if (sets_seed(sp.sets)) bad(name, "replicas", "set gives pour.seed too", "replicas choose pour.seed themselves (replica_seed + k)");
    Axis ax;
    ax.key = "pour.seed";
    ax.name = "seed";
    ax.replica = true;
    for (const Axis& a : sp.axes)
      if (a.name == ax.name) bad(name, "replicas", "an axis is already named \"seed\"", "rename that axis");
    for (int k = 0; k < sp.replicas; ++k) ax.values.push_back(make_value(toml::value(seed0 + k), name, "replica_seed"));
    sp.axes.push_back(std::move(ax));
  } else if (root.contains("replica_seed")) {
    bad(name, "replica_seed", "given without replicas", "replicas = N beside it");
  }
  // Zip groups must agree in length.
  std::map<std::string, std::size_t> zip_len;
  for (const Axis& a : sp.axes) {
    if (a.zip.empty()) continue;
    auto [it, inserted] = zip_len.emplace(a.zip, a.values.size());
    if (!inserted && it->second != a.values.size())
      bad(name, "axis " + a.name, fmt::format("zip \"{}\" has axes of {} and {} values", a.zip, it->second, a.values.size()));
  }
  // The product of the dimensions (each axis, or each zip group once), bounded before anything expands.
  {
    double product = 1;
    std::string factors;
    std::set<std::string> zips_seen;
    for (std::size_t i = 0; i < sp.axes.size(); ++i) {
      const Axis& a = sp.axes[i];
      if (!a.zip.empty() && !zips_seen.insert(a.zip).second) continue;
      product *= static_cast<double>(a.values.size());
      factors += fmt::format("{}axis[{}] {} ({})", factors.empty() ? "" : " x ", i, a.name, a.values.size());
    }
    if (product > kMaxCases)
      bad(name, "axis", fmt::format("{:.0f} cases = {}", product, factors), max_cases_text());
  }

  if (root.contains("pour")) {
    const toml::value& p = root.at("pour");
    if (!p.is_table()) bad(name, "pour", "a table");
    check_keys(p, {"by", "set"}, name, "pour");
    sp.has_pour = true;
    if (p.contains("by")) {
      const toml::value& by = p.at("by");
      std::vector<toml::value> list;
      if (by.is_string()) list.push_back(by);
      else if (by.is_array()) list = std::vector<toml::value>(by.as_array().begin(), by.as_array().end());
      else bad(name, "pour.by", "an axis key or an array of them");
      for (const auto& e : list) {
        if (!e.is_string()) bad(name, "pour.by", "entries must be strings (axis keys or names)");
        const std::string k = e.as_string().str;
        auto it = std::find_if(sp.axes.begin(), sp.axes.end(), [&](const Axis& a) { return a.key == k || a.name == k; });
        if (it == sp.axes.end()) bad(name, "pour.by", "\"" + k + "\" is not an axis of this sweep");
        sp.pour.by.push_back(it->key);
      }
    }
    sp.pour.sets = read_sets(p, "set", name);
    if (sp.replicas > 0 && std::any_of(sp.pour.sets.begin(), sp.pour.sets.end(),
                                       [](const std::string& s) { return s.rfind("pour.seed=", 0) == 0; }))
      bad(name, "pour.set", "gives pour.seed, which the replicas choose", "replicas or pour.set's pour.seed, not both");
  }
  if (sp.replicas > 0) {  // every replica is poured: its own packing, whatever the base scene's run.packing
    sp.has_pour = true;
    if (std::find(sp.pour.by.begin(), sp.pour.by.end(), "pour.seed") == sp.pour.by.end()) sp.pour.by.push_back("pour.seed");
  }
  return sp;
}

Spec load_spec(const std::string& path) {
  const std::string text = read_toml_file(path, "a readable sweep file (TOML)");
  const fs::path dir = fs::absolute(fs::path(path)).parent_path();
  return parse_spec(text, path, dir.string());
}

std::vector<Case> expand(const Spec& spec, std::vector<PourJob>* pours) {
  // Dimensions: each axis alone, or each zip group (in the order of its first axis).
  std::vector<std::vector<std::size_t>> dims;
  std::map<std::string, std::size_t> zip_dim;
  for (std::size_t i = 0; i < spec.axes.size(); ++i) {
    const std::string& z = spec.axes[i].zip;
    if (!z.empty() && zip_dim.count(z)) {
      dims[zip_dim[z]].push_back(i);
      continue;
    }
    if (!z.empty()) zip_dim[z] = dims.size();
    dims.push_back({i});
  }
  std::size_t total = 1;
  for (const auto& d : dims) total *= spec.axes[d.front()].values.size();

  std::vector<Case> cases;
  std::vector<PourJob> jobs;
  std::map<std::string, int> job_of;
  std::set<std::string> used_names;
  std::vector<std::size_t> pick(spec.axes.size(), 0);
  for (std::size_t c = 0; c < total; ++c) {
    std::size_t rest = c;
    for (std::size_t d = dims.size(); d-- > 0;) {
      const std::size_t n = spec.axes[dims[d].front()].values.size();
      for (std::size_t a : dims[d]) pick[a] = rest % n;
      rest /= n;
    }
    Case k;
    k.index = static_cast<int>(c);
    k.sets = spec.sets;
    std::string name;
    for (std::size_t a = 0; a < spec.axes.size(); ++a) {
      const Axis& ax = spec.axes[a];
      const AxisValue& v = ax.values[pick[a]];
      k.params.emplace_back(ax.name, v);
      if (ax.replica) k.replica = static_cast<int>(pick[a]);
      k.sets.push_back(ax.key + "=" + v.toml);
      name += (name.empty() ? "" : "_") + ax.name + "-" + v.label;
    }
    if (name.empty()) name = "case";
    if (!used_names.insert(name).second) name += fmt::format("_{}", c);
    used_names.insert(name);
    k.name = name;
    if (spec.has_pour) {
      std::string label;
      std::vector<std::string> sets = spec.sets;
      for (const std::string& key : spec.pour.by) {
        for (std::size_t a = 0; a < spec.axes.size(); ++a) {
          if (spec.axes[a].key != key) continue;
          const AxisValue& v = spec.axes[a].values[pick[a]];
          label += (label.empty() ? "" : "_") + spec.axes[a].name + "-" + v.label;
          sets.push_back(key + "=" + v.toml);
        }
      }
      if (label.empty()) label = "shared";
      auto it = job_of.find(label);
      if (it == job_of.end()) {
        for (const auto& s : spec.pour.sets) sets.push_back(s);
        it = job_of.emplace(label, static_cast<int>(jobs.size())).first;
        jobs.push_back(PourJob{label, sets});
      }
      k.packing = it->second;
      k.packing_name = label;
    }
    cases.push_back(std::move(k));
  }
  if (pours) *pours = std::move(jobs);
  return cases;
}

void validate(const Spec& spec, const std::vector<Case>& cases, const std::vector<PourJob>& pours) {
  auto check = [&](const std::string& what, const std::vector<std::string>& sets) {
    try {
      (void)load_scene(spec.scene, sets);
    } catch (const SceneError& e) {
      throw SceneError(spec.path, 0, what, e.what(), "");
    }
  };
  for (const PourJob& p : pours) check("pour " + p.name, p.sets);
  for (const Case& c : cases) check("case " + c.name, c.sets);
}

}  // namespace sievedem::sweep
