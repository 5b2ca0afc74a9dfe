#include "procedure/simulation.hpp"

#include <fmt/format.h>

#include <cmath>

namespace sievedem {

Simulation::Simulation(const Scene& scene) : scene_(scene), state_(scene.state) {
  dyn_ = std::make_unique<Dynamics>(scene_.model, scene_.particles, scene_.neighbor);
  if (scene_.integrator.kind != IntegratorKind::fixed)
    throw SceneError(scene_.path, 0, "integrator.kind", "\"cvode\"", "this build steps \"fixed\" only");
  stepper_ = std::make_unique<FixedStep>(scene_.integrator.scheme, scene_.integrator.dt);
  dyn_->rebuild_neighbors(state_, t_);
}

Simulation::~Simulation() = default;

void Simulation::check(const EvaluationStats& stats) const {
  const Particles& p = dyn_->particles();
  if (stats.max_overlap_ratio > watchdog_.max_overlap_ratio) {
    const int i = stats.max_overlap_particle;
    throw NumericalFault(fmt::format("overlap of particle id {} reached {:.3g} of its smaller diameter (limit {:.3g}) at t = {:.9g} s, step {}: the time step is too large or the spheres too soft",
                                     i >= 0 ? p.id[i] : -1, stats.max_overlap_ratio, watchdog_.max_overlap_ratio, t_,
                                     stepper_->counters().steps),
                         t_, stepper_->counters().steps);
  }
  const auto& y = state_.data();
  for (std::size_t k = 0; k < 9 * state_.size(); ++k)
    if (!std::isfinite(y[k])) {
      const std::size_t i = (k % (3 * state_.size())) / 3;
      const char* what[] = {"position", "velocity", "angular velocity"};
      throw NumericalFault(fmt::format("non-finite {} of particle id {} at t = {:.9g} s, step {}",
                                       what[k / (3 * state_.size())], p.id[i], t_, stepper_->counters().steps),
                           t_, stepper_->counters().steps);
    }
}

void Simulation::run_until(double t_end, double interval, Observer* obs,
                           const std::function<void(double)>& progress) {
  const auto wall0 = std::chrono::steady_clock::now();
  auto last_report = wall0;
  const double t_start = t_;
  const double dt = stepper_->dt();
  // Output times are multiples of the interval, counted in steps so that they do not drift.
  const long steps_per_output = interval > 0 ? std::max(1L, std::lround(interval / dt)) : 0;
  const long total_steps = std::lround((t_end - t_start) / dt);
  EvaluationStats stats;
  for (long k = 0; k < total_steps; ++k) {
    stepper_->step(*dyn_, state_, t_, stats);
    check(stats);
    if (obs) obs->on_step(*this, stats);
    if (steps_per_output > 0 && (stepper_->counters().steps % steps_per_output) == 0 && obs) obs->on_output(*this);
    if (progress && (k & 255) == 0) {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last_report).count() > 0.1) {
        last_report = now;
        progress(double(k) / total_steps);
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
    }
  }
  return out;
}

}  // namespace sievedem
