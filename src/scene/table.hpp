// The TOML table validator every scene reader uses: typed getters that check a value's type and
// unit range, refusal of unknown keys with the nearest valid name, and the file and line of each key
// read (Scene::key_lines) for checks made after reading.
#pragma once
#include <toml.hpp>

#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/errors.hpp"
#include "core/state.hpp"

namespace sievedem {

// The nearest of `valid` to `key` by edit distance, or "" when none is close.
std::string nearest_name(const std::string& key, const std::vector<std::string>& valid);

namespace reading {

// The text a value was parsed from, when it was (a number as written: 1e400, not 1.79769e+308).
const toml::detail::region* region_of(const toml::value& v);
// A value as a message shows it: a number as written, "a table", "an array of N" for a long array.
std::string show(const toml::value& v);
// The line a value starts on; 0 for a value from --set (one line of its own) or one made by the
// program (no source).
int line_of(const toml::value& v);
// The file a value came from: `file`, or "--set key" for a value given by --set.
std::string file_of(const toml::value& v, const std::string& file);
// A float literal beyond the range of a double (toml11 reads 1e400 as the largest double and 1e-400
// as 0): refused as out of range, showing the text as written.
bool beyond_double(const toml::value& v);
extern const char* const kBeyondDouble;

struct Range {
  double lo = -HUGE_VAL, hi = HUGE_VAL;
  bool lo_open = false, hi_open = false;
  std::string unit;
  bool contains(double x) const {
    if (!std::isfinite(x)) return false;
    if (lo_open ? !(x > lo) : !(x >= lo)) return false;
    if (hi_open ? !(x < hi) : !(x <= hi)) return false;
    return true;
  }
  std::string text() const {
    std::ostringstream os;
    os.precision(6);
    if (std::isfinite(lo)) os << lo << (lo_open ? " < " : " <= ");
    os << "value";
    if (std::isfinite(hi)) os << (hi_open ? " < " : " <= ") << hi;
    if (!unit.empty()) os << " (" << unit << ")";
    return os.str();
  }
};
inline Range nonnegative(const std::string& unit) { return {0, HUGE_VAL, false, false, unit}; }
inline Range between(double lo, double hi, const std::string& unit, bool lo_open = false, bool hi_open = false) {
  return {lo, hi, lo_open, hi_open, unit};
}

// A table being read: remembers which keys were used, so the rest can be refused by name.
class Table {
 public:
  using KeyLines = std::map<std::string, std::pair<std::string, int>>;
  Table(const toml::value& v, std::string path, std::string file, KeyLines* lines = nullptr)
      : v_(v), path_(std::move(path)), file_(std::move(file)), lines_(lines) {}

  const std::string& file() const { return file_; }
  std::string key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  bool has(const std::string& k) const { return v_.as_table().count(k) > 0; }
  const toml::value& raw(const std::string& k) {
    used_.insert(k);
    const toml::value& x = v_.as_table().at(k);
    if (lines_ && path_.rfind("particle[", 0) != 0) (*lines_)[key(k)] = {file_of(x), line_of(x)};
    return x;
  }
  [[noreturn]] void fail(const std::string& k, const std::string& found, const std::string& allowed) const {
    const int line = has(k) ? line_of(v_.as_table().at(k)) : line_of(v_);
    throw SceneError(has(k) ? file_of(v_.as_table().at(k)) : file_, line, key(k), found, allowed);
  }
  [[noreturn]] void fail_missing(const std::string& k, const std::string& allowed) const {
    throw SceneError(file_, line_of(v_), key(k), "missing", allowed);
  }

