#include "procedure/simulation.hpp"

#include <fmt/format.h>

#include <cmath>

#include "integrate/make_integrator.hpp"

namespace sievedem {

Simulation::Simulation(const Scene& scene) : scene_(scene), state_(scene.state) {
  watchdog_.max_overlap_ratio = scene_.watchdog_max_overlap;
  watchdog_.max_energy_rise = scene_.watchdog_max_energy_rise;
  dyn_ = std::make_unique<Dynamics>(scene_.model, scene_.particles, scene_.neighbor);
  integrator_ = make_integrator(scene_, *dyn_, state_);
  dyn_->rebuild_neighbors(state_, t_);
  const Model& m = scene_.model;
  for (int k = 0; k < 3; ++k)
    if (!m.box.periodic[k] && m.box.hi[k] > m.box.lo[k] && !(m.sieve && k == 1)) bounded_axes_.push_back(k);
  work_free_ = true;  // both integrators: CVODE's error test does not see a mislocated switch (issue 14)
  for (const auto& w : m.walls) work_free_ = work_free_ && !w.motion.moving();
  if (m.sieve) work_free_ = work_free_ && !m.sieve->motion.moving();
  for (const auto& mat : m.materials) work_free_ = work_free_ && mat.normal_model != NormalModel::walton_thesis_reset;
  if (m.gravity)
    for (int k = 0; k < 3; ++k) work_free_ = work_free_ && !(m.box.periodic[k] && (*m.gravity)[k] != 0);
}

Simulation::~Simulation() = default;

void Simulation::fault(NumericalFault::Kind kind, const std::string& what, std::vector<int64_t> ids) const {
  auto snapshot = std::make_shared<FaultSnapshot>(FaultSnapshot{dyn_->particles(), state_});
  throw NumericalFault(kind, what, t_, integrator_->counters().steps, std::move(ids), std::move(snapshot));
}

// Total energy (J) for the watchdog: kinetic, rotational, elastic (the springs of the last force
// evaluation) and gravitational potential; *scale gets E_kin + E_rot + E_elastic + Σ m |g| d.
double Simulation::energy(const EvaluationStats& stats, double* scale) const {
  const Particles& p = dyn_->particles();
  const Vec3 g = scene_.model.gravity ? *scene_.model.gravity : Vec3::Zero();
  const double gn = g.norm();
  double motion = stats.elastic_energy, potential = 0, lift = 0;
  const auto x = state_.pos(), v = state_.vel(), w = state_.omega();
  for (std::size_t i = 0; i < state_.size(); ++i) {
    motion += 0.5 * p.mass[i] * v.col(i).squaredNorm() + 0.5 / p.inv_inertia[i] * w.col(i).squaredNorm();
    potential -= p.mass[i] * g.dot(x.col(i));
    lift += p.mass[i] * gn * 2 * p.radius[i];
  }
  *scale = motion + lift;
  return motion + potential;
}

void Simulation::check(const EvaluationStats& stats) {
  const Particles& p = dyn_->particles();
  const long step = integrator_->counters().steps;
  const auto& y = state_.data();
  for (std::size_t k = 0; k < 9 * state_.size(); ++k)
    if (!std::isfinite(y[k])) {
      const std::size_t i = (k % (3 * state_.size())) / 3;
      const char* what[] = {"position", "velocity", "angular velocity"};
      fault(NumericalFault::Kind::non_finite,
            fmt::format("non-finite {} of particle id {} ({}) at t = {:.9g} s, step {}", what[k / (3 * state_.size())],
                        p.id[i], y[k], t_, step),
            {p.id[i]});
    }
  if (stats.max_overlap_ratio > watchdog_.max_overlap_ratio) {
    const int i = stats.max_overlap_particle;
    fault(NumericalFault::Kind::overlap,
          fmt::format("overlap of particle id {} reached {:.3g} of its smaller diameter (limit {:.3g}) at t = {:.9g} s, step {}: the time step is too large or the spheres too soft",
                      i >= 0 ? p.id[i] : -1, stats.max_overlap_ratio, watchdog_.max_overlap_ratio, t_, step),
          {i >= 0 ? p.id[i] : -1});
  }
  if (watchdog_.check_bounds)
    for (int k : bounded_axes_) {
      const double lo = scene_.model.box.lo[k], hi = scene_.model.box.hi[k];
      for (std::size_t i = 0; i < state_.size(); ++i) {
        const double xk = state_.pos()(k, i);
        if (!(xk >= lo && xk <= hi))
          fault(NumericalFault::Kind::left_box,
                fmt::format("particle id {} left the box: {} = {:.9g} m outside [{:.9g}, {:.9g}] m (velocity {:.6g} m/s) at t = {:.9g} s, step {}",
                            p.id[i], char('x' + k), xk, lo, hi, state_.vel()(k, i), t_, step),
                {p.id[i]});
      }
    }
  if (work_free_ && watchdog_.max_energy_rise > 0) {
    double scale = 0;
    const double e = energy(stats, &scale);
    if (energy_fresh_) {
      energy_fresh_ = false;
      energy_min_ = e;
      energy_scale_ = scale;
    }
    energy_min_ = std::min(energy_min_, e);
    if (e - energy_min_ > watchdog_.max_energy_rise * energy_scale_) {
      // The particle that gained most kinetic energy is the likeliest culprit.
      std::size_t worst = 0;
      double ke = -1;
      for (std::size_t i = 0; i < state_.size(); ++i) {
        const double k = 0.5 * p.mass[i] * state_.vel().col(i).squaredNorm();
        if (k > ke) ke = k, worst = i;
      }
      fault(NumericalFault::Kind::energy_growth,
            fmt::format("total energy grew by {:.6g} J above its lowest value {:.9g} J with no work done on the particles, more than {:.3g} × the energy scale {:.6g} J, at t = {:.9g} s, step {}; the fastest particle is id {} ({:.6g} J kinetic): an unstable time step or contact law",
                        e - energy_min_, energy_min_, watchdog_.max_energy_rise, energy_scale_, t_, step,
                        state_.size() ? p.id[worst] : -1, ke),
            {state_.size() ? p.id[worst] : -1});
    }
  }
}

void Simulation::run_until(double t_end, double interval, Observer* obs,
                           const std::function<void(double)>& progress) {
  const auto wall0 = std::chrono::steady_clock::now();
  auto last_report = wall0;
  const double t_start = t_;
  // A fixed step lands on output times by counting steps; an adaptive one is stopped at them.
  // Output times are multiples of `interval` from t = 0, whatever t_end is, so that a run cut
  // into pieces (checkpoints, restarts) outputs at the same times as one that never stopped.
  // A time within half a step of an output time counts as that output time (already done).
  // The step size is read at each call: an adaptive integrator's changes from step to step.
  auto next_output = [&](double t) {
    const double half = 0.5 * integrator_->step_size();
    return interval > 0 ? interval * (std::floor((t + half) / interval) + 1) : HUGE_VAL;
  };
  double t_out = next_output(t_);
  energy_fresh_ = true;  // forces, radii or particles may have changed since the last call
  EvaluationStats stats;
  long k = 0;
  while (t_ < t_end - 0.5 * integrator_->step_size()) {
    if (stop_ && stop_->load()) break;
    integrator_->advance(*dyn_, state_, t_, std::min(t_out, t_end), stats);
    check(stats);
    if (obs) obs->on_step(*this, stats);  // before removals: stats hold this step's indices
    if (scene_.model.sieve) {
      auto gone = remove_passed();
      if (!gone.empty()) energy_fresh_ = true;  // a removed sphere takes its energy with it
      passages_.insert(passages_.end(), gone.begin(), gone.end());
    }
    if (interval > 0 && t_ >= t_out - 0.5 * integrator_->step_size()) {
      if (obs) obs->on_output(*this);
      t_out = next_output(t_out);
    }
    if (progress && (++k & 255) == 0) {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last_report).count() > 0.1) {
        last_report = now;
        progress((t_ - t_start) / (t_end - t_start));
      }
    }
  }
  if (progress) progress(1.0);
  wall_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
}

std::vector<Simulation::Passed> Simulation::remove_passed() {
  std::vector<Passed> out;
  if (!scene_.model.sieve) return out;
  const double floor_y = scene_.model.sieve->floor_y + scene_.model.sieve->motion.displacement(t_).y();
  for (std::size_t i = state_.size(); i-- > 0;) {
    const double r = dyn_->particles().radius[i];
    if (state_.pos()(1, i) < floor_y - 2 * r) {
      out.push_back({dyn_->particles().id[i], t_, state_.vel().col(i)});
      dyn_->remove_particle(state_, i);
      integrator_->on_particle_removed(i);
    }
  }
  return out;
}

}  // namespace sievedem
