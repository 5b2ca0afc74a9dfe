#include "scene/build.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "integrate/fixed_step.hpp"

namespace sievedem {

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

// dt and n of a fixed step from the particles present (t_c of the lightest sphere's contact), and
// the refusals: dt beyond the stability bound, a predicted restitution error beyond
// kMaxRestitutionError, an output interval shorter than dt, a boundary motion dt does not resolve.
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

}  // namespace

void build_scene(Scene& sc, const ParticleName& name_of) {
  Model& m = sc.model;
  m.build_laws();
  const IntegratorSettings as_read = sc.integrator;
  if (sc.particles.size() > 0) {
    resolve_time_step(sc);
    check_start_state(sc, name_of);
  } else if (sc.pour) {
    // The pour's spheres exist only once it runs: check its time step now, on one of them.
    Scene trial = sc;
    pour_trial_particle(*sc.pour, m, trial.particles);
    trial.state = State(1);
    resolve_time_step(trial);
  }
  if (sc.feed) {
    // The fed spheres exist only once the run inserts them: dt from the lightest of them and the
    // scene's own particles, resolved from the step keys as read.
    Scene trial = sc;
    trial.integrator = as_read;
    pour_trial_particle(sc.feed->size, m, trial.particles);
    trial.state = State(trial.particles.size());
    resolve_time_step(trial);
    sc.integrator = trial.integrator;
    // The default skin (0.2 of the smallest radius, rebuild_rule.hpp) is taken from the spheres
    // present when the force field is made: none, or only the scene's own, in a fed run. The
    // smallest of the pool and the scene's own spheres instead.
    if (sc.neighbor.skin == 0) {
      const PourSettings& p = sc.feed->size;
      double r = p.polydisperse() ? 0.5 * *std::min_element(p.diameters.begin(), p.diameters.end()) : 0.5 * p.diameter;
      if (sc.particles.size() > 0) r = std::min(r, sc.particles.min_radius());
      sc.neighbor.skin = 0.2 * r;
    }
  }
}

void pour_trial_particle(const PourSettings& ps, const Model& m, Particles& out) {
  if (!ps.polydisperse()) {
    out.add(0, ps.material, ps.diameter, m.materials[ps.material].density);
    return;
  }
  // The lightest sphere of the draw sets dt (resolve_time_step): the smallest mass over the spheres.
  std::size_t k = 0;
  double mk = HUGE_VAL;
  for (std::size_t i = 0; i < ps.diameters.size(); ++i) {
    const double mi = m.materials[ps.materials[i]].density * std::pow(ps.diameters[i], 3);
    if (mi < mk) mk = mi, k = i;
  }
  out.add(0, ps.materials[k], ps.diameters[k], m.materials[ps.materials[k]].density);
}

void install_particles(Scene& sc, Particles particles, State state) {
  sc.particles = std::move(particles);
  sc.state = std::move(state);
  resolve_time_step(sc);
}

}  // namespace sievedem