  double number(const std::string& k, const Range& r) {
    if (!has(k)) fail_missing(k, r.text());
    const toml::value& x = raw(k);
    double d;
    if (x.is_floating()) d = x.as_floating();
    else if (x.is_integer()) d = static_cast<double>(x.as_integer());
    else fail(k, show(x) + " is not a number", r.text());
    if (beyond_double(x)) fail(k, show(x) + kBeyondDouble, r.text());
    if (!r.contains(d)) fail(k, show(x), r.text());
    return d;
  }
  double number(const std::string& k, const Range& r, double fallback) {
    return has(k) ? number(k, r) : fallback;
  }
  long integer(const std::string& k, long lo, long hi) {
    const std::string allowed = "integer " + std::to_string(lo) + " <= value <= " + std::to_string(hi);
    if (!has(k)) fail_missing(k, allowed);
    const toml::value& x = raw(k);
    if (!x.is_integer()) fail(k, show(x) + " is not an integer", allowed);
    const long i = static_cast<long>(x.as_integer());
    if (i < lo || i > hi) fail(k, show(x), allowed);
    return i;
  }
  long integer(const std::string& k, long lo, long hi, long fallback) {
    return has(k) ? integer(k, lo, hi) : fallback;
  }
  bool boolean(const std::string& k, bool fallback) {
    if (!has(k)) return fallback;
    const toml::value& x = raw(k);
    if (!x.is_boolean()) fail(k, show(x) + " is not a boolean", "true or false");
    return x.as_boolean();
  }
  std::string string(const std::string& k, const std::string& allowed) {
    if (!has(k)) fail_missing(k, allowed);
    const toml::value& x = raw(k);
    if (!x.is_string()) fail(k, show(x) + " is not a string", allowed);
    return x.as_string().str;
  }
  std::string string(const std::string& k, const std::string& allowed, const std::string& fallback) {
    return has(k) ? string(k, allowed) : fallback;
  }
  template <class E>
  E choice(const std::string& k, const std::vector<std::pair<std::string, E>>& options, E fallback) {
    if (!has(k)) return fallback;
    std::string allowed;
    for (const auto& o : options) allowed += (allowed.empty() ? "" : " | ") + ("\"" + o.first + "\"");
    const std::string s = string(k, allowed);
    for (const auto& o : options)
      if (o.first == s) return o.second;
    fail(k, "\"" + s + "\"", allowed);
  }
  Vec3 vec3(const std::string& k, const Range& r) {
    const std::string allowed = "array of 3 numbers, each " + r.text();
    if (!has(k)) fail_missing(k, allowed);
    const toml::value& x = raw(k);
    if (!x.is_array() || x.as_array().size() != 3) fail(k, show(x), allowed);
    Vec3 out;
    for (int c = 0; c < 3; ++c) {
      const toml::value& e = x.as_array()[c];
      if (e.is_floating()) out[c] = e.as_floating();
      else if (e.is_integer()) out[c] = static_cast<double>(e.as_integer());
      else fail(k, show(x), allowed);
      if (beyond_double(e)) fail(k, show(e) + kBeyondDouble, allowed);
      if (!r.contains(out[c])) fail(k, show(x), allowed);
    }
    return out;
  }
  Vec3 vec3(const std::string& k, const Range& r, const Vec3& fallback) {
    return has(k) ? vec3(k, r) : fallback;
  }
  Table table(const std::string& k) {
    const toml::value& x = raw(k);
    if (!x.is_table()) fail(k, show(x) + " is not a table", "a table");
    return Table(x, key(k), file_, lines_);
  }
  std::vector<Table> tables(const std::string& k) {
    std::vector<Table> out;
    if (!has(k)) return out;
    const toml::value& x = raw(k);
    if (!x.is_array()) fail(k, show(x), "an array of tables ([[" + k + "]])");
    const auto& a = x.as_array();
    for (std::size_t i = 0; i < a.size(); ++i) {
      // An element names its own source: `--set material.0=5` is the --set's fault, not the file's.
      if (!a[i].is_table())
        throw SceneError(file_of(a[i]), line_of(a[i]), key(k) + "[" + std::to_string(i) + "]",
                         show(a[i]) + " is not a table", "an array of tables ([[" + k + "]])");
      out.emplace_back(a[i], key(k) + "[" + std::to_string(i) + "]", file_, lines_);
    }
    return out;
  }
  // A value given by --set names "--set" as its file, not the scene file.
  std::string file_of(const toml::value& v) const { return reading::file_of(v, file_); }
  // Refuses keys that are not in `valid`, before any is read: a misspelt required key is reported
  // as the misspelling (with the nearest valid name), not as a missing key.
  void refuse_unknown(const std::vector<std::string>& valid) const {
    for (const auto& kv : v_.as_table())
      if (std::find(valid.begin(), valid.end(), kv.first) == valid.end()) unknown(kv.first, valid);
  }
  // Refuses keys nobody read, suggesting the nearest valid one.
  void finish(const std::vector<std::string>& valid) const {
    for (const auto& kv : v_.as_table())
      if (!used_.count(kv.first)) unknown(kv.first, valid);
  }

 private:
  [[noreturn]] void unknown(const std::string& k, const std::vector<std::string>& valid) const {
    const std::string near = nearest_name(k, valid);
    std::string allowed;
    for (const auto& s : valid) allowed += (allowed.empty() ? "" : ", ") + s;
    throw SceneError(file_of(v_.as_table().at(k)), line_of(v_.as_table().at(k)), key(k),
                     "unknown key" + (near.empty() ? std::string() : " (did you mean '" + near + "'?)"),
                     "one of " + allowed);
  }
  const toml::value& v_;
  std::string path_, file_;
  KeyLines* lines_;
  std::set<std::string> used_;
};

}  // namespace reading
}  // namespace sievedem
