#include "scene/read_particles.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_set>

#include "core/constants.hpp"
#include "scene/keys.hpp"

namespace sievedem::reading {

namespace {

// Random close packing of equal spheres: no pour column can be denser than this solid fraction.
constexpr double kRandomClosePacking = 0.64;
// The pour's insertion column (pour.cpp's kInsertionSolidFraction): its height when pour.height is 0.
constexpr double kInsertionSolidFraction = 0.4;

// An array of numbers, each in r (at least min_size of them).
std::vector<double> numbers(Table& t, const std::string& k, const Range& r, std::size_t min_size) {
  const std::string allowed = fmt::format("an array of at least {} numbers, each {}", min_size, r.text());
  const toml::value& x = t.raw(k);
  if (!x.is_array() || x.as_array().size() < min_size) t.fail(k, show(x), allowed);
  std::vector<double> out;
  for (const toml::value& e : x.as_array()) {
    double d;
    if (e.is_floating()) d = e.as_floating();
    else if (e.is_integer()) d = static_cast<double>(e.as_integer());
    else t.fail(k, show(e) + " is not a number", allowed);
    if (beyond_double(e)) t.fail(k, show(e) + kBeyondDouble, allowed);
    if (!r.contains(d)) t.fail(k, show(e), allowed);
    out.push_back(d);
  }
  return out;
}

void increasing(Table& t, const std::string& k, const std::vector<double>& v) {
  for (std::size_t i = 1; i < v.size(); ++i)
    if (!(v[i] > v[i - 1]))
      t.fail(k, fmt::format("{:g} m after {:g} m", v[i], v[i - 1]), "strictly increasing values (m)");
}

}  // namespace

// [pour] diameter, or diameters with mass_fractions or number_fractions (and materials), or
// distribution = { kind, median, geometric_sd | d63, spread, min, max } with classes; then the draw
// (scene/size_distribution.hpp) and σ = the number-mean diameter of the draw.
void read_size_distribution(Table& t, PourSettings& p, const MaterialIndex& materials, const Model& model) {
  const Range size = between(1e-9, 100, "m", true);
  const int given = int(t.has("diameter")) + int(t.has("diameters")) + int(t.has("distribution"));
  // The table's own names ([pour] or [feed]).
  const std::string one_of = "exactly one of " + t.key("diameter") + ", " + t.key("diameters") +
                             " (with mass_fractions or number_fractions), " + t.key("distribution");
  if (given == 0) t.fail_missing("diameter", one_of);
  if (given > 1) t.fail(t.has("diameters") ? "diameters" : "distribution", "given with another size key", one_of);
  for (const char* k : {"mass_fractions", "number_fractions", "materials"})
    if (t.has(k) && !t.has("diameters")) t.fail(k, "given without " + t.key("diameters"), t.key("diameters") + " with it, or no " + std::string(k));
  if (t.has("classes") && !t.has("distribution"))
    t.fail("classes", "given without " + t.key("distribution"),
           "class edges only for a continuous " + t.key("distribution") + " (discrete classes are the diameters)");
  if (t.has("diameter")) {
    p.diameter = t.number("diameter", size);
    return;
  }
  SizeDistribution& s = p.size;
  if (t.has("diameters")) {
    s.law = SizeLaw::discrete;
    s.diameters = numbers(t, "diameters", size, 1);
    increasing(t, "diameters", s.diameters);
    const std::size_t n = s.diameters.size();
    if (t.has("mass_fractions") == t.has("number_fractions"))
      t.fail(t.has("mass_fractions") ? "number_fractions" : "diameters",
             t.has("mass_fractions") ? "given with " + t.key("mass_fractions") : std::string("no fractions"),
             "exactly one of " + t.key("mass_fractions") + ", " + t.key("number_fractions"));
    const std::string fk = t.has("mass_fractions") ? "mass_fractions" : "number_fractions";
    std::vector<double> f = numbers(t, fk, between(0, 1, "1"), n);
    if (f.size() != n) t.fail(fk, fmt::format("{} fractions for {} diameters", f.size(), n), fmt::format("{} fractions, one per diameter", n));
    // Fractions as written to 6 decimals sum to 1 within n·5e-7; renormalised to sum 1 exactly.
    double sum = 0;
    for (double x : f) sum += x;
    if (!(std::abs(sum - 1.0) <= 1e-6 * n))
      t.fail(fk, fmt::format("sum {:.9g}", sum), fmt::format("fractions summing to 1 (within {:g})", 1e-6 * n));
    s.materials.assign(n, p.material);
    if (t.has("materials")) {
      const toml::value& x = t.raw("materials");
      std::string allowed;
      for (const auto& kv : materials) allowed += (allowed.empty() ? "" : " | ") + ("\"" + kv.first + "\"");
      allowed = fmt::format("an array of {} [[material]] names, one per diameter ({})", n, allowed);
      if (!x.is_array() || x.as_array().size() != n) t.fail("materials", show(x), allowed);
      for (std::size_t k = 0; k < n; ++k) {
        const toml::value& e = x.as_array()[k];
        if (!e.is_string() || !materials.count(e.as_string().str)) t.fail("materials", show(e), allowed);
        s.materials[k] = materials.at(e.as_string().str);
      }
    }
    // Number fractions from mass fractions: n_k ∝ w_k / m_k, m_k = ρ_k π d_k³/6.
    if (fk == "mass_fractions") {
      double z = 0;
      for (std::size_t k = 0; k < n; ++k) z += f[k] / (model.materials[s.materials[k]].density * std::pow(s.diameters[k], 3));
      for (std::size_t k = 0; k < n; ++k)
        f[k] = f[k] / (model.materials[s.materials[k]].density * std::pow(s.diameters[k], 3)) / z;
    } else {
      for (double& x : f) x /= sum;
    }
    s.number_fractions = f;
    s.edges = discrete_edges(s.diameters);
    s.min = s.diameters.front(), s.max = s.diameters.back();
  } else {
    Table d = t.table("distribution");
    const std::vector<std::string> keys = {"kind", "median", "geometric_sd", "d63", "spread", "min", "max"};
    d.refuse_unknown(keys);
    s.law = d.choice<SizeLaw>("kind", {{"lognormal", SizeLaw::lognormal}, {"rosin_rammler", SizeLaw::rosin_rammler}},
                              SizeLaw::single);
    if (s.law == SizeLaw::single) d.fail_missing("kind", "\"lognormal\" | \"rosin_rammler\"");
    if (s.law == SizeLaw::lognormal) {
      s.median = d.number("median", size);
      s.geometric_sd = d.number("geometric_sd", between(1, 10, "1", true));
    } else {
      s.d63 = d.number("d63", size);
      s.spread = d.number("spread", between(0.1, 100, "1"));
    }
    s.min = d.number("min", size);
    s.max = d.number("max", between(s.min, 100, "m (above distribution.min)", true));
    d.finish(keys);
    // A truncation that keeps a sliver of the law redraws almost every time: refused below 1e-3.
    SizeDistribution whole = s;
    whole.min = 1e-300, whole.max = 1e300;
    const double kept = size_cdf(whole, s.max) - size_cdf(whole, s.min);
    if (!(kept >= 1e-3))
      d.fail("min", fmt::format("[{:g}, {:g}] m holds a fraction {:.3g} of the law", s.min, s.max, kept),
             "bounds holding at least 1e-3 of the law's number distribution");
    if (t.has("classes")) {
      s.edges = numbers(t, "classes", size, 2);
      increasing(t, "classes", s.edges);
      if (s.edges.front() > s.min || s.edges.back() < s.max)
        t.fail("classes", fmt::format("[{:g}, {:g}] m does not cover the bounds [{:g}, {:g}] m", s.edges.front(),
                                      s.edges.back(), s.min, s.max),
               "edges (m) from <= distribution.min to >= distribution.max");
    } else {
      for (int k = 0; k <= kDefaultClassBins; ++k)
        s.edges.push_back(k == 0 ? s.min : k == kDefaultClassBins ? s.max
                                                                 : s.min * std::pow(s.max / s.min, double(k) / kDefaultClassBins));
    }
  }
  try {
    draw_diameters(s, p.seed, p.count, p.material, p.diameters, p.materials);
  } catch (const std::runtime_error& e) {
    t.fail("distribution", e.what(), "bounds the law draws inside");
  }
  double sum = 0;
  for (double x : p.diameters) sum += x;
  p.diameter = sum / p.diameters.size();
}

std::vector<std::pair<std::string, int>> read_particles(Table& top, Scene& sc, const MaterialIndex& materials) {
  Model& m = sc.model;
  int64_t next_id = 0;
  std::vector<Vec3> x0, v0, w0;
  std::vector<std::pair<std::string, int>> particle_at;  // file and line of each position, for the start checks
  std::unordered_set<int64_t> ids;
  for (Table t : top.tables("particle")) {
    t.refuse_unknown(keys::particle);
    const int mat = default_material(t, "material", materials);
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
  return particle_at;
}

int read_pour(Table& top, Scene& sc, const MaterialIndex& materials) {
  Model& m = sc.model;
  int pour_aperture_line = 0;
  if (top.has("pour")) {
    Table t = top.table("pour");
    t.refuse_unknown(keys::pour);
    PourSettings p;
    p.count = static_cast<int>(t.integer("count", 1, 10000000));
    p.material = default_material(t, "material", materials);
    p.seed = static_cast<uint64_t>(t.integer("seed", 0, (1L << 62), 1));
    read_size_distribution(t, p, materials, m);
    p.aperture = t.number("aperture", between(0, p.min_diameter(), "m (below the pour diameter, the smallest of a size distribution)", true, true), 0.0);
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
      const double fraction = p.count * p.mean_volume() / (area * p.height);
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
      const double vp = p.mean_volume();
      double floor_top = 0;
      if (m.sieve) floor_top = m.sieve->floor_y + 0.5 * (SieveMesh::aperture_factor(m.sieve->lattice) * m.sieve->pitch - (p.aperture > 0 ? p.aperture : std::min(0.9 * p.min_diameter(), m.sieve->aperture())));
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
      p.aperture = std::min(0.9 * p.min_diameter(), m.sieve->aperture());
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
  return pour_aperture_line;
}

}  // namespace sievedem::reading
