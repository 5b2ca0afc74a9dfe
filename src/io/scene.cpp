#include "io/scene.hpp"

#include <fmt/format.h>
#include <toml.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <set>
#include <tuple>
#include <sstream>

#include "geometry/neighbor_list.hpp"
#include "integrate/cvode.hpp"
#include "io/scene_keys.hpp"
#include "theory/vibration.hpp"

namespace sievedem {

namespace {

// Random close packing of equal spheres: no pour column can be denser than this solid fraction.
constexpr double kRandomClosePacking = 0.64;
// The largest overlap (of the smaller diameter) two spheres, a sphere and a wall or a sphere and a
// sieve bump may have at the start: a settled bed's overlaps are far smaller (m g / K1 ~ 4e-11 m for
// one thesis sphere, ~1e-8 m under a deep bed), a misplaced sphere's far larger.
constexpr double kMaxStartOverlap = 0.01;

std::string show(const toml::value& v) {
  std::ostringstream os;
  if (v.is_table()) return "a table";
  if (v.is_array() && v.as_array().size() > 8) return "an array of " + std::to_string(v.as_array().size());
  os << v;
  std::string s = os.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

int line_of(const toml::value& v) {
  const auto loc = v.location();
  if (loc.file_name().rfind("--set ", 0) == 0) return 0;  // one line of its own: no line number
  return static_cast<int>(loc.line());
}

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
Range positive(const std::string& unit) { return {0, HUGE_VAL, true, false, unit}; }
Range nonnegative(const std::string& unit) { return {0, HUGE_VAL, false, false, unit}; }
Range between(double lo, double hi, const std::string& unit, bool lo_open = false, bool hi_open = false) {
  return {lo, hi, lo_open, hi_open, unit};
}

// A table being read: remembers which keys were used, so the rest can be refused by name.
class Table {
 public:
  Table(const toml::value& v, std::string path, std::string file)
      : v_(v), path_(std::move(path)), file_(std::move(file)) {}

  const std::string& file() const { return file_; }
  std::string key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  bool has(const std::string& k) const { return v_.as_table().count(k) > 0; }
  const toml::value& raw(const std::string& k) {
    used_.insert(k);
    return v_.as_table().at(k);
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
    return Table(x, key(k), file_);
  }
  std::vector<Table> tables(const std::string& k) {
    std::vector<Table> out;
    if (!has(k)) return out;
    const toml::value& x = raw(k);
    if (!x.is_array()) fail(k, show(x), "an array of tables ([[" + k + "]])");
    const auto& a = x.as_array();
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (!a[i].is_table()) fail(k, show(a[i]), "an array of tables ([[" + k + "]])");
      out.emplace_back(a[i], key(k) + "[" + std::to_string(i) + "]", file_);
    }
    return out;
  }
  // A value given by --set names "--set" as its file, not the scene file.
  std::string file_of(const toml::value& v) const {
    const std::string f = v.location().file_name();
    return f.rfind("--set ", 0) == 0 ? f : file_;
  }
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
  std::set<std::string> used_;
};

BoundaryMotion read_motion(Table t, const std::string& kind_of, double sigma) {
  BoundaryMotion m;
  if (t.has("alpha") || t.has("vn2") || t.has("gamma")) {
    t.refuse_unknown(keys::motion_thesis);
    // The thesis's parameters (section 3.0): velocity intensity α, normal share Vn², Γ = aω²/g.
    const double alpha = t.number("alpha", positive("1"));
    const double vn2 = t.number("vn2", between(0, 3, "1"));
    const double gamma = t.number("gamma", positive("1"));
    const double g = t.number("g", positive("m/s^2"), 9.81);
    const theory::BoundaryMotion a = theory::boundary_motion(alpha, vn2, gamma, sigma, g);
    for (int k = 0; k < 3; ++k) {
      m.velocity_amplitude[k] = a.vamp[k];
      m.frequency[k] = a.frequency[k];
    }
    const Vec3 ph = t.vec3("phase", between(-2 * M_PI, 2 * M_PI, "rad"), Vec3::Zero());
    for (int k = 0; k < 3; ++k) m.phase[k] = ph[k];
    t.finish(keys::motion_thesis);
    (void)kind_of;
    return m;
  }
  std::vector<std::string> valid = keys::motion;  // and the thesis's names, for suggestions
  valid.insert(valid.end(), {"alpha", "vn2", "gamma"});
  if (t.has("g")) t.fail("g", "given without alpha, vn2 and gamma", "g only with the thesis's alpha, vn2, gamma");
  t.refuse_unknown(valid);
  const Vec3 a = t.vec3("velocity_amplitude", between(-100, 100, "m/s"), Vec3::Zero());
  const Vec3 f = t.vec3("frequency", between(0, 1e6, "Hz"), Vec3::Zero());
  const Vec3 ph = t.vec3("phase", between(-2 * M_PI, 2 * M_PI, "rad"), Vec3::Zero());
  for (int k = 0; k < 3; ++k) {
    m.velocity_amplitude[k] = a[k];
    m.frequency[k] = f[k];
    m.phase[k] = ph[k];
    // A mesh that drifts (constant velocity) has no bounded excursion for the bump search.
    if (kind_of == "sieve.motion" && a[k] != 0 && f[k] == 0)
      t.fail("frequency", (t.has("frequency") ? show(t.raw("frequency")) : std::string("none")) + " leaves axis " +
                              std::string(1, char('x' + k)) + " with a velocity amplitude but no vibration",
             "frequency > 0 (Hz) on each axis with a velocity amplitude (the mesh vibrates)");
  }
  t.finish(valid);
  return m;
}

// Names particle i in a start-check message: file, line and key.
using ParticleName = std::function<std::tuple<std::string, int, std::string>(std::size_t)>;

// The starting state's geometry: centres inside the box on each bounded non-periodic axis (not the
// sieve's y, where passing is normal), overlaps with other spheres, walls and sieve bumps at most
// kMaxStartOverlap of the smaller diameter.
void check_start_state(const Scene& sc, const ParticleName& name_of) {
  const Model& m = sc.model;
  const Particles& p = sc.particles;
  State s = sc.state;
  auto fail = [&](std::size_t i, const std::string& found, const std::string& allowed) {
    const auto [file, line, key] = name_of(i);
    throw SceneError(file, line, key, found, allowed);
  };
  const std::string allowed_overlap =
      fmt::format("overlap <= {:g}% of the smaller diameter at the start", 100 * kMaxStartOverlap);
  auto share = [](double overlap, double d) { return fmt::format("{:.3g}% of the smaller diameter", 100 * overlap / d); };
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      if (m.box.periodic[k] || !(m.box.hi[k] > m.box.lo[k]) || (m.sieve && k == 1)) continue;
      const double x = s.pos()(k, i);
      const char axis = char('x' + k);
      if (!(x >= m.box.lo[k] && x <= m.box.hi[k]))
        fail(i, fmt::format("centre {} = {:.9g} m is outside the box", axis, x),
             fmt::format("box.lo.{0} <= {0} <= box.hi.{0}, i.e. {1:.9g} .. {2:.9g} m", axis, m.box.lo[k], m.box.hi[k]));
    }
  for (std::size_t i = 0; i < p.size(); ++i) m.box.wrap(s.pos_ptr() + 3 * i);
  // All pairs for the few spheres a scene lists (and no cell grid to size), cells for a packing.
  const auto pairs = p.size() <= 2000 ? brute_force_pairs(s, p, m.box, 0.0) : cell_list_pairs(s, p, m.box, 0.0);
  for (const IndexPair& q : pairs) {
    Vec3 d = s.pos().col(q.j) - s.pos().col(q.i);
    m.box.min_image(d);
    const double overlap = p.radius[q.i] + p.radius[q.j] - d.norm();
    const double dmin = 2 * std::min(p.radius[q.i], p.radius[q.j]);
    if (overlap > kMaxStartOverlap * dmin)
      fail(q.i, fmt::format("sphere id {} overlaps sphere id {} by {:.6g} m ({})", p.id[q.i], p.id[q.j], overlap,
                            share(overlap, dmin)),
           allowed_overlap);
  }
  for (std::size_t w = 0; w < m.walls.size(); ++w)
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double overlap = p.radius[i] - m.walls[w].distance(s.pos().col(i), 0.0);
      if (overlap > kMaxStartOverlap * 2 * p.radius[i])
        fail(i, fmt::format("sphere id {} overlaps wall[{}] by {:.6g} m ({})", p.id[i], w, overlap,
                            share(overlap, 2 * p.radius[i])),
             allowed_overlap + " (the sphere on the wall's normal side)");
    }
  if (m.sieve) {
    const std::vector<Vec3> centre = m.sieve->centres();
    const double rb = 0.5 * m.sieve->bump_diameter;
    for (const IndexPair& q : bump_pairs(s, p, m.box, centre, rb, 0.0)) {
      Vec3 d = s.pos().col(q.i) - centre[q.j];
      m.box.min_image(d);
      const double overlap = p.radius[q.i] + rb - d.norm();
      const double dmin = std::min(2 * p.radius[q.i], 2 * rb);
      if (overlap > kMaxStartOverlap * dmin)
        fail(q.i, fmt::format("sphere id {} overlaps sieve bump {} (diameter {:.6g} m) by {:.6g} m ({})", p.id[q.i],
                              q.j, 2 * rb, overlap, share(overlap, dmin)),
             allowed_overlap + "; a packing poured on smaller apertures than it is shaken on starts clear of the bumps");
    }
  }
}

