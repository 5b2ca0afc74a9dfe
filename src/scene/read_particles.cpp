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

}  // namespace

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
    p.diameter = t.number("diameter", between(1e-9, 100, "m", true));
    p.material = default_material(t, "material", materials);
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
      const double fraction = p.count * kPi * std::pow(p.diameter, 3) / 6.0 / (area * p.height);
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
      const double vp = kPi * std::pow(p.diameter, 3) / 6.0;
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
  return pour_aperture_line;
}

}  // namespace sievedem::reading
