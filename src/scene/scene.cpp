#include "scene/scene.hpp"

#include <fmt/format.h>
#include <toml.hpp>

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <set>
#include <tuple>
#include <sstream>
#include <unordered_set>

#include "neighbor/cell_list.hpp"
#include "integrate/cvode.hpp"
#include "scene/keys.hpp"
#include "theory/vibration.hpp"

namespace sievedem {

namespace {

// Random close packing of equal spheres: no pour column can be denser than this solid fraction.
constexpr double kRandomClosePacking = 0.64;
// The largest overlap (of the smaller diameter) two spheres, a sphere and a wall or a sphere and a
// sieve bump may have at the start: a settled bed's overlaps are far smaller (m g / K1 ~ 4e-11 m for
// one thesis sphere, ~1e-8 m under a deep bed), a misplaced sphere's far larger.
constexpr double kMaxStartOverlap = 0.01;
// Boundary motion. Explicit amplitudes and frequencies, and the thesis's alpha and Gamma (whose
// amplitudes and frequencies must lie within the same bounds).
constexpr double kMaxVelocityAmplitude = 100;  // m/s
constexpr double kMaxFrequency = 1e6;          // Hz
constexpr double kMaxAlpha = 100;
constexpr double kMaxGamma = 1000;
// A fixed step must resolve the motion: the floor moves at most this share of a bump's diameter (of
// the smallest sphere's, for a wall) in one step at its peak speed, and a period takes at least
// kMinStepsPerPeriod steps. The thesis's Case 3 (alpha = 0.5, n = 25) moves 0.06% of db2 per step and
// takes 1500 steps per period; the dt study's coarsest (n = 10) moves about 0.35% at alpha = 1 and
// takes 300 steps per period at alpha = 0.25.
constexpr double kMaxFloorStep = 0.01;
constexpr double kMinStepsPerPeriod = 100;
// The pour's insertion column (pour.cpp's kInsertionSolidFraction): its height when pour.height is 0.
constexpr double kInsertionSolidFraction = 0.4;

// The text a value was parsed from, when it was (a number as written: 1e400, not 1.79769e+308).
const toml::detail::region* region_of(const toml::value& v) {
  return dynamic_cast<const toml::detail::region*>(toml::detail::get_region(v));
}

std::string show(const toml::value& v) {
  std::ostringstream os;
  if (v.is_floating() || v.is_integer())
    if (const auto* r = region_of(v)) {
      const std::string s = r->str();
      if (!s.empty() && s.size() <= 64) return s;
    }
  if (v.is_table()) return "a table";
  if (v.is_array() && v.as_array().size() > 8) return "an array of " + std::to_string(v.as_array().size());
  os << v;
  std::string s = os.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

// The line a value starts on; 0 for a value from --set (one line of its own) or one made by the
// program (no source). toml11's own line number counts the newlines from the start of the file at
// every call, which made reading quadratic in the number of [[particle]] tables: the line starts of
// the source are indexed once per source and a value's offset found among them by binary search.
int line_of(const toml::value& v) {
  const toml::detail::region* r = region_of(v);
  if (!r || !r->source() || r->name().rfind("--set ", 0) == 0) return 0;
  struct Index {
    std::weak_ptr<const std::vector<char>> source;
    std::vector<std::size_t> starts;
  };
  thread_local Index index;
  if (index.source.lock() != r->source()) {
    index.starts.assign(1, 0);
    const std::vector<char>& text = *r->source();
    for (std::size_t i = 0; i < text.size(); ++i)
      if (text[i] == '\n') index.starts.push_back(i + 1);
    index.source = r->source();
  }
  const auto offset = static_cast<std::size_t>(r->first() - r->begin());
  return static_cast<int>(std::upper_bound(index.starts.begin(), index.starts.end(), offset) - index.starts.begin());
}

// The file a value came from: `file`, or "--set key" for a value given by --set.
std::string file_of(const toml::value& v, const std::string& file) {
  const toml::detail::region_base* r = toml::detail::get_region(v);
  const std::string f = r ? r->name() : std::string();
  return f.rfind("--set ", 0) == 0 ? f : file;
}

// A float literal beyond the range of a double (toml11 reads 1e400 as the largest double and 1e-400
// as 0): refused as out of range, showing the text as written.
bool beyond_double(const toml::value& v) {
  if (!v.is_floating()) return false;
  const toml::detail::region* r = region_of(v);
  if (!r) return false;
  std::string s = r->str();
  s.erase(std::remove(s.begin(), s.end(), '_'), s.end());
  if (s.find_first_of("0123456789") == std::string::npos) return false;  // inf, nan
  errno = 0;
  const double d = std::strtod(s.c_str(), nullptr);
  return errno == ERANGE && (std::isinf(d) || d == 0.0);
}
const char* kBeyondDouble = " is out of the range of a double (magnitudes 2.2e-308 .. 1.8e308, or 0)";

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
Range nonnegative(const std::string& unit) { return {0, HUGE_VAL, false, false, unit}; }
Range between(double lo, double hi, const std::string& unit, bool lo_open = false, bool hi_open = false) {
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
  std::string file_of(const toml::value& v) const { return sievedem::file_of(v, file_); }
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

BoundaryMotion read_motion(Table t, const std::string& kind_of, double sigma,
                           std::map<std::string, double>* given = nullptr) {
  BoundaryMotion m;
  if (t.has("alpha") || t.has("vn2") || t.has("gamma")) {
    t.refuse_unknown(keys::motion_thesis);
    // The thesis's parameters (section 3.0): velocity intensity α, normal share Vn², Γ = aω²/g.
    // Bounded like the explicit amplitudes (below): the thesis ran alpha = 0.25 .. 1 and Gamma = 30,
    // Richman and Wang's theory held for Gamma = 2.84 .. 56.5. Whether the integrator resolves the
    // motion (the floor's step and period against dt) is checked once dt is known (resolve_time_step).
    const double alpha = t.number("alpha", between(0, kMaxAlpha, "1", true));
    const double vn2 = t.number("vn2", between(0, 3, "1"));
    const double gamma = t.number("gamma", between(0, kMaxGamma, "1", true));
    if (given) (*given)[t.key("alpha")] = alpha, (*given)[t.key("gamma")] = gamma;
    const double g = t.number("g", between(0, 1e3, "m/s^2", true), 9.81);
    const theory::BoundaryMotion a = theory::boundary_motion(alpha, vn2, gamma, sigma, g);
    const double vmax = *std::max_element(a.vamp.begin(), a.vamp.end());
    if (vmax > kMaxVelocityAmplitude)
      t.fail("alpha", fmt::format("{} gives a velocity amplitude of {:.4g} m/s (sigma = {:g} m)", show(t.raw("alpha")), vmax, sigma),
             fmt::format("0 < alpha <= {:.4g}: velocity amplitudes <= {:g} m/s, as sieve.motion.velocity_amplitude",
                         alpha * kMaxVelocityAmplitude / vmax, kMaxVelocityAmplitude));
    const double fmax = *std::max_element(a.frequency.begin(), a.frequency.end());
    if (fmax > kMaxFrequency)
      t.fail("gamma", fmt::format("{} gives a frequency of {:.4g} Hz", show(t.raw("gamma")), fmax),
             fmt::format("0 < gamma <= {:.4g} at this alpha: frequencies <= {:g} Hz, as sieve.motion.frequency",
                         gamma * kMaxFrequency / fmax, kMaxFrequency));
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
  const Vec3 a = t.vec3("velocity_amplitude", between(-kMaxVelocityAmplitude, kMaxVelocityAmplitude, "m/s"), Vec3::Zero());
  const Vec3 f = t.vec3("frequency", between(0, kMaxFrequency, "Hz"), Vec3::Zero());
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

// Where the first of `keys` that was given was given: (file or "--set key", line); (scene, 0) if none.
std::pair<std::string, int> key_place(const Scene& sc, const std::string& a, const std::string& b = "",
                                      const std::string& c = "") {
  for (const std::string* k : {&a, &b, &c})
    if (!k->empty())
      if (auto it = sc.key_lines.find(*k); it != sc.key_lines.end()) return it->second;
  return {sc.path, 0};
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
  mat.tangential_model = t.choice<TangentialModel>("tangential_model", tangential_model_choices(), fallback);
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

}  // namespace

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

// One pass over the text, skipping strings and comments; follows which brackets are open and whether
// it is inside a key (from a line's start, a '{' or an inline table's ',' up to '=', or a table
// header's brackets). Text that is not TOML is left to the parser to refuse.
void check_toml_limits(const std::string& text, const std::string& file, const std::string& what) {
  if (text.size() > kMaxSceneBytes)
    throw SceneError(file, 0, what, fmt::format("{} bytes", text.size()),
                     fmt::format("at most {} bytes ({} MiB)", kMaxSceneBytes, kMaxSceneBytes >> 20));
  std::vector<char> open;  // '[' arrays and '{' inline tables, innermost last
  int line = 1;
  std::size_t line_start = 0;
  bool in_key = true, header = false, key_started = false;
  int parts = 1;
  std::size_t key_length = 0;
  const std::size_t n = text.size();
  auto start_key = [&] { in_key = true, header = false, key_started = false, parts = 1, key_length = 0; };
  auto column = [&](std::size_t i) { return i - line_start + 1; };
  auto count_key = [&](std::size_t i, std::size_t chars) {
    key_length += chars;
    if (key_length > kMaxKeyLength)
      throw SceneError(file, line, what, fmt::format("a key longer than {} characters (at column {})", kMaxKeyLength, column(i)),
                       fmt::format("keys of at most {} characters", kMaxKeyLength));
  };
  for (std::size_t i = 0; i < n;) {
    const char c = text[i];
    if (c == '\n') {
      ++line, line_start = ++i;
      if (open.empty()) start_key();
      continue;
    }
    if (c == ' ' || c == '\t' || c == '\r') {
      ++i;
      continue;
    }
    if (c == '#') {
      while (i < n && text[i] != '\n') ++i;
      continue;
    }
    if (c == '"' || c == '\'') {
      const std::size_t begin = i;
      const bool multi = i + 2 < n && text[i + 1] == c && text[i + 2] == c;
      i += multi ? 3 : 1;
      for (;;) {
        if (i >= n) return;  // unterminated: the parser says so
        if (text[i] == '\\' && c == '"') {
          i += 2;
          continue;
        }
        if (text[i] == '\n') {
          if (!multi) return;
          ++line, line_start = i + 1;
        }
        if (text[i] == c && (!multi || (i + 2 < n && text[i + 1] == c && text[i + 2] == c))) break;
        ++i;
      }
      i += multi ? 3 : 1;
      for (int extra = 0; multi && extra < 2 && i < n && text[i] == c; ++extra) ++i;  // """a"""" ends in a quote
      if (in_key) key_started = true, count_key(begin, i - begin);
      continue;
    }
    if (in_key) {
      if (!key_started && !header && open.empty() && c == '[') {  // [table] or [[array of tables]]
        header = true;
        i += i + 1 < n && text[i + 1] == '[' ? 2 : 1;
        continue;
      }
      key_started = true;
      if (c == '=' && !header) {
        in_key = false;
      } else if (c == ']' && header) {
        in_key = header = false;
      } else if (c == '.') {
        if (++parts > kMaxKeyParts)
          throw SceneError(file, line, what, fmt::format("a dotted key of more than {} parts (at column {})", kMaxKeyParts, column(i)),
                           fmt::format("keys and table headers of at most {} parts", kMaxKeyParts));
      } else {
        count_key(i, 1);
      }
      ++i;
      continue;
    }
    if (c == '[' || c == '{') {
      open.push_back(c);
      if (static_cast<int>(open.size()) > kMaxNesting)
        throw SceneError(file, line, what,
                         fmt::format("arrays and inline tables nested more than {} deep (at column {})", kMaxNesting, column(i)),
                         fmt::format("at most {} levels of nesting", kMaxNesting));
      if (c == '{') start_key();
    } else if ((c == ']' || c == '}') && !open.empty()) {
      open.pop_back();
    } else if (c == ',' && !open.empty() && open.back() == '{') {
      start_key();
    }
    ++i;
  }
}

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
  check_toml_limits(text, name, "(file)");
  try {
    std::istringstream in(text);
    root = toml::parse(in, name);
  } catch (const toml::syntax_error& e) {
    throw SceneError(name, static_cast<int>(e.location().line()), "(file)", std::string("TOML syntax error: ") + e.what(), "TOML 1.0");
  }
  const toml::value as_written = sets.empty() ? toml::value() : root;
  for (const auto& s : sets) apply_set(root, s);

  Scene sc;
  sc.path = name;
  if (sets.empty()) {
    sc.text = text;
  } else {  // serialised only when --set changed it (it costs as much as the parse)
    std::ostringstream os;
    os << root;
    // Sets that change nothing (a restart's run.duration as it was) leave the text as written.
    sc.text = root == as_written ? text : os.str();
  }
  Table top(root, "", name, &sc.key_lines);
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
    mat.normal_model = t.choice<NormalModel>("normal_model", normal_model_choices(), NormalModel::walton);
    read_contact_parameters(t, mat);
    t.finish(keys::material);
    material_index[mat.name] = static_cast<int>(m.materials.size());
    m.materials.push_back(mat);
  }
  if (m.materials.empty()) top.fail_missing("material", "at least one [[material]] table");
  // One contact model per scene (LAMMPS, too, refuses to mix functional forms); parameters mix.
  for (std::size_t i = 0; i < m.materials.size(); ++i)
    if (const Material& mat = m.materials[i];
        mat.normal_model != m.materials[0].normal_model || mat.tangential_model != m.materials[0].tangential_model) {
      const auto [file, line] = key_place(sc, fmt::format("material[{}].normal_model", i), fmt::format("material[{}].tangential_model", i),
                                          fmt::format("material[{}].name", i));
      throw SceneError(file, line, "material.normal_model / material.tangential_model",
                       "\"" + mat.name + "\" uses " + to_string(mat.normal_model) + " + " + to_string(mat.tangential_model) +
                           ", \"" + m.materials[0].name + "\" " + to_string(m.materials[0].normal_model) + " + " +
                           to_string(m.materials[0].tangential_model),
                       "the same normal_model and tangential_model in every [[material]]");
    }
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
    if (t.has("motion")) sv.motion = read_motion(t.table("motion"), "sieve.motion", sigma_hint, &sc.motion_parameters);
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
    if (t.has("motion")) w.motion = read_motion(t.table("motion"), "wall.motion", sigma_hint, &sc.motion_parameters);
    t.finish(keys::wall);
    m.walls.push_back(w);
  }

  // Explicit particles.
  int pour_aperture_line = 0;  // set by [pour] below
  int64_t next_id = 0;
  std::vector<Vec3> x0, v0, w0;
  std::vector<std::pair<std::string, int>> particle_at;  // file and line of each position, for the start checks
  std::unordered_set<int64_t> ids;
  for (Table t : top.tables("particle")) {
    t.refuse_unknown(keys::particle);
    const int mat = default_material(t, "material");
    const double d = t.number("diameter", between(1e-9, 100, "m", true));
    int64_t pid = t.integer("id", 0, (1L << 31) - 1, next_id);
    if (!ids.insert(pid).second) t.fail("id", std::to_string(pid) + " used twice", "unique ids");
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
    {
      // A count that cannot settle: more spheres than the box holds above the floor at random close
      // packing, or (the box open upwards) an insertion column too tall to fall to the floor within
      // max_time (a top at height h lands after sqrt(2 h / g)). pour.count = 1e7 in the thesis's
      // cell was a 10 km column: 1.7 GB and no end.
      const double area = m.sieve ? m.sieve->area() : m.box.length(0) * m.box.length(2);
      const double vp = M_PI * std::pow(p.diameter, 3) / 6.0;
      double floor_top = 0;
      if (m.sieve) floor_top = m.sieve->floor_y + 0.5 * (SieveMesh::aperture_factor(m.sieve->lattice) * m.sieve->pitch - (p.aperture > 0 ? p.aperture : std::min(0.9 * p.diameter, m.sieve->aperture())));
      else if (!m.walls.empty()) floor_top = m.walls[0].point.y();
      const bool closed = !m.box.periodic[1] && m.box.hi[1] > m.box.lo[1];
      const double gy = m.gravity ? -m.gravity->y() : 0.0;
      const double max_time = p.max_time > 0 ? p.max_time : 2.0;
      if (closed) {
        const double volume = area * std::max(0.0, m.box.hi[1] - floor_top);
        const double fit = std::floor(kRandomClosePacking * volume / vp);
        if (p.count > fit)
          t.fail("count", fmt::format("{} spheres of {:g} m do not fit in the box above the floor ({:.4g} m^3, box.hi.y = {:g} m)",
                                      p.count, p.diameter, volume, m.box.hi[1]),
                 fmt::format("pour.count <= {:.0f} (random close packing, solid fraction {:g}, of the box above the floor)",
                             fit, kRandomClosePacking));
      } else if (gy > 0 && area > 0) {
        const double fall = 0.5 * gy * max_time * max_time;  // m fallen in max_time from rest
        const double column = p.count * vp / (area * kInsertionSolidFraction);
        const double fit = std::floor(fall * area * kInsertionSolidFraction / vp);
        if (p.height == 0 && column > fall)
          t.fail("count", fmt::format("{} spheres of {:g} m make an insertion column {:.4g} m tall, which takes {:.3g} s to fall "
                                      "to the floor",
                                      p.count, p.diameter, column, std::sqrt(2 * column / gy)),
                 fmt::format("pour.count <= {:.0f} (a column that falls within pour.max_time = {:g} s), or a longer pour.max_time",
                             fit, max_time));
      }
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
      ig.rtol = t.number("rtol", between(kCvodeMinTolerance, kCvodeMaxRtol, "1; below 100*DBL_EPSILON CVODE cannot deliver it (CV_TOO_MUCH_ACC); above 1e-2 the error test admits a velocity error of a large part of the impact speed per step and resolves no contact"), 1e-6);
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
    sc.watchdog.max_overlap_ratio = t.number("max_overlap", between(0, 0.5, "of the sphere diameter, the smaller of a pair", true), 0.1);
    sc.watchdog.max_energy_rise = t.number("max_energy_rise", nonnegative("of the energy scale; 0 = no check"), 1.0);
    t.finish(keys::watchdog);
  }

  top.finish(keys::top);

  // Consistency across tables.
  if (sc.particles.size() == 0 && !sc.pour && sc.packing.empty()) {
    const auto [file, line] = key_place(sc, "run.packing", "run.procedure", "run.duration");
    throw SceneError(file, line, "particle", "no particles", "[[particle]] entries, a [pour] table or run.packing");
  }
  const double dmax = std::max(2 * sc.particles.max_radius(), sc.pour ? sc.pour->diameter : 0.0);
  for (int k = 0; k < 3; ++k)
    if (m.box.periodic[k] && m.box.length(k) <= 2 * dmax) {
      // The sieve's cell sets x and z; [box] the rest.
      const auto [file, line] = m.sieve && k != 1 ? key_place(sc, "sieve.apertures", "sieve.pitch")
                                                  : key_place(sc, "box.hi", "box.lo", "box.periodic");
      throw SceneError(file, line, "box", "periodic length " + std::to_string(m.box.length(k)) + " m along " +
                                           std::string(1, char('x' + k)),
                       "more than two largest diameters (" + std::to_string(2 * dmax) + " m)");
    }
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

namespace {

// A fixed step must resolve each moving boundary (kMaxFloorStep, kMinStepsPerPeriod): a floor that
// jumps by a large part of a bump between steps, or vibrates faster than the step samples it, runs
// away unnoticed (alpha = 1e6 put the mesh 7.7 km above the bed at 7.7e5 m/s, and the run ended
// "all passed"). The refusal names the motion key, the largest value this dt resolves, and dt's keys.
void check_motion_resolution(const Scene& sc) {
  const double dt = sc.integrator.dt;
  if (sc.integrator.kind != IntegratorKind::fixed || !(dt > 0) || sc.particles.size() == 0) return;
  const std::string steps = "or a smaller integrator.dt (a larger integrator.steps_per_collision)";
  auto given = [&](const std::string& key) {
    const auto it = sc.motion_parameters.find(key);
    return it == sc.motion_parameters.end() ? 0.0 : it->second;
  };
  auto check = [&](const BoundaryMotion& mo, const std::string& table, double scale, const std::string& scale_name) {
    const bool thesis = sc.key_lines.count(table + ".alpha") > 0;
    double speed2 = 0, fmax = 0;
    for (int k = 0; k < 3; ++k) {
      speed2 += mo.velocity_amplitude[k] * mo.velocity_amplitude[k];
      fmax = std::max(fmax, mo.frequency[k]);
    }
    const double speed = std::sqrt(speed2);  // the peak speed, at most
    const double step = speed * dt;
    if (step > kMaxFloorStep * scale) {
      const std::string key = table + (thesis ? ".alpha" : ".velocity_amplitude");
      const auto [file, line] = key_place(sc, key);
      throw SceneError(file, line, key,
                       fmt::format("peak speed {:.4g} m/s moves the {} {:.3g} m per step of dt = {:.4g} s, {:.3g}% of {} ({:.4g} m)",
                                   speed, table == "sieve.motion" ? "mesh" : "wall", step, dt, 100 * step / scale, scale_name, scale),
                       fmt::format("{} <= {:.4g} at this dt (the boundary moves at most {:g}% of {} per step), {}",
                                   thesis ? "alpha" : "|velocity_amplitude|",
                                   (thesis ? given(table + ".alpha") : speed) * kMaxFloorStep * scale / step,
                                   100 * kMaxFloorStep, scale_name, steps));
    }
    if (fmax > 0 && 1.0 / (fmax * dt) < kMinStepsPerPeriod) {
      const std::string key = table + (thesis ? ".gamma" : ".frequency");
      const auto [file, line] = key_place(sc, key);
      throw SceneError(file, line, key,
                       fmt::format("frequency {:.4g} Hz: a period of {:.3g} steps of dt = {:.4g} s", fmax, 1.0 / (fmax * dt), dt),
                       fmt::format("{} <= {:.4g} at this dt (at least {:g} steps per period), {}", thesis ? "gamma" : "frequency",
                                   (thesis ? given(table + ".gamma") : fmax) / (fmax * dt * kMinStepsPerPeriod),
                                   kMinStepsPerPeriod, steps));
    }
  };
  if (sc.model.sieve && sc.model.sieve->motion.moving())
    check(sc.model.sieve->motion, "sieve.motion", sc.model.sieve->bump_diameter, "the bump diameter");
  for (std::size_t w = 0; w < sc.model.walls.size(); ++w)
    if (sc.model.walls[w].motion.moving())
      check(sc.model.walls[w].motion, fmt::format("wall[{}].motion", w), 2 * sc.particles.min_radius(),
            "the smallest sphere's diameter");
}

}  // namespace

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
    throw SceneError(key_place(sc, "integrator.steps_per_collision", "material[0].normal_model").first,
                     key_place(sc, "integrator.steps_per_collision", "material[0].normal_model").second, "integrator.dt",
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
  const auto step_place = key_place(sc, "integrator.dt", "integrator.steps_per_collision");
  const std::string& step_file = step_place.first;  // named, not bound: the lambda below captures them
  const int step_line = step_place.second;
  if (ig.dt >= b.dt_max)
    throw SceneError(step_file, step_line, step_key,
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
    throw SceneError(step_file, step_line, step_key,
                     fmt::format("dt = {:g} s resolves the {} contact (e = {:g}, t_c = {:g} s) in n = {:g} steps: "
                                 "predicted restitution error {:.3g} % (|de|/e <= (w1 dt)^2/4 (1 + 1/e^2), "
                                 "w1 dt = pi (1+e)/(2n))",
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
    if (value > 0 && value < ig.dt) {
      const auto [file, line] = key_place(sc, key);
      throw SceneError(file, line, key, fmt::format("{:g} s is shorter than one time step", value),
                       fmt::format("0 (the default) or at least dt = {:g} s", ig.dt));
    }
  check_motion_resolution(sc);
}

// A regular file (a FIFO would block for ever, a directory or /proc/self/mem read as empty and be
// reported as "material: missing") of at most kMaxSceneBytes, read without error.
std::string read_toml_file(const std::string& path, const std::string& allowed) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw SceneError(path, 0, "(file)", fmt::format("cannot be opened ({})", std::strerror(errno)), allowed);
  if (S_ISDIR(st.st_mode)) throw SceneError(path, 0, "(file)", "is a directory, not a regular file", allowed);
  if (!S_ISREG(st.st_mode))
    throw SceneError(path, 0, "(file)", "is not a regular file (a FIFO, socket or device)", allowed);
  const std::string too_big = fmt::format("at most {} MiB", kMaxSceneBytes >> 20);
  if (static_cast<std::uintmax_t>(st.st_size) > kMaxSceneBytes)
    throw SceneError(path, 0, "(file)", fmt::format("{} bytes", st.st_size), too_big);
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw SceneError(path, 0, "(file)", fmt::format("cannot be opened ({})", std::strerror(errno)), allowed);
  std::string text;
  char buf[65536];
  std::size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, f)) > 0 && text.size() <= kMaxSceneBytes) text.append(buf, got);
  const int err = std::ferror(f) ? errno : 0;
  std::fclose(f);
  if (err != 0 || (text.empty() && st.st_size > 0))
    throw SceneError(path, 0, "(file)", fmt::format("cannot be read ({})", std::strerror(err ? err : EIO)), allowed);
  if (text.size() > kMaxSceneBytes) throw SceneError(path, 0, "(file)", "more than " + too_big, too_big);
  return text;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& sets) {
  return parse_scene(read_toml_file(path, "a readable TOML scene file"), path, sets);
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
