#include "procedure/sweep.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>
#include <toml.hpp>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "io/folder_lock.hpp"
#include "io/hdf5_util.hpp"
#include "scene/scene.hpp"
#include "core/errors.hpp"
#include "io/text_output.hpp"
#include "procedure/compare.hpp"  // lsq_slope

extern char** environ;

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

// Minimal reader of the flat summary.json the run writes: the text after "key": up to , or newline.
std::string json_field(const std::string& text, const std::string& key) {
  const std::string pat = "\"" + key + "\":";
  const auto p = text.find(pat);
  if (p == std::string::npos) return {};
  std::size_t b = p + pat.size();
  while (b < text.size() && text[b] == ' ') ++b;
  if (b < text.size() && text[b] == '"') {
    std::string out;
    for (std::size_t i = b + 1; i < text.size() && text[i] != '"'; ++i) {
      if (text[i] == '\\' && i + 1 < text.size()) ++i;
      out += text[i];
    }
    return out;
  }
  std::size_t e = b;
  while (e < text.size() && text[e] != ',' && text[e] != '\n' && text[e] != '}') ++e;
  return text.substr(b, e - b);
}

double json_number(const std::string& text, const std::string& key) {
  const std::string s = json_field(text, key);
  if (s.empty() || s == "null") return std::numeric_limits<double>::quiet_NaN();
  try {
    return std::stod(s);
  } catch (...) {
    return std::numeric_limits<double>::quiet_NaN();
  }
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// Through a temporary, fsync and rename; a short write (a full disk) is an error and leaves the old file.
void write_text_atomically(const std::string& path, const std::string& text) { write_file_atomically(path, text); }

// What a case or pour was run with: its command line after the binary, with the sweep's output
// folder written as <out> (the folder may move), and the base scene's text. Recorded beside the
// results, so that a sweep run again into the same folder reuses a result only if it would be the
// same run, and refuses (rather than mixes in or overwrites) results of other settings.
constexpr const char* kRecipeFile = "sweep-recipe.txt";

std::string recipe_of(const std::vector<std::string>& cmd, const fs::path& out, const std::string& scene_text) {
  std::string r;
  const std::string prefix = out.string();
  for (std::size_t k = 1; k < cmd.size(); ++k) {
    std::string a = cmd[k];
    for (std::size_t at = a.find(prefix); at != std::string::npos; at = a.find(prefix, at + 5))
      a.replace(at, prefix.size(), "<out>");
    r += a + "\n";
  }
  return r + "--- base scene\n" + scene_text;
}

// A result folder that holds a result is reused only when its recipe is this run's.
void require_same_recipe(const fs::path& dir, const std::string& recipe, const char* what) {
  const std::string recorded = read_text((dir / kRecipeFile).string());
  if (recorded == recipe) return;
  throw std::runtime_error(fmt::format(
      "{}: this {} was run {} (recorded in {}): its result is not reused or overwritten; give the sweep a "
      "new -o folder, or remove {} to run it again",
      dir.string(), what, recorded.empty() ? "by an older sievedem that recorded no settings" : "with other settings",
      kRecipeFile, dir.string()));
}

// Waits (up to `patience`) until no process holds dir's lock: the cases of a sweep that was killed a
// moment ago are dying (PR_SET_PDEATHSIG) and release their folders as they go. The pid of a holder that
// stays is returned (0: the folder is free).
pid_t wait_for_free_folder(const fs::path& dir, std::chrono::milliseconds patience = std::chrono::seconds(10)) {
  const auto until = std::chrono::steady_clock::now() + patience;
  for (;;) {
    pid_t holder = 0;
    if (io::FolderLock::try_acquire(dir.string(), &holder)) return 0;  // released at once: the case takes it
    if (std::chrono::steady_clock::now() > until) return holder > 0 ? holder : -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

struct Series {
  std::vector<double> time, holdup, remaining, mass;
};

Series read_series(const std::string& path) {
  Series s;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line)) return s;
  std::vector<std::string> head;
  {
    std::stringstream hs(line);
    std::string c;
    while (std::getline(hs, c, ',')) head.push_back(c);
  }
  auto col = [&](const std::string& name) {
    for (std::size_t i = 0; i < head.size(); ++i)
      if (head[i] == name || head[i].rfind(name + " [", 0) == 0) return static_cast<int>(i);
    return -1;
  };
  const int ct = col("time"), ch = col("mass_holdup"), cr = col("mass_holdup_remaining"), cm = col("mass_on_sieve");
  if (ct < 0 || cr < 0) return s;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::vector<double> v;
    std::stringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) {
      try {
        v.push_back(std::stod(c));
      } catch (...) {
        v.push_back(std::numeric_limits<double>::quiet_NaN());
      }
    }
    auto at = [&](int k) { return k >= 0 && k < static_cast<int>(v.size()) ? v[k] : std::numeric_limits<double>::quiet_NaN(); };
    s.time.push_back(at(ct));
    s.holdup.push_back(at(ch));
    s.remaining.push_back(at(cr));
    s.mass.push_back(at(cm));
  }
  return s;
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
  toml::value root;
  // The scene reader's checks first (fuzz_sweep): toml11 read past its buffer on invalid UTF-8 and
  // overflowed its stack on 5 000 nested '[' (fuzz/regressions/fuzz_sweep/).
  try {
    check_toml_text(text, name, "(file)");
    check_toml_limits(text, name, "(file)");
  } catch (const SceneError& e) {
    throw std::invalid_argument(e.what());
  }
  try {
    std::istringstream in(text);
    root = toml::parse(in, name);
  } catch (const std::exception& e) {
    bad(name, "(file)", std::string("TOML syntax error: ") + e.what());
  }
  check_keys(root, {"scene", "name", "set", "command", "axis", "pour"}, name, "");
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