// The contact-law keys of a [[material]] (normal_model already read): each law takes only its
// own parameters, and refuses the others' by name.
void read_contact_parameters(Table& t, Material& mat) {
  const NormalModel nm = mat.normal_model;
  const bool walton = nm == NormalModel::walton || nm == NormalModel::walton_thesis_reset;
  const std::string law = std::string("normal_model = \"") + to_string(nm) + "\"";
  auto refuse = [&](const std::string& k, const std::string& why) {
    if (t.has(k)) t.fail(k, "given with " + law, why);
  };
  if (nm == NormalModel::hertz) {
    refuse("stiffness", "youngs_modulus and poisson_ratio (hertz has no linear stiffness)");
    mat.youngs_modulus = t.number("youngs_modulus", between(1, 1e30, "Pa (1e30: rigid)"));
    mat.poisson_ratio = t.number("poisson_ratio", between(-1, 0.5, "1", true, true));
  } else {
    mat.stiffness = t.number("stiffness", between(1, 1e12, "N/m"));
    refuse("youngs_modulus", "stiffness (N/m); youngs_modulus is the hertz law's");
    refuse("poisson_ratio", "stiffness (N/m); poisson_ratio is the hertz law's");
  }
  if (nm == NormalModel::hooke) {
    refuse("restitution", "gamma_n (1/s): hooke's damping is F = m_eff·gamma_n·(rate of overlap), as LAMMPS's gamman");
    mat.gamma_n = t.number("gamma_n", nonnegative("1/s"), 0.0);
  } else {
    mat.restitution = t.number("restitution", between(0, 1, "1", true, false));
    refuse("gamma_n", "restitution (gamma_n is the hooke law's damping)");
  }
  if (nm != NormalModel::hooke && nm != NormalModel::hertz) refuse("limit_damping", "hooke or hertz (the laws with a dashpot)");
  mat.limit_damping = t.boolean("limit_damping", false);
  mat.friction = t.number("friction", between(0, 10, "1"), 0.0);
  const TangentialModel fallback = walton                     ? TangentialModel::walton_braun
                                   : nm == NormalModel::hooke ? TangentialModel::history
                                                              : TangentialModel::mindlin;
  mat.tangential_model = t.choice<TangentialModel>(
      "tangential_model", {{"none", TangentialModel::none}, {"walton_braun", TangentialModel::walton_braun},
                           {"history", TangentialModel::history}, {"mindlin", TangentialModel::mindlin}},
      fallback);
  const TangentialModel tm = mat.tangential_model;
  if (tm == TangentialModel::none) mat.friction = 0.0;
  if ((tm == TangentialModel::walton_braun || tm == TangentialModel::history) && nm == NormalModel::hertz)
    t.fail("tangential_model", std::string("\"") + to_string(tm) + "\" with " + law,
           "\"mindlin\" or \"none\" (a linear tangential spring needs a linear normal stiffness)");
  if (tm == TangentialModel::mindlin && nm != NormalModel::hertz)
    t.fail("tangential_model", "\"mindlin\" with " + law, "normal_model = \"hertz\" (k_t = 8G*·a needs the Hertz contact radius)");
  if (tm == TangentialModel::walton_braun || tm == TangentialModel::history) {
    // K0/K1 (Walton–Braun: Mindlin's ratio for acrylic) or k_t/k_n (LAMMPS's default 2/7).
    const double ratio = tm == TangentialModel::history ? 2.0 / 7.0 : kDefaultTangentialStiffnessRatio;
    mat.tangential_stiffness_ratio = t.number("tangential_stiffness_ratio", between(0, 10, "1"), ratio);
  } else {
    refuse("tangential_stiffness_ratio", "tangential_model = \"walton_braun\" or \"history\"");
  }
  if (tm == TangentialModel::history) {
    mat.gamma_t = t.number("gamma_t", nonnegative("1/s"), 0.5 * mat.gamma_n);  // LAMMPS: NULL = gamman/2
    mat.tangential_damping = t.integer("dampflag", 0, 1, 1) == 1;
  } else {
    refuse("gamma_t", "tangential_model = \"history\"");
    refuse("dampflag", "tangential_model = \"history\"");
  }
  if (tm == TangentialModel::mindlin)
    mat.tangential_damping_ratio = t.number("tangential_damping_ratio", nonnegative("1 (eta_t/eta_n)"), 0.0);
  else
    refuse("tangential_damping_ratio", "tangential_model = \"mindlin\"");
}

