#include <fmt/format.h>

#include <cmath>

#include "contact/time_step.hpp"
#include "integrate/fixed_step.hpp"
#include "scene/scene.hpp"

namespace sievedem {

std::string shaking_phase(const Scene& sc) {
  if (sc.model.sieve) return "shake";
  for (const auto& w : sc.model.walls)
    if (w.motion.moving()) return "vibrate";
  return "run";
}

namespace {

// The procedure `run` carries out (run_scene.cpp decides the same way): a run.packing is shaken
// without pouring, even when the scene has a [pour] table.
std::string procedure_text(const Scene& sc) {
  if (sc.pour && !sc.shake) return "pour only";
  if (!sc.packing.empty() && sc.shake) return shaking_phase(sc) + " from packing " + sc.packing;
  if (sc.pour) return "pour then " + shaking_phase(sc);
  return shaking_phase(sc);
}

// The time-step lines of a fixed step whose dt is resolved (ig.dt > 0 for the particles in sc).
std::string time_step_text(const Scene& sc) {
  const Model& m = sc.model;
  const auto& ig = sc.integrator;
  std::string o = fmt::format("time step: dt = {:.6g} s, n = {:.4g} steps per collision (exact Walton t_c = {:.6g} s)\n",
                              ig.dt, ig.steps_per_collision, ig.contact_time);
  const Material& mat = m.materials[sc.particles.size() ? sc.particles.material[0] : 0];
  const double d = 2 * sc.particles.min_radius();
  o += fmt::format("thesis eq. 2-3-1 would call this dt n = {:.4g} (d the diameter) or {:.4g} (d the radius)\n",
                   thesis_steps_per_collision(ig.dt, mat.restitution, d, mat.density, mat.stiffness),
                   thesis_steps_per_collision(ig.dt, mat.restitution, d / 2, mat.density, mat.stiffness));
  const StabilityBound b = stability_bound(m, sc.particles);
  o += fmt::format("stability bound: dt < {:.6g} s (2/omega of the {})\n", b.dt_max, b.which);
  if (mat.normal_model == NormalModel::walton) {
    // The accuracy bound build_scene refuses past: |de|/e <= (w1 dt)^2/4 (1 + 1/e^2), w1 dt = pi (1+e)/(2n).
    const double e = mat.restitution;
    o += fmt::format("accuracy bound: predicted restitution error {:.3g} % at n = {:.4g} (refused above {:g} %: "
                     "n >= {:.4g}, dt <= {:.6g} s)\n",
                     100 * walton_restitution_error(e, ig.steps_per_collision), ig.steps_per_collision,
                     100 * kMaxRestitutionError, walton_min_steps(e, kMaxRestitutionError),
                     ig.contact_time / walton_min_steps(e, kMaxRestitutionError));
  }
  return o;
}

}  // namespace

std::string size_classes_text(const PourSettings& ps, const Model& m) {
  const SizeDistribution& s = ps.size;
  const std::size_t n = class_count(s.edges);
  std::vector<double> count(n, 0), mass(n, 0), dsum(n, 0);
  double mass_all = 0;
  for (std::size_t i = 0; i < ps.diameters.size(); ++i) {
    const int k = size_class(s.edges, ps.diameters[i]);
    const double d = ps.diameters[i], mi = m.materials[ps.materials[i]].density * M_PI * d * d * d / 6.0;
    mass_all += mi;
    if (k < 0) continue;
    count[k] += 1, mass[k] += mi, dsum[k] += d;
  }
  std::string o = "  realised size classes (class, d_min .. d_max m, mean d m, count, number fraction, mass fraction"
                  + std::string(s.law == SizeLaw::discrete ? ", material; asked number fraction" : "; law's number fraction") + "):\n";
  for (std::size_t k = 0; k < n; ++k) {
    const double asked = s.law == SizeLaw::discrete ? s.number_fractions[k] : size_cdf(s, s.edges[k + 1]) - size_cdf(s, s.edges[k]);
    o += fmt::format("  {:3d} {:10.4g} .. {:<10.4g} {:10.4g} {:8.0f} {:8.4f} {:8.4f}{}; {:.4f}\n", k + 1, s.edges[k], s.edges[k + 1],
                     count[k] > 0 ? dsum[k] / count[k] : 0.0, count[k], count[k] / ps.diameters.size(),
                     mass_all > 0 ? mass[k] / mass_all : 0.0,
                     s.law == SizeLaw::discrete ? " " + m.materials[s.materials[k]].name : std::string(), asked);
  }
  return o;
}

std::string describe(const Scene& sc) {
  const Model& m = sc.model;
  std::string o;
  o += fmt::format("scene {}\n", sc.path);
  const bool from_packing = !sc.packing.empty() && sc.shake;
  o += fmt::format("particles: {} {}", sc.particles.size(), from_packing ? "from the packing" : "explicit");
  if (sc.particles.size() > 0)
    o += fmt::format(", diameters {:.6g} .. {:.6g} m", 2 * sc.particles.min_radius(), 2 * sc.particles.max_radius());
  o += "\n";
  if (sc.pour && from_packing)
    o += "pour: the [pour] table is not run: the shake starts from run.packing\n";
  else if (sc.pour)
  {
    if (!sc.pour->polydisperse())
      o += fmt::format("pour: {} spheres of {:.6g} m, seed {}, pouring aperture {:.6g} m\n", sc.pour->count,
                       sc.pour->diameter, sc.pour->seed, sc.pour->aperture);
    else
      o += fmt::format("pour: {} spheres, {} size distribution, diameters {:.6g} .. {:.6g} m (number mean sigma {:.6g} m), "
                       "seed {}, pouring aperture {:.6g} m\n",
                       sc.pour->count, to_string(sc.pour->size.law), sc.pour->min_diameter(), sc.pour->max_diameter(),
                       sc.pour->diameter, sc.pour->seed, sc.pour->aperture) +
           size_classes_text(*sc.pour, m);
  }
  for (const auto& mat : m.materials)
    if (mat.normal_model == NormalModel::walton || mat.normal_model == NormalModel::walton_thesis_reset)
    o += fmt::format("material {}: density {} kg/m^3, K1 {} N/m, K2 {:.6g} N/m (e = {}), mu {}, K0 {:.6g} N/m (ratk {:.4g}), normal model {}\n",
                     mat.name, mat.density, mat.stiffness, mat.unloading_stiffness(), mat.restitution, mat.friction,
                     mat.tangential_stiffness(), mat.tangential_stiffness_ratio, to_string(mat.normal_model));
  const bool rot = m.needs_rotation();
  const ContactLaw& law0 = m.laws.empty() ? ContactLaw{} : m.laws[0];
  const char* normal_text = describe(law0.normal_model);
  o += fmt::format("contact model: normal {}; tangential {}\n", normal_text,
                   rot ? fmt::format("{} (with rotation)", to_string(law0.tangential_model))
                       : std::string("none (mu = 0: no tangential history, no rotation)"));
  for (const auto& mat : m.materials) {
    if (mat.normal_model == NormalModel::hooke)
      o += fmt::format("material {}: hooke kn {} N/m, gamma_n {} 1/s{}\n", mat.name, mat.stiffness, mat.gamma_n,
                       mat.tangential_model == TangentialModel::history && mat.friction > 0
                           ? fmt::format(", history kt {:.6g} N/m, gamma_t {} 1/s, dampflag {}", mat.tangential_stiffness(),
                                         mat.gamma_t, mat.tangential_damping ? 1 : 0)
                           : std::string());
    if (mat.normal_model == NormalModel::hertz)
      o += fmt::format("material {}: hertz E {} Pa, nu {}, e {} (Tsuji alpha {:.5g}){}\n", mat.name, mat.youngs_modulus,
                       mat.poisson_ratio, mat.restitution, tsuji_alpha(mat.restitution),
                       mat.tangential_model == TangentialModel::mindlin && mat.friction > 0
                           ? fmt::format(", mindlin kt = 8 G* a, damping ratio {}", mat.tangential_damping_ratio)
                           : std::string());
  }
  o += fmt::format("gravity: {}\n", m.gravity ? fmt::format("[{}, {}, {}] m/s^2", m.gravity->x(), m.gravity->y(), m.gravity->z())
                                              : std::string("none"));
  std::string per;
  for (int k = 0; k < 3; ++k)
    if (m.box.periodic[k]) per += fmt::format("{}{} [{:.6g}, {:.6g}) m", per.empty() ? "" : ", ", char('x' + k), m.box.lo[k], m.box.hi[k]);
  o += fmt::format("periodic axes: {}\n", per.empty() ? "none" : per);
  if (m.walls.empty() && !m.sieve) o += "boundaries: none (no wall search)\n";
  for (std::size_t i = 0; i < m.walls.size(); ++i) {
    const auto& w = m.walls[i];
    o += fmt::format("wall {}: plane through [{}, {}, {}] m, normal [{:.6g}, {:.6g}, {:.6g}]{}\n", i, w.point.x(), w.point.y(),
                     w.point.z(), w.normal.x(), w.normal.y(), w.normal.z(), w.motion.moving() ? ", moving" : "");
  }
  if (m.sieve) {
    const auto& s = *m.sieve;
    o += fmt::format("sieve: {} lattice, pitch S = {:.6g} m, {}, cell {:.6g} x {:.6g} m, bump diameter db2 = {:.6g} m, aperture S2 = {:.6g} m\n",
                     s.lattice == Lattice::rectangular ? "rectangular" : "triangular", s.pitch,
                     s.open_x() ? fmt::format("{} apertures along x (an open deck) x {} across", s.along_x(), s.apertures)
                                : fmt::format("{} apertures per side", s.apertures),
                     s.cell_x(),
                     s.cell_z(), s.bump_diameter, s.aperture());
    if (s.motion.moving())
      o += fmt::format("sieve motion: vamp [{:.10g}, {:.10g}, {:.10g}] m/s, frequency [{:.10g}, {:.10g}, {:.10g}] Hz\n",
                       s.motion.velocity_amplitude[0], s.motion.velocity_amplitude[1], s.motion.velocity_amplitude[2],
                       s.motion.frequency[0], s.motion.frequency[1], s.motion.frequency[2]);
  }
  const auto& ig = sc.integrator;
  if (ig.kind == IntegratorKind::fixed) {
    o += fmt::format("integrator: fixed step, {}\n", to_string(ig.scheme));
    if (ig.dt > 0 && sc.particles.size() > 0) {
      o += time_step_text(sc);
    } else if (sc.pour) {
      // (Also with an explicit dt: n, t_c and the bounds need a sphere, and a pour scene has none yet.)
      // The pour's spheres exist only once it runs; their dt is resolved as the run will resolve it,
      // by install_particles on one of them (diameter and material known).
      Scene trial = sc;
      Particles one;
      pour_trial_particle(*sc.pour, m, one);
      install_particles(trial, one, State(1));
      o += time_step_text(trial);
    } else if (sc.feed) {
      // The fed spheres exist only once the run inserts them: dt as build_scene resolved it, on the
      // feed's lightest sphere and the scene's own.
      Scene trial = sc;
      Particles with = sc.particles;
      pour_trial_particle(sc.feed->size, m, with);
      install_particles(trial, with, State(with.size()));
      o += time_step_text(trial);
    } else {
      o += fmt::format("time step: n = {:.4g} steps per collision (dt fixed once the particles are known)\n",
                       ig.steps_per_collision);
    }
  } else {
    o += fmt::format("integrator: {}, rtol {:.3g}, atol {:.3g}, max_step {}, events {}\n",
                     ig.method == CvodeMethod::adams ? "CVODE adams"
                     : ig.method == CvodeMethod::bdf ? "CVODE bdf"
                                                     : "ARKODE erk (Dormand-Prince 5(4))",
                     ig.rtol, ig.atol, ig.max_step, ig.events ? "on" : "off");
  }
  o += fmt::format("neighbour search: {}, rule {}\n", sc.neighbor.brute_force ? "all pairs" : "cell list + Verlet skin",
                   sc.neighbor.rule == NeighborRule::safe ? "safe (half the skin)" : "thesis (dtup = search/(2 vmax), <= 200 dt)");
  o += fmt::format("procedure: {}", procedure_text(sc));
  if (sc.shake) o += fmt::format(", duration {} s", sc.duration);
  o += "\n";
  // The sieve line above already gives db2 and S2: the reader's "S2 gives db2" note would repeat it.
  for (const auto& n : sc.notes)
    if (!(m.sieve && n.rfind("sieve: ", 0) == 0 && n.find(" gives ") != std::string::npos)) o += n + "\n";
  return o;
}

}  // namespace sievedem