namespace {

// Least-squares slope of m against t over samples 0..last; rate = −slope.
FlowFit fit_window(const std::vector<double>& t, const std::vector<double>& m, std::size_t last, bool dropped) {
  FlowFit f;
  f.samples = static_cast<int>(last + 1);
  f.t0 = t[0];
  f.t1 = t[last];
  // All t equal gives 0/0 = NaN: no rate.
  f.rate = dropped ? -lsq_slope(t, m, 0, last) : 0.0;
  return f;
}

// Window 0..first sample with m <= target (at least two samples), or the whole series.
std::size_t window_end(const std::vector<double>& m, std::size_t n, double target) {
  for (std::size_t i = 0; i < n; ++i)
    if (m[i] <= target) return std::max<std::size_t>(i, 1);
  return n - 1;
}

}  // namespace

FlowFit linear_region_rate(const std::vector<double>& t, const std::vector<double>& m) {
  const std::size_t n = std::min(t.size(), m.size());
  if (n < 2) return FlowFit{};
  const bool dropped = m.front() - m[n - 1] > 1e-12;
  return fit_window(t, m, window_end(m, n, 0.5 * m.front()), dropped);
}

FlowFit half_drop_rate(const std::vector<double>& t, const std::vector<double>& m) {
  const std::size_t n = std::min(t.size(), m.size());
  if (n < 2) return FlowFit{};
  const double drop = m.front() - m[n - 1];
  const bool dropped = drop > 1e-12;
  return fit_window(t, m, dropped ? window_end(m, n, m.front() - 0.5 * drop) : n - 1, dropped);
}

double time_to_fraction(const std::vector<double>& t, const std::vector<double>& m, double fraction) {
  const std::size_t n = std::min(t.size(), m.size());
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  const double target = fraction * m.front();
  if (m.front() <= target) return t.front();
  for (std::size_t i = 1; i < n; ++i)
    if (m[i] <= target) {
      const double a = m[i - 1], b = m[i];
      return a == b ? t[i] : t[i - 1] + (t[i] - t[i - 1]) * (a - target) / (a - b);
    }
  return std::numeric_limits<double>::quiet_NaN();
}

bool case_complete(const std::string& dir) {
  const std::string text = read_text(dir + "/summary.json");
  if (text.empty()) return false;
  return json_field(text, "interrupted") != "yes";
}