// TOML 1.0 text is UTF-8 with no control characters but tab, LF and CR. Checked before toml11 parses
// it: toml11 3.7 reads past its buffer on invalid UTF-8 in a literal string (fuzz_scene: `'\xa1'`).
void check_toml_text(const std::string& text, const std::string& file, const std::string& key) {
  int line = 1, column = 1;
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    const std::size_t n = c < 0x80 ? 1 : (c & 0xE0) == 0xC0 ? 2 : (c & 0xF0) == 0xE0 ? 3 : (c & 0xF8) == 0xF0 ? 4 : 0;
    bool ok = n > 0 && i + n <= text.size();
    uint32_t cp = n == 1 ? c : n == 2 ? c & 0x1F : n == 3 ? c & 0x0F : c & 0x07;
    for (std::size_t k = 1; ok && k < n; ++k) {
      const auto b = static_cast<unsigned char>(text[i + k]);
      ok = (b & 0xC0) == 0x80;
      cp = (cp << 6) | (b & 0x3F);
    }
    const uint32_t least[] = {0, 0, 0x80, 0x800, 0x10000};  // no overlong forms, surrogates or > U+10FFFF
    if (ok && n > 1) ok = cp >= least[n] && cp <= 0x10FFFF && !(cp >= 0xD800 && cp <= 0xDFFF);
    if (!ok)
      throw SceneError(file, line, key, fmt::format("byte 0x{:02x} at column {} is not UTF-8", c, column),
                       "UTF-8 text (TOML 1.0)");
    if ((cp < 0x20 && cp != '\t' && cp != '\n' && cp != '\r') || cp == 0x7F)
      throw SceneError(file, line, key, fmt::format("control character 0x{:02x} at column {}", cp, column),
                       "text without control characters other than tab (TOML 1.0; escape them in strings)");
    if (cp == '\n') ++line, column = 1;
    else ++column;
    i += n;
  }
}

void apply_set(toml::value& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SceneError("--set", 0, assignment, "not of the form key.path=value", "key.path=TOML value");
  const std::string path = assignment.substr(0, eq);
  check_toml_text(assignment, "--set", path);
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
      if (!tab.count(p)) tab[p] = last ? toml::value() : toml::value(toml::table{});
      node = &tab[p];
    } else {
      throw SceneError("--set", 0, walked, "is not a table", "a path through tables");
    }
    if (last) *node = parsed.as_table().at("v");
  }
}

}  // namespace

