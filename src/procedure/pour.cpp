#include "procedure/pour.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "core/constants.hpp"
#include "run/simulation.hpp"

namespace sievedem {

namespace {

// Solid fraction of the random insertion column at full size: loose enough that radius growth
// resolves the overlaps quickly, dense enough that the fall is short.
constexpr double kInsertionSolidFraction = 0.4;

}  // namespace

std::vector<double> starting_radii(State& s, const Particles& p, const PeriodicBox& box, const std::vector<double>& rset,
                                   bool unequal, const std::function<void(int)>& redraw, int max_rounds) {
  const int n = static_cast<int>(rset.size());
  for (int round = 0;; ++round) {
    std::vector<double> r0 = rset;
    const std::vector<IndexPair> pairs = cell_list_pairs(s, p, box, 0.0);  // centres closer than r_i + r_j
    std::vector<double> dist(pairs.size());
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const IndexPair& q = pairs[k];
      Vec3 d = s.pos().col(q.j) - s.pos().col(q.i);
      box.min_image(d);
      dist[k] = d.norm();
      const double sum = rset[q.i] + rset[q.j];
      const double share_i = unequal ? rset[q.i] / sum : 0.5, share_j = unequal ? rset[q.j] / sum : 0.5;
      r0[q.i] = std::min(r0[q.i], dist[k] * share_i);
      r0[q.j] = std::min(r0[q.j], dist[k] * share_j);
    }
    for (int i = 0; i < n; ++i) r0[i] = std::max(r0[i], 0.05 * rset[i]);  // coincident centres: start small, not at zero
    // Only the 5 % floor can make a pair overlap at the start: draw the later sphere of each such pair again.
    std::vector<int> again;
    for (std::size_t k = 0; k < pairs.size(); ++k)
      if (dist[k] < r0[pairs[k].i] + r0[pairs[k].j]) again.push_back(std::max(pairs[k].i, pairs[k].j));
    if (again.empty()) return r0;
    if (round + 1 >= max_rounds)
      throw std::runtime_error(fmt::format(
          "pour: {} pair(s) of starting centres still closer than 5 % of their radii after {} redraws; "
          "raise pour.height (a taller insertion column)", again.size(), max_rounds));
    std::sort(again.begin(), again.end());
    again.erase(std::unique(again.begin(), again.end()), again.end());
    for (int j : again) redraw(j);
  }
}