CaseResult analyse_case(const std::string& dir) {
  CaseResult r;
  const std::string code = read_text(dir + "/sweep-exit");
  if (!code.empty()) {
    try {
      r.exit_code = std::stoi(code);
    } catch (...) {
    }
  }
  const std::string text = read_text(dir + "/summary.json");
  if (text.empty()) {
    r.status = r.exit_code > 0 ? "failed" : (r.exit_code == 0 ? "failed" : "missing");
    return r;
  }
  r.status = json_field(text, "interrupted") == "yes" ? "interrupted" : "complete";
  if (r.status == "complete" && r.exit_code < 0) r.exit_code = 0;
  r.holdup_start = json_number(text, "mass_holdup_start");
  r.holdup_end = json_number(text, "mass_holdup_end");
  r.wall_seconds = json_number(text, "wall_seconds");
  r.simulated_seconds = json_number(text, "simulated_seconds");
  r.steps = json_number(text, "steps");
  r.dt = json_number(text, "dt");
  const Series s = read_series(dir + "/series.csv");
  if (!s.time.empty()) {
    r.flow = linear_region_rate(s.time, s.remaining);
    r.flow_half_drop = half_drop_rate(s.time, s.remaining).rate;
    r.t_half = time_to_fraction(s.time, s.remaining, 0.5);
    // kg per unit of m_t, from the first row (mass_on_sieve / mass_holdup).
    if (!s.mass.empty() && s.holdup.front() > 0 && std::isfinite(s.mass.front()))
      r.flow_kg_s = r.flow.rate * s.mass.front() / s.holdup.front();
  }
  return r;
}