std::string nearest_name(const std::string& key, const std::vector<std::string>& valid) {
  auto dist = [](const std::string& a, const std::string& b) {
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
      cur[0] = i;
      for (std::size_t j = 1; j <= b.size(); ++j)
        cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev.swap(cur);
    }
    return prev[b.size()];
  };
  std::string best;
  std::size_t bd = std::max<std::size_t>(3, key.size() / 2) + 1;
  for (const auto& v : valid) {
    const std::size_t d = dist(key, v);
    if (d < bd) bd = d, best = v;
  }
  return best;
}

Scene parse_scene(const std::string& text, const std::string& name, const std::vector<std::string>& sets) {
  toml::value root;
  check_toml_text(text, name, "(file)");
  try {
    std::istringstream in(text);
    root = toml::parse(in, name);
  } catch (const toml::syntax_error& e) {
    throw SceneError(name, 0, "(file)", std::string("TOML syntax error: ") + e.what(), "TOML 1.0");
  }
  const toml::value as_written = sets.empty() ? toml::value() : root;
  for (const auto& s : sets) apply_set(root, s);

  Scene sc;
  sc.path = name;
  {
    std::ostringstream os;
    os << root;
    // Sets that change nothing (a restart's run.duration as it was) leave the text as written.
    sc.text = sets.empty() || root == as_written ? text : os.str();
  }
  Table top(root, "", name);
  top.refuse_unknown(keys::top);
  Model& m = sc.model;

  if (top.has("gravity")) m.gravity = top.vec3("gravity", between(-1e3, 1e3, "m/s^2"));

  // Materials.
  std::map<std::string, int> material_index;
  for (Table t : top.tables("material")) {
    t.refuse_unknown(keys::material);
    Material mat;
    mat.name = t.string("name", "a unique name");
    if (mat.name.empty()) t.fail("name", "\"\"", "a unique, non-empty name");
    if (material_index.count(mat.name)) t.fail("name", "\"" + mat.name + "\" used twice", "a unique name");
    mat.density = t.number("density", between(1, 1e5, "kg/m^3"));
    mat.normal_model = t.choice<NormalModel>(
        "normal_model", {{"walton", NormalModel::walton}, {"walton_thesis_reset", NormalModel::walton_thesis_reset},
                         {"hooke", NormalModel::hooke}, {"hertz", NormalModel::hertz}},
        NormalModel::walton);
    read_contact_parameters(t, mat);
    t.finish(keys::material);
    material_index[mat.name] = static_cast<int>(m.materials.size());
    m.materials.push_back(mat);
  }
  if (m.materials.empty()) top.fail_missing("material", "at least one [[material]] table");
  // One contact model per scene (LAMMPS, too, refuses to mix functional forms); parameters mix.
  for (const Material& mat : m.materials)
    if (mat.normal_model != m.materials[0].normal_model || mat.tangential_model != m.materials[0].tangential_model)
      throw SceneError(name, 0, "material.normal_model / material.tangential_model",
                       "\"" + mat.name + "\" uses " + to_string(mat.normal_model) + " + " + to_string(mat.tangential_model) +
                           ", \"" + m.materials[0].name + "\" " + to_string(m.materials[0].normal_model) + " + " +
                           to_string(m.materials[0].tangential_model),
                       "the same normal_model and tangential_model in every [[material]]");
  auto material_of = [&](Table& t, const std::string& k) {
    std::string allowed;
    for (const auto& kv : material_index) allowed += (allowed.empty() ? "" : " | ") + ("\"" + kv.first + "\"");
    const std::string nm = t.string(k, allowed);
    auto it = material_index.find(nm);
    if (it == material_index.end()) t.fail(k, "\"" + nm + "\" is not a [[material]] name", allowed);
    return it->second;
  };
  auto default_material = [&](Table& t, const std::string& k) {
    return t.has(k) ? material_of(t, k) : 0;
  };

  // Box.
  if (top.has("box")) {
    Table t = top.table("box");
    t.refuse_unknown(keys::box);
    std::array<bool, 3> per{false, false, false};
    if (t.has("periodic")) {
      const toml::value& p = t.raw("periodic");
      const std::string allowed = "array of axis names from \"x\", \"y\", \"z\"";
      if (!p.is_array()) t.fail("periodic", show(p), allowed);
      for (const auto& e : p.as_array()) {
        if (!e.is_string()) t.fail("periodic", show(p), allowed);
        const std::string ax = e.as_string().str;
        if (ax != "x" && ax != "y" && ax != "z") t.fail("periodic", show(p), allowed);
        per[ax[0] - 'x'] = true;
      }
    }
    m.box.periodic = per;
    m.box.lo = t.vec3("lo", between(-1e6, 1e6, "m"), Vec3::Zero());
    m.box.hi = t.vec3("hi", between(-1e6, 1e6, "m"), Vec3::Zero());
    for (int k = 0; k < 3; ++k) {
      if (per[k] && !(m.box.hi[k] > m.box.lo[k]))
        t.fail("hi", "hi <= lo on periodic axis " + std::string(1, char('x' + k)), "hi > lo on each periodic axis");
      if (!per[k] && m.box.hi[k] < m.box.lo[k])
        t.fail("hi", "hi < lo on axis " + std::string(1, char('x' + k)),
               "hi > lo where the box bounds an axis, hi = lo where it does not");
    }
    t.finish(keys::box);
  }

  // Sieve mesh.
  double sigma_hint = 0.01;  // σ for the thesis's motion parameters: the pour or the first particle
  if (top.has("pour") && root.as_table().at("pour").is_table() &&
      root.as_table().at("pour").as_table().count("diameter")) {
    const auto& d = root.as_table().at("pour").as_table().at("diameter");
    if (d.is_floating() && d.as_floating() > 0) sigma_hint = d.as_floating();
  }
  if (top.has("sieve")) {
    Table t = top.table("sieve");
    t.refuse_unknown(keys::sieve);
    SieveMesh sv;
    sv.lattice = t.choice<Lattice>("lattice", {{"rectangular", Lattice::rectangular}, {"triangular", Lattice::triangular}},
                                   Lattice::rectangular);
    sv.pitch = t.number("pitch", between(1e-6, 10, "m"));
    sv.apertures = static_cast<int>(t.integer("apertures", 1, 1000));
    if (sv.lattice == Lattice::triangular && sv.apertures % 2)
      t.fail("apertures", std::to_string(sv.apertures), "an even count for a triangular lattice (periodic rows)");
    const double factor = SieveMesh::aperture_factor(sv.lattice);
    if (t.has("aperture") && t.has("bump_diameter"))
      t.fail("bump_diameter", "given together with aperture", "aperture or bump_diameter, not both");
    if (t.has("aperture")) {
      const double s2 = t.number("aperture", between(0, factor * sv.pitch, "m", true, true));
      sv.bump_diameter = factor * sv.pitch - s2;
      sc.notes.push_back("sieve: aperture S2 = " + std::to_string(s2) + " m gives bump diameter db2 = " +
                         std::to_string(sv.bump_diameter) + " m");
    } else {
      sv.bump_diameter = t.number("bump_diameter", between(0, factor * sv.pitch, "m", true, true));
      sc.notes.push_back("sieve: bump diameter db2 = " + std::to_string(sv.bump_diameter) +
                         " m gives aperture S2 = " + std::to_string(sv.aperture()) + " m");
    }
    if (sv.bump_diameter > sv.pitch)
      t.fail(t.has("aperture") ? "aperture" : "bump_diameter", "bumps of diameter " + std::to_string(sv.bump_diameter) +
             " m overlap at pitch " + std::to_string(sv.pitch) + " m",
             "bump diameter <= pitch, i.e. aperture >= (factor - 1)·pitch");
    sv.floor_y = t.number("floor_y", between(-1e6, 1e6, "m"), 0.0);
    sv.material = default_material(t, "material");
    if (t.has("motion")) sv.motion = read_motion(t.table("motion"), "sieve.motion", sigma_hint);
    t.finish(keys::sieve);
    // The mesh fills the periodic cell in x and z.
    m.box.periodic[0] = m.box.periodic[2] = true;
    m.box.lo[0] = m.box.lo[2] = 0;
    m.box.hi[0] = sv.cell_x();
    m.box.hi[2] = sv.cell_z();
    m.sieve = sv;
  }

  // Walls.
  for (Table t : top.tables("wall")) {
    t.refuse_unknown(keys::wall);
    PlaneWall w;
    t.choice<int>("kind", {{"plane", 0}}, 0);
    w.point = t.vec3("point", between(-1e6, 1e6, "m"));
    const Vec3 nrm = t.vec3("normal", between(-1e6, 1e6, "1"));
    if (nrm.norm() < 1e-12) t.fail("normal", "zero vector", "a non-zero direction");
    w.normal = nrm.normalized();
    w.material = default_material(t, "material");
    if (t.has("motion")) w.motion = read_motion(t.table("motion"), "wall.motion", sigma_hint);
    t.finish(keys::wall);
    m.walls.push_back(w);
  }

  // Explicit particles.
  int pour_aperture_line = 0;  // set by [pour] below
  int64_t next_id = 0;
  std::vector<Vec3> x0, v0, w0;
  std::vector<std::pair<std::string, int>> particle_at;  // file and line of each position, for the start checks
  for (Table t : top.tables("particle")) {
    t.refuse_unknown(keys::particle);
    const int mat = default_material(t, "material");
    const double d = t.number("diameter", between(1e-9, 100, "m", true));
    int64_t pid = t.integer("id", 0, (1L << 31) - 1, next_id);
    for (auto existing : sc.particles.id)
      if (existing == pid) t.fail("id", std::to_string(pid) + " used twice", "unique ids");
    next_id = std::max(next_id, pid + 1);
    sc.particles.add(pid, mat, d, m.materials[mat].density);
    x0.push_back(t.vec3("position", between(-1e6, 1e6, "m")));
    particle_at.emplace_back(t.file_of(t.raw("position")), line_of(t.raw("position")));
    v0.push_back(t.vec3("velocity", between(-1e4, 1e4, "m/s"), Vec3::Zero()));
    w0.push_back(t.vec3("angular_velocity", between(-1e7, 1e7, "rad/s"), Vec3::Zero()));
    t.finish(keys::particle);
  }
  sc.state = State(x0.size());
  for (std::size_t i = 0; i < x0.size(); ++i) {
    sc.state.pos().col(i) = x0[i];
    sc.state.vel().col(i) = v0[i];
    sc.state.omega().col(i) = w0[i];
  }

  // Pour.
  if (top.has("pour")) {
    Table t = top.table("pour");
    t.refuse_unknown(keys::pour);
    PourSettings p;
    p.count = static_cast<int>(t.integer("count", 1, 10000000));
    p.diameter = t.number("diameter", between(1e-9, 100, "m", true));
    p.material = default_material(t, "material");
    p.seed = static_cast<uint64_t>(t.integer("seed", 0, (1L << 62), 1));
    p.aperture = t.number("aperture", between(0, p.diameter, "m (below the pour diameter)", true, true), 0.0);
    if (t.has("aperture")) pour_aperture_line = line_of(t.raw("aperture"));
    p.height = t.number("height", nonnegative("m"), 0.0);
    p.kinetic_energy_threshold = t.number("kinetic_energy_threshold", nonnegative("J per particle"), 0.0);
    p.max_time = t.number("max_time", nonnegative("s"), 0.0);
    p.growth_time = t.number("growth_time", nonnegative("s"), 0.0);
    t.finish(keys::pour);
    if (!m.sieve && m.walls.empty())
      t.fail("count", "pouring without a floor", "a [sieve] or a [[wall]] to pour onto");
    // The pour fills the cell's x-z cross-section: it needs one (the sieve's cell, or box bounds).
    if (!m.sieve && !(m.box.length(0) > 0 && m.box.length(2) > 0))
      t.fail("count", fmt::format("pouring without an x-z cross-section (box lengths {:g} m, {:g} m)", m.box.length(0),
                                  m.box.length(2)),
             "a [sieve], or a [box] with hi > lo along x and z");
    if (p.height > 0) {
      const double area = m.sieve ? m.sieve->area() : m.box.length(0) * m.box.length(2);
      const double fraction = p.count * M_PI * std::pow(p.diameter, 3) / 6.0 / (area * p.height);
      if (fraction > kRandomClosePacking)
        t.fail("height", show(t.raw("height")) + " m holds " + std::to_string(p.count) +
                             " spheres at solid fraction " + std::to_string(fraction),
               "a height at which the count fits below random close packing (solid fraction <= " +
                   std::to_string(kRandomClosePacking) + ")");
    }
    if (m.sieve && p.aperture == 0) {
      // The thesis pours onto a closed mesh (S2 < σ): default to 0.9 σ, or the shaking aperture when
      // that is smaller (a pour on larger bumps than the shake's would start the shake overlapping).
      p.aperture = std::min(0.9 * p.diameter, m.sieve->aperture());
    }
    if (m.sieve) {
      const double factor = SieveMesh::aperture_factor(m.sieve->lattice);
      if (factor * m.sieve->pitch - p.aperture > m.sieve->pitch)
        t.fail("aperture", std::to_string(p.aperture) + " m makes the pouring bumps overlap at pitch " +
                           std::to_string(m.sieve->pitch) + " m",
               ">= " + std::to_string((factor - 1) * m.sieve->pitch) + " m");
    }
    sc.pour = p;
  }

  // Integrator.
  if (top.has("integrator")) {
    Table t = top.table("integrator");
    IntegratorSettings& ig = sc.integrator;
    ig.kind = t.choice<IntegratorKind>("kind", {{"fixed", IntegratorKind::fixed}, {"cvode", IntegratorKind::cvode}},
                                       IntegratorKind::fixed);
    t.refuse_unknown(ig.kind == IntegratorKind::fixed ? keys::integrator_fixed : keys::integrator_cvode);
    if (ig.kind == IntegratorKind::fixed) {
      ig.scheme = t.choice<Scheme>("scheme", {{"symplectic_euler", Scheme::symplectic_euler},
                                              {"velocity_verlet", Scheme::velocity_verlet}},
                                   Scheme::velocity_verlet);
      if (t.has("dt") && t.has("steps_per_collision"))
        t.fail("dt", "given together with steps_per_collision", "dt or steps_per_collision, not both");
      if (t.has("dt")) ig.dt = t.number("dt", between(0, 1, "s", true));
      else ig.steps_per_collision = t.number("steps_per_collision", between(1, 1e8, "1"), 50.0);
      t.finish(keys::integrator_fixed);
    } else {
      ig.method = t.choice<CvodeMethod>("method", {{"adams", CvodeMethod::adams}, {"bdf", CvodeMethod::bdf}},
                                        CvodeMethod::adams);
      // What CVODE can deliver: it stops with CV_TOO_MUCH_ACC where u·‖y‖_WRMS > 1 (cvode.c, u =
      // DBL_EPSILON; ‖y‖ ≤ 1/rtol for the relative part), and its local error test sees the round-off
      // of the Nordsieck differences, several u·|y|: DASSL's accuracy test (100·u·‖y‖ ≤ 1) keeps
      // the factor 100 for that. So rtol ≥ 100·u. atol scales the absolute part to the natural
      // scales of each component, whose own round-off is u·scale: the same floor.
      ig.rtol = t.number("rtol", between(kCvodeMinTolerance, 1e-1, "1; below 100*DBL_EPSILON CVODE cannot deliver it (CV_TOO_MUCH_ACC)"), 1e-6);
      ig.atol = t.number("atol", between(kCvodeMinTolerance, 1, "dimensionless: a fraction of the natural scales L = 1e-3 d_min, V = L sqrt(K1/m*), V/R, K1 L; below 100*DBL_EPSILON CVODE cannot deliver it"), 1e-9);
      ig.max_step = t.number("max_step", nonnegative("s"), 0.0);
      ig.events = t.boolean("events", true);
      t.finish(keys::integrator_cvode);
    }
  } else {
    sc.integrator.steps_per_collision = 50.0;
  }

  // Neighbour search.
  if (top.has("neighbor")) {
    Table t = top.table("neighbor");
    t.refuse_unknown(keys::neighbor);
    sc.neighbor.skin = t.number("skin", between(0, 100, "m", true), 0.0);
    sc.neighbor.rule = t.choice<NeighborRule>("rule", {{"safe", NeighborRule::safe}, {"thesis", NeighborRule::thesis}},
                                              NeighborRule::safe);
    sc.neighbor.brute_force = t.choice<bool>("search", {{"cells", false}, {"all_pairs", true}}, false);
    t.finish(keys::neighbor);
  }

  // Run.
  {
    std::string procedure = sc.pour ? "pour_and_shake" : "run";
    if (top.has("run")) {
      Table t = top.table("run");
      t.refuse_unknown(keys::run);
      sc.duration = t.number("duration", between(0, 1e7, "s"), 0.0);
      procedure = t.string("procedure", "\"run\" | \"pour\" | \"shake\" | \"pour_and_shake\"", procedure);
      if (procedure != "run" && procedure != "pour" && procedure != "shake" && procedure != "pour_and_shake")
        t.fail("procedure", "\"" + procedure + "\"", "\"run\" | \"pour\" | \"shake\" | \"pour_and_shake\"");
      sc.packing = t.string("packing", "a packing CSV path, relative to the scene file", "");
      t.finish(keys::run);
      if ((procedure == "pour" || procedure == "pour_and_shake") && !sc.pour)
        t.fail("procedure", "\"" + procedure + "\" without a [pour] table", "a [pour] table for pouring");
      if (procedure != "pour" && sc.duration <= 0)
        t.fail("duration", "0", "duration > 0 (s) for procedure \"" + procedure + "\"");
    } else if (!sc.pour) {
      top.fail_missing("run", "a [run] table with duration (s)");
    }
    sc.shake = procedure != "pour";
    if (procedure == "shake" || procedure == "run") sc.pour.reset();
  }

  // Output.
  if (top.has("output")) {
    Table t = top.table("output");
    t.refuse_unknown(keys::output);
    OutputSettings& o = sc.output;
    o.interval = t.number("interval", nonnegative("s"), 0.0);
    o.checkpoint_interval = t.number("checkpoint_interval", nonnegative("s"), 0.0);
    o.snapshot_interval = t.number("snapshot_interval", nonnegative("s"), 0.0);
    o.zones = static_cast<int>(t.integer("zones", 0, 10000, 0));
    o.zone_height = t.number("zone_height", nonnegative("m"), 0.0);
    o.samples_per_interval = static_cast<int>(t.integer("samples_per_interval", 1, 1000000, 50));
    o.progress = t.string("progress", "\"auto\" | \"bar\" | \"lines\" | \"none\"", "auto");
    if (o.progress != "auto" && o.progress != "bar" && o.progress != "lines" && o.progress != "none")
      t.fail("progress", "\"" + o.progress + "\"", "\"auto\" | \"bar\" | \"lines\" | \"none\"");
    t.finish(keys::output);
  }

  // Watchdog limits. A head-on impact at relative speed v overlaps by v·sqrt(m*/K1): at the thesis's
  // K1 = 1.55e5 N/m and 1 m/s about 0.006 of a 0.01 m sphere, so the default 0.1 of the sphere's
  // diameter (the smaller of a pair; against a bump or wall the sphere's own, never the bump's)
  // flags a fault, not an impact.
  if (top.has("watchdog")) {
    Table t = top.table("watchdog");
    t.refuse_unknown(keys::watchdog);
    sc.watchdog_max_overlap = t.number("max_overlap", between(0, 0.5, "of the sphere diameter, the smaller of a pair", true), 0.1);
    sc.watchdog_max_energy_rise = t.number("max_energy_rise", nonnegative("of the energy scale; 0 = no check"), 1.0);
    t.finish(keys::watchdog);
  }

  top.finish(keys::top);

  // Consistency across tables.
  if (sc.particles.size() == 0 && !sc.pour && sc.packing.empty())
    throw SceneError(name, 0, "particle", "no particles", "[[particle]] entries, a [pour] table or run.packing");
  const double dmax = std::max(2 * sc.particles.max_radius(), sc.pour ? sc.pour->diameter : 0.0);
  for (int k = 0; k < 3; ++k)
    if (m.box.periodic[k] && m.box.length(k) <= 2 * dmax)
      throw SceneError(name, 0, "box", "periodic length " + std::to_string(m.box.length(k)) + " m along " +
                                           std::string(1, char('x' + k)),
                       "more than two largest diameters (" + std::to_string(2 * dmax) + " m)");
  m.build_laws();
  if (sc.pour && m.sieve && sc.shake && sc.pour->aperture > m.sieve->aperture())
    throw SceneError(name, pour_aperture_line, "pour.aperture",
                     fmt::format("{:g} m is wider than the shaking aperture {:g} m (sieve)", sc.pour->aperture,
                                 m.sieve->aperture()),
                     "pour.aperture <= the sieve's aperture: bumps larger while shaking than while pouring "
                     "would start the shake inside the bed");
  if (m.sieve && sc.shake) {
    const double sigma = sc.pour ? sc.pour->diameter : 2 * sc.particles.min_radius();
    if (sigma > 0 && m.sieve->aperture() <= sigma)
      sc.notes.push_back(fmt::format("sieve: aperture S2 = {:g} m <= sphere diameter {:g} m: no sphere can pass "
                                     "(the thesis shakes with S2 > sigma)",
                                     m.sieve->aperture(), sigma));
  }
  if (sc.particles.size() > 0) {
    resolve_time_step(sc);
    check_start_state(sc, [&](std::size_t i) {
      return std::make_tuple(particle_at[i].first, particle_at[i].second, "particle[" + std::to_string(i) + "].position");
    });
  } else if (sc.pour) {
    // The pour's spheres exist only once it runs: check its time step now, on one of them.
    Scene trial = sc;
    trial.particles.add(0, sc.pour->material, sc.pour->diameter, m.materials[sc.pour->material].density);
    trial.state = State(1);
    resolve_time_step(trial);
  }
  return sc;
}

