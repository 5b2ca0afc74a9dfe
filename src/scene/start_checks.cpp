#include "scene/start_checks.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "neighbor/cell_list.hpp"

namespace sievedem {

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

void check_start(const Scene& scene, const std::string& source) {
  check_start_state(scene, [&](std::size_t i) {
    return std::make_tuple(source, 0, "particle id " + std::to_string(scene.particles.id[i]));
  });
}

}  // namespace sievedem