void write_index(const std::string& out, const Spec& spec, const std::vector<Case>& cases,
                 const std::vector<CaseResult>& results) {
  const std::vector<std::pair<std::string, std::string>> numeric = {
      {"holdup_start", "1"}, {"holdup_end", "1"},        {"flow_rate", "1/s"},        {"flow_rate_kg_s", "kg/s"},
      {"fit_t0", "s"},       {"fit_t1", "s"},            {"fit_samples", "1"},        {"t_half", "s"},
      {"wall_seconds", "s"}, {"simulated_seconds", "s"}, {"steps", "1"},              {"dt", "s"},
      {"exit_code", "1"},    {"flow_rate_half_drop", "1/s"}};
  auto value = [](const CaseResult& r, std::size_t k) -> double {
    switch (k) {
      case 0: return r.holdup_start;
      case 1: return r.holdup_end;
      case 2: return r.flow.rate;
      case 3: return r.flow_kg_s;
      case 4: return r.flow.t0;
      case 5: return r.flow.t1;
      case 6: return r.flow.samples;
      case 7: return r.t_half;
      case 8: return r.wall_seconds;
      case 9: return r.simulated_seconds;
      case 10: return r.steps;
      case 11: return r.dt;
      case 12: return r.exit_code;
      default: return r.flow_half_drop;
    }
  };
  auto num = [](double x) { return std::isfinite(x) ? fmt::format("{}", x) : std::string("nan"); };

  // CSV: one row per case.
  std::string csv = "index [1],name,status";
  for (const Axis& a : spec.axes) csv += "," + a.name;
  csv += ",packing";
  for (const auto& [n, u] : numeric) csv += fmt::format(",{} [{}]", n, u);
  csv += "\n";
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    const CaseResult& r = results[i];
    csv += fmt::format("{},{},{}", c.index, c.name, r.status);
    for (const auto& p : c.params) {
      std::string v = p.second.toml;
      if (v.find_first_of(",\"\n") != std::string::npos) {
        std::string q = "\"";
        for (char ch : v) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
        v = q + "\"";
      }
      csv += "," + v;
    }
    csv += ",";
    csv += c.packing_name;
    for (std::size_t k = 0; k < numeric.size(); ++k) csv += "," + num(value(r, k));
    csv += "\n";
  }
  write_text_atomically(out + "/index.csv", csv);

  // HDF5: /cases/<column> datasets, axis datasets carry their scene key.
  const std::string path = out + "/index.h5";
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  try {
    io::File f = io::create_file(tmp);
    io::write_string_attribute(f.get(), "sweep", spec.name, tmp);
    io::write_string_attribute(f.get(), "scene", spec.scene, tmp);
    io::write_string_dataset(f.get(), "sweep_file", read_text(spec.path), tmp);
    io::Group g = io::create_group(f.get(), "cases", tmp);
    const hsize_t n = cases.size();
    auto write_strings = [&](const std::string& name, const std::vector<std::string>& v) {
      io::Datatype type(io::check(H5Tcopy(H5T_C_S1), "H5Tcopy", tmp));
      io::check(H5Tset_size(type.get(), H5T_VARIABLE), "H5Tset_size", tmp);
      io::check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "H5Tset_cset", tmp);
      io::Dataspace space(io::check(H5Screate_simple(1, &n, nullptr), "H5Screate_simple", tmp));
      io::Dataset d(io::check(H5Dcreate2(g.get(), name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                              "H5Dcreate2", tmp));
      std::vector<const char*> ptr;
      for (const auto& s : v) ptr.push_back(s.c_str());
      if (n > 0) io::check(H5Dwrite(d.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, ptr.data()), "H5Dwrite", tmp);
      return d;
    };
    const std::vector<hsize_t> dims = {n};
    {
      std::vector<int64_t> idx;
      for (const Case& c : cases) idx.push_back(c.index);
      io::write_int64_array(g.get(), "index", dims, idx.data(), tmp);
      std::vector<std::string> names, status, packing;
      for (std::size_t i = 0; i < cases.size(); ++i) {
        names.push_back(cases[i].name);
        status.push_back(results[i].status);
        packing.push_back(cases[i].packing_name);
      }
      write_strings("name", names);
      write_strings("status", status);
      write_strings("packing", packing);
    }
    for (std::size_t a = 0; a < spec.axes.size(); ++a) {
      const Axis& ax = spec.axes[a];
      const bool numeric_axis = std::all_of(ax.values.begin(), ax.values.end(), [](const AxisValue& v) { return !std::isnan(v.number); });
      if (numeric_axis) {
        std::vector<double> v;
        for (const Case& c : cases) v.push_back(c.params[a].second.number);
        io::Dataset d = io::write_double_array(g.get(), ax.name, dims, v.data(), tmp);
        io::write_string_attribute(d.get(), "key", ax.key, tmp);
      } else {
        std::vector<std::string> v;
        for (const Case& c : cases) v.push_back(c.params[a].second.toml);
        io::Dataset d = write_strings(ax.name, v);
        io::write_string_attribute(d.get(), "key", ax.key, tmp);
      }
    }
    for (std::size_t k = 0; k < numeric.size(); ++k) {
      std::vector<double> v;
      for (const CaseResult& r : results) v.push_back(value(r, k));
      io::Dataset d = io::write_double_array(g.get(), numeric[k].first, dims, v.data(), tmp);
      io::write_string_attribute(d.get(), "units", numeric[k].second, tmp);
    }
    io::write_string_attribute(g.get(), "flow_rate",
                               "least-squares slope (negated) of mass_holdup_remaining over [fit_t0, fit_t1]: from the "
                               "first sample to the first one at or below half the initial hold-up (the whole run if "
                               "it never gets there); flow_rate_half_drop: the same up to half of the run's own drop",
                               tmp);
    g.close("H5Gclose", tmp);
    f.close("H5Fclose", tmp);
  } catch (...) {  // a full disk, say: no half index.h5 is left beside the old one
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, path);
}