// Refuses (SceneError naming `source` and the particle id) a starting state whose centres lie outside
// the box on a bounded non-periodic axis or whose spheres overlap each other, a wall or a sieve bump by
// more than kMaxStartOverlap. parse_scene checks [[particle]] entries so; for a packing installed into
// the scene the caller checks (before the output folder is created). Declared for callers in scene.hpp.
void check_start(const Scene& scene, const std::string& source) {
  check_start_state(scene, [&](std::size_t i) {
    return std::make_tuple(source, 0, "particle id " + std::to_string(scene.particles.id[i]));
  });
}

void resolve_time_step(Scene& sc) {
  IntegratorSettings& ig = sc.integrator;
  const Particles& p = sc.particles;
  if (p.size() == 0) return;
  // t_c of the two smallest equal spheres of the lightest particle's material (eq. 2-3-1's intent).
  const std::size_t k = std::min_element(p.mass.begin(), p.mass.end()) - p.mass.begin();
  const ContactLaw& law = sc.model.law(p.material[k], p.material[k]);
  ig.contact_time = contact_duration(law, 0.5 * p.mass[k]);
  if (ig.kind != IntegratorKind::fixed) return;
  if (!(ig.contact_time > 0.0 && std::isfinite(ig.contact_time)) && !(ig.dt > 0))
    throw SceneError(sc.path, 0, "integrator.dt",
                     std::string("steps_per_collision with normal_model = \"") + to_string(law.normal_model) +
                         "\", whose contact time " +
                         (law.normal_model == NormalModel::hertz ? "depends on the impact speed" : "is infinite (overdamped)"),
                     "integrator.dt (s)");
  // The key the user gave: dt alone, n alone (dt still 0), or both resolved by an earlier call.
  const char* step_key = ig.steps_per_collision <= 0 ? "integrator.dt"
                         : ig.dt <= 0                ? "integrator.steps_per_collision"
                                                     : "integrator.steps_per_collision / integrator.dt";
  if (ig.dt > 0) ig.steps_per_collision = ig.contact_time / ig.dt;
  else ig.dt = ig.contact_time / ig.steps_per_collision;
  const StabilityBound b = stability_bound(sc.model, p);
  if (ig.dt >= b.dt_max)
    throw SceneError(sc.path, 0, step_key,
                     fmt::format("dt = {:g} s (n = {:g}) is beyond the stability bound of the {}", ig.dt,
                                 ig.steps_per_collision, b.which),
                     fmt::format("dt < 2/omega = {:g} s, i.e. n > {:g}", b.dt_max, ig.contact_time / b.dt_max));
  // Accuracy: the restitution error of the step on Walton's law (fixed_step.hpp's bound, second
  // order in dt) for each contact the lightest sphere can make, as stability_bound() visits them:
  // sphere–sphere (m* = m/2), sphere–wall and sphere–bump (m* = m). Refused where the predicted
  // |Δe|/e exceeds kMaxRestitutionError. Only the partially latching law: the thesis reset is first
  // order and its e is not √(K1/K2) (verification/two_sphere).
  const double mass = p.mass[k];
  const int ma = p.material[k];
  auto accurate = [&](const ContactLaw& l, double m_eff, const char* what) {
    if (l.normal_model != NormalModel::walton) return;
    const double e = std::sqrt(l.normal.k1 / l.normal.k2);
    const double tc = contact_duration(l, m_eff), n = tc / ig.dt;
    const double err = walton_restitution_error(e, n);
    if (err <= kMaxRestitutionError) return;
    const double n_min = walton_min_steps(e, kMaxRestitutionError);
    throw SceneError(sc.path, 0, step_key,
                     fmt::format("dt = {:g} s resolves the {} contact (e = {:g}, t_c = {:g} s) in n = {:g} steps: "
                                 "predicted restitution error {:.3g} % (|de|/e <= (w1 dt)^2/(2e^2) [(1 - e^2)/4 + "
                                 "pi^2 (1+e)^2/(96 e n)], w1 dt = pi (1+e)/(2n))",
                                 ig.dt, what, e, tc, n, 100 * err),
                     fmt::format("n >= {:.4g} steps for this contact, i.e. dt <= {:g} s (restitution error <= {:g} %)",
                                 n_min, tc / n_min, 100 * kMaxRestitutionError));
  };
  for (std::size_t b2 = 0; b2 < sc.model.materials.size(); ++b2)
    accurate(sc.model.law(ma, static_cast<int>(b2)), 0.5 * mass, "sphere-sphere");
  for (const auto& w : sc.model.walls) accurate(sc.model.law(ma, w.material), mass, "sphere-wall");
  if (sc.model.sieve) accurate(sc.model.law(ma, sc.model.sieve->material), mass, "sphere-bump");
  // A fixed step outputs and checkpoints at step ends: an interval shorter than a step means every step.
  const std::pair<const char*, double> intervals[] = {{"output.interval", sc.output.interval},
                                                      {"output.checkpoint_interval", sc.output.checkpoint_interval},
                                                      {"output.snapshot_interval", sc.output.snapshot_interval}};
  for (const auto& [key, value] : intervals)
    if (value > 0 && value < ig.dt)
      throw SceneError(sc.path, 0, key, fmt::format("{:g} s is shorter than one time step", value),
                       fmt::format("0 (the default) or at least dt = {:g} s", ig.dt));
}

Scene load_scene(const std::string& path, const std::vector<std::string>& sets) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path, 0, "(file)", "cannot be opened", "a readable TOML scene file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scene(ss.str(), path, sets);
}

}  // namespace sievedem