Packing pour(const Scene& scene_in, PourReport& rep,
             const std::function<void(const std::string&, double, const std::string&)>& progress,
             const std::atomic<bool>* stop) {
  auto stopped = [stop] { return stop && stop->load(); };
  const PourSettings& ps = *scene_in.pour;
  Scene sc = scene_in;
  // The pour runs on a closed, still sieve.
  if (sc.model.sieve) {
    SieveMesh& sv = *sc.model.sieve;
    sv.bump_diameter = SieveMesh::aperture_factor(sv.lattice) * sv.pitch - ps.aperture;
    sv.motion = BoundaryMotion{};
  }
  for (auto& w : sc.model.walls) w.motion = BoundaryMotion{};
  const double r = 0.5 * ps.diameter;
  const double area = sc.model.box.length(0) * sc.model.box.length(2);
  double floor_top = 0;
  if (sc.model.sieve) floor_top = sc.model.sieve->floor_y + 0.5 * sc.model.sieve->bump_diameter;
  else if (!sc.model.walls.empty()) floor_top = sc.model.walls[0].point.y();
  // A size distribution (ps.diameters, drawn when the scene was read): each sphere its own radius
  // and material; the column's height from the mean volume.
  const bool poly = ps.polydisperse();
  const double vp = poly ? ps.mean_volume() : M_PI * ps.diameter * ps.diameter * ps.diameter / 6.0;
  const double height = ps.height > 0 ? ps.height : ps.count * vp / (area * kInsertionSolidFraction);

  // Random centres (subroutine Init).
  std::mt19937_64 rng(ps.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Particles p;
  State s(ps.count);
  const double density = sc.model.materials[ps.material].density;
  std::vector<double> rset(ps.count, r);  // the set radii
  for (int i = 0; i < ps.count; ++i) {
    if (poly) {
      rset[i] = 0.5 * ps.diameters[i];
      p.add(i, ps.materials[i], ps.diameters[i], sc.model.materials[ps.materials[i]].density);
    } else {
      p.add(i, ps.material, ps.diameter, density);
    }
    s.pos()(0, i) = sc.model.box.lo[0] + u(rng) * sc.model.box.length(0);
    s.pos()(1, i) = floor_top + rset[i] + u(rng) * height;
    s.pos()(2, i) = sc.model.box.lo[2] + u(rng) * sc.model.box.length(2);
  }
  const std::vector<double> r0 = starting_radii(s, p, sc.model.box, rset, poly, [&](int j) {
    s.pos()(0, j) = sc.model.box.lo[0] + u(rng) * sc.model.box.length(0);
    s.pos()(1, j) = floor_top + rset[j] + u(rng) * height;
    s.pos()(2, j) = sc.model.box.lo[2] + u(rng) * sc.model.box.length(2);
  });

  // Growth (Findrad) without gravity.
  Scene grow = sc;
  grow.model.gravity.reset();
  grow.neighbor.sort_every = 0;  // the radii below are set by index
  install_particles(grow, p, s);
  const double t_grow = ps.growth_time > 0 ? ps.growth_time : 0.02;
  {
    Particles start = p;
    start.radius = r0;
    grow.particles = start;
    Simulation sim(grow);
    sim.set_stop_flag(stop);
    const long steps = std::max(1L, std::lround(t_grow / sim.dt()));
    std::vector<double> radius(ps.count);
    EvaluationStats stats;
    if (progress) progress("pour: growing radii", -1, "");
    for (long k = 1; k <= steps; ++k) {
      const double f = double(k) / steps;
      for (int i = 0; i < ps.count; ++i) radius[i] = r0[i] + (rset[i] - r0[i]) * f;
      sim.dynamics().set_radii(sim.state(), radius, sim.time());
      sim.run_until(sim.time() + sim.dt(), 0.0, nullptr);
      if (stopped()) break;
      if (progress && (k % 200 == 0 || k == steps)) progress("pour: growing radii", f, "");
    }
    rep.growth_time = sim.time();
    rep.steps += sim.integrator().counters().steps;
    rep.wall_seconds += sim.wall_seconds();
    s = sim.state();
  }
  if (stopped()) {
    rep.interrupted = true;
    Packing partial;
    partial.particles = p;
    partial.state = s;
    return partial;
  }
  s.vel().setZero();
  s.omega().setZero();

  // Settle under gravity.
  Scene settle = sc;
  install_particles(settle, p, s);
  Simulation sim(settle);
  sim.set_stop_flag(stop);
  // The threshold's m and d: the sphere's, or the mean mass and σ (the number-mean diameter) of a distribution.
  double m = p.mass[0];
  if (poly) {
    m = 0;
    for (double mi : p.mass) m += mi;
    m /= ps.count;
  }
  const double g = settle.model.gravity ? settle.model.gravity->norm() : kDefaultGravity;
  const double threshold = ps.kinetic_energy_threshold > 0 ? ps.kinetic_energy_threshold : 1e-6 * m * g * ps.diameter;
  const double t_max = ps.max_time > 0 ? ps.max_time : 2.0;
  const double chunk = 0.005;
  if (progress) progress("pour: settling", -1, "");
  double ke = 0;
  // run_until ends within half a step of its target: a tighter test never ends at t_max.
  while (sim.time() < t_max - 0.5 * sim.dt()) {
    sim.run_until(std::min(t_max, sim.time() + chunk), 0.0, nullptr);
    if (stopped()) {
      rep.interrupted = true;
      break;
    }
    ke = (kinetic_energy(sim.state(), sim.dynamics().particles()) +
          rotational_energy(sim.state(), sim.dynamics().particles())) / ps.count;
    if (progress)
      progress("pour: settling", std::nan(""),  // it ends when settled: no fraction to show
               fmt::format("t = {:.3f} of at most {:g} s, KE/particle {:.2g} J (settled below {:.2g} J)", sim.time(),
                           t_max, ke, threshold));
    if (ke < threshold) {
      rep.settled = true;
      break;
    }
  }
  rep.settle_time = sim.time();
  rep.kinetic_energy_per_particle = ke;
  rep.steps += sim.integrator().counters().steps;
  rep.wall_seconds += sim.wall_seconds();
  Packing out;
  out.particles = sim.dynamics().particles();
  out.state = sim.state();
  return out;
}

}  // namespace sievedem