std::vector<int> run_processes(const std::vector<std::vector<std::string>>& commands,
                               const std::vector<std::string>& logs, int jobs,
                               const std::function<void(std::size_t, int)>& on_exit, const volatile bool* stop) {
  std::vector<int> codes(commands.size(), -1);
  jobs = std::max(1, jobs);
  // The children's environment: ours without the MPI launcher's variables (a case is not an MPI rank).
  std::vector<std::string> env_store;
  for (char** e = environ; e && *e; ++e) {
    const std::string s = *e;
    if (s.rfind("OMPI_", 0) == 0 || s.rfind("PMIX_", 0) == 0 || s.rfind("PMI_", 0) == 0) continue;
    env_store.push_back(s);
  }
  std::vector<char*> envp;
  for (auto& s : env_store) envp.push_back(s.data());
  envp.push_back(nullptr);

  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  bool stopping = false;
  while (next < commands.size() || !running.empty()) {
    if (stop && *stop && !stopping) {
      stopping = true;
      for (const auto& [pid, i] : running) ::kill(pid, SIGTERM);
    }
    while (!stopping && next < commands.size() && static_cast<int>(running.size()) < jobs) {
      const std::size_t i = next++;
      std::vector<std::string> args = commands[i];
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      const std::string log = i < logs.size() ? logs[i] : "/dev/null";
      const pid_t parent = ::getpid();
      // fork + exec (not posix_spawn): the child must die with this process. Only async-signal-safe
      // calls between fork and exec; everything they use is prepared above.
      const pid_t pid = ::fork();
      if (pid == 0) {
        // A sweep killed by SIGKILL takes its cases with it: a resumed sweep must not find them still
        // writing into the folders it starts them in again. getppid() after prctl closes the race
        // with a parent that died before the prctl.
        if (::prctl(PR_SET_PDEATHSIG, SIGKILL) != 0 || ::getppid() != parent) ::_exit(128 + SIGKILL);
        const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int in = ::open("/dev/null", O_RDONLY);
        if (out < 0 || in < 0 || ::dup2(out, 1) < 0 || ::dup2(out, 2) < 0 || ::dup2(in, 0) < 0) ::_exit(127);
        if (out > 2) ::close(out);
        if (in > 2) ::close(in);
        ::execve(argv[0], argv.data(), envp.data());
        ::_exit(127);
      }
      if (pid < 0) {
        codes[i] = 127;
        if (on_exit) on_exit(i, 127);
        continue;
      }
      running.emplace(pid, i);
    }
    if (stopping && next < commands.size()) next = commands.size();  // the rest stay -1 (not run)
    if (running.empty()) break;
    bool reaped = false;
    for (auto it = running.begin(); it != running.end();) {
      int status = 0;
      const pid_t r = ::waitpid(it->first, &status, WNOHANG);
      if (r == it->first) {
        const int code = WIFEXITED(status) ? WEXITSTATUS(status) : (WIFSIGNALED(status) ? 128 + WTERMSIG(status) : 1);
        codes[it->second] = code;
        if (on_exit) on_exit(it->second, code);
        it = running.erase(it);
        reaped = true;
      } else {
        ++it;
      }
    }
    if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return codes;
}

Summary run(const Spec& spec, const Options& opt) {
  const auto t_start = std::chrono::steady_clock::now();
  auto log = [&](const std::string& s) {
    if (opt.log) opt.log(s);
  };
  // /proc/self/exe itself (not the path it links to): the children run this very image even when the
  // file has been rebuilt (replaced) while the sweep runs.
  const std::string binary = !opt.binary.empty() ? opt.binary
                             : opt.dry_run      ? fs::read_symlink("/proc/self/exe").string()
                                                : std::string("/proc/self/exe");
  const fs::path out = fs::absolute(opt.out);
  std::vector<PourJob> pours;
  const std::vector<Case> cases = expand(spec, &pours);
  // Every case's scene is read before any folder is made: bad input leaves nothing behind.
  validate(spec, cases, pours);
  Summary sum;
  sum.cases = static_cast<int>(cases.size());
  const bool mine_all = opt.ranks <= 1;
  auto mine = [&](std::size_t i) { return mine_all || static_cast<int>(i % opt.ranks) == opt.rank; };

  io::FolderLock sweep_lock;  // one sweep per folder (per rank set: ranks share the folder)
  if (!opt.dry_run) {
    fs::create_directories(out / "cases");
    if (opt.ranks <= 1) sweep_lock = io::FolderLock::acquire(out.string());
    if (opt.rank == 0) {
      const std::string text = read_text(spec.path);
      if (!text.empty()) write_text_atomically((out / "sweep.toml").string(), text);
    }
  }
  const std::vector<std::string> quiet = {"--no-plot", "--progress", "none"};
  const std::string scene_text = read_text(spec.scene);
  std::vector<std::string> packing_path(pours.size());
  for (std::size_t j = 0; j < pours.size(); ++j)
    packing_path[j] = (out / "packings" / pours[j].name / "packing.csv").string();
  auto pour_command = [&](std::size_t j) {
    std::vector<std::string> c = {binary, "pour", spec.scene, "-o", (out / "packings" / pours[j].name).string()};
    for (const auto& s : pours[j].sets) c.insert(c.end(), {"--set", s});
    c.insert(c.end(), quiet.begin(), quiet.end());
    c.insert(c.end(), opt.extra_args.begin(), opt.extra_args.end());
    return c;
  };
  auto case_command = [&](std::size_t i) {
    const Case& c = cases[i];
    std::vector<std::string> cmd = {binary, spec.command, spec.scene, "-o", (out / "cases" / c.name).string()};
    for (const auto& s : c.sets) cmd.insert(cmd.end(), {"--set", s});
    if (c.packing >= 0) {
      const std::string& p = packing_path[c.packing];
      if (spec.command == "shake") cmd.insert(cmd.end(), {"--from", p});
      else cmd.insert(cmd.end(), {"--set", "run.packing=\"" + p + "\""});
    }
    cmd.insert(cmd.end(), quiet.begin(), quiet.end());
    cmd.insert(cmd.end(), opt.extra_args.begin(), opt.extra_args.end());
    return cmd;
  };
  // 0. Results already in the folder are this sweep's own, or nothing runs (every rank checks all,
  // before any barrier, so that all refuse alike).
  for (std::size_t j = 0; j < pours.size(); ++j)
    if (fs::exists(packing_path[j]))
      require_same_recipe(out / "packings" / pours[j].name, recipe_of(pour_command(j), out, scene_text), "pour");
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const fs::path dir = out / "cases" / cases[i].name;
    if (case_complete(dir.string())) require_same_recipe(dir, recipe_of(case_command(i), out, scene_text), "case");
  }

  // 1. Shared packings, one pour per distinct value (round-robin over the ranks as well).
  {
    std::vector<std::vector<std::string>> cmds;
    std::vector<std::string> logs;
    std::vector<std::size_t> which;
    for (std::size_t j = 0; j < pours.size(); ++j) {
      if (fs::exists(packing_path[j]) || !mine(j)) continue;
      const fs::path tmp = out / "packings" / (pours[j].name + ".partial");
      std::vector<std::string> c = pour_command(j);
      const std::string recipe = recipe_of(c, out, scene_text);
      c[4] = tmp.string();  // poured into a partial folder, renamed when complete
      if (opt.dry_run) {
        std::string line;
        for (const auto& a : c) line += (line.empty() ? "" : " ") + a;
        log("pour: " + line);
        continue;
      }
      fs::create_directories(tmp);
      if (const pid_t holder = wait_for_free_folder(tmp)) {
        log(fmt::format("pour {}: not run: {} is in use by another sievedem (pid {})", pours[j].name, tmp.string(), holder));
        continue;
      }
      write_text_atomically((tmp / kRecipeFile).string(), recipe);
      cmds.push_back(c);
      logs.push_back((tmp / "sweep.log").string());
      which.push_back(j);
    }
    if (!cmds.empty()) {
      log(fmt::format("pouring {} packing(s), {} at a time", cmds.size(), opt.jobs));
      run_processes(cmds, logs, opt.jobs, [&](std::size_t k, int code) {
        const std::size_t j = which[k];
        const fs::path tmp = out / "packings" / (pours[j].name + ".partial");
        const fs::path dir = out / "packings" / pours[j].name;
        if (code == 0 && fs::exists(tmp / "packing.csv")) {
          std::error_code ec;
          fs::remove_all(dir, ec);
          fs::rename(tmp, dir);
          log(fmt::format("pour {}: done", pours[j].name));
        } else {
          log(fmt::format("pour {}: FAILED (exit {}; see {}/sweep.log)", pours[j].name, code, tmp.string()));
        }
      }, opt.stop);
    }
  }
  if (opt.barrier) opt.barrier();

  // 2. The cases of this rank that are not complete yet.
  {
    std::vector<std::vector<std::string>> cmds;
    std::vector<std::string> logs;
    std::vector<std::size_t> which;
    for (std::size_t i = 0; i < cases.size(); ++i) {
      if (!mine(i)) continue;
      const Case& c = cases[i];
      const fs::path dir = out / "cases" / c.name;
      if (case_complete(dir.string())) {  // checked above: run with the same settings
        ++sum.skipped;
        continue;
      }
      if (c.packing >= 0 && !opt.dry_run && !fs::exists(packing_path[c.packing])) {
        fs::create_directories(dir);
        write_text_atomically((dir / "sweep-exit").string(), "1\n");
        log(fmt::format("case {}: not run (its packing {} failed)", c.name, pours[c.packing].name));
        ++sum.failed;
        continue;
      }
      const std::vector<std::string> cmd = case_command(i);
      const std::string recipe = recipe_of(cmd, out, scene_text);
      if (opt.dry_run) {
        std::string line;
        for (const auto& a : cmd) line += (line.empty() ? "" : " ") + a;
        log(fmt::format("case {}: {}", c.name, line));
        continue;
      }
      fs::create_directories(dir);
      if (const pid_t holder = wait_for_free_folder(dir)) {
        log(fmt::format("case {}: not run: {} is in use by another sievedem (pid {})", c.name, dir.string(), holder));
        ++sum.failed;
        continue;
      }
      std::error_code ec;
      fs::remove(dir / "sweep-exit", ec);
      write_text_atomically((dir / kRecipeFile).string(), recipe);
      cmds.push_back(cmd);
      logs.push_back((dir / "sweep.log").string());
      which.push_back(i);
    }
    if (sum.skipped > 0) log(fmt::format("{} case(s) already complete, skipped", sum.skipped));
    if (!cmds.empty()) {
      log(fmt::format("running {} case(s), {} at a time{}", cmds.size(), opt.jobs,
                      opt.ranks > 1 ? fmt::format(" (rank {} of {})", opt.rank, opt.ranks) : std::string()));
      std::size_t done = 0;
      run_processes(cmds, logs, opt.jobs, [&](std::size_t k, int code) {
        const Case& c = cases[which[k]];
        const fs::path dir = out / "cases" / c.name;
        write_text_atomically((dir / "sweep-exit").string(), fmt::format("{}\n", code));
        ++done;
        const bool ok = code == 0 && case_complete(dir.string());
        if (ok) ++sum.ran;
        else ++sum.failed;
        log(fmt::format("[{}/{}] {}: {}", done, cmds.size(), c.name,
                        ok                        ? std::string("done")
                        : (opt.stop && *opt.stop) ? std::string("stopped (run the sweep again to resume)")
                                                  : fmt::format("FAILED (exit {}; see {}/sweep.log)", code, dir.string())));
      }, opt.stop);
    }
  }
  if (opt.barrier) opt.barrier();

  // 3. The index, from what is on disk (every rank's cases), written by rank 0.
  if (opt.rank == 0 && !opt.dry_run) {
    std::vector<CaseResult> results;
    for (const Case& c : cases) results.push_back(analyse_case((out / "cases" / c.name).string()));
    write_index(out.string(), spec, cases, results);
    int bad_cases = 0;
    for (const auto& r : results) bad_cases += r.status != "complete";
    sum.failed = bad_cases;
    log(fmt::format("index: {}/index.csv and {}/index.h5 ({} case(s), {} not complete)", out.string(), out.string(),
                    cases.size(), bad_cases));
  }
  sum.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return sum;
}

}  // namespace sievedem::sweep
