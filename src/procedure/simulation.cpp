#include "procedure/simulation.hpp"

#include <fmt/format.h>

#include <cmath>

#include "integrate/make_integrator.hpp"

namespace sievedem {

Simulation::Simulation(const Scene& scene) : scene_(scene), state_(scene.state) {
  dyn_ = std::make_unique<Dynamics>(scene_.model, scene_.particles, scene_.neighbor);
  integrator_ = make_integrator(scene_, *dyn_, state_);
  dyn_->rebuild_neighbors(state_, t_);
}

Simulation::~Simulation() = default;

void Simulation::check(const EvaluationStats& stats) const {
  const Particles& p = dyn_->particles();
  if (stats.max_overlap_ratio > watchdog_.max_overlap_ratio) {
    const int i = stats.max_overlap_particle;
    throw NumericalFault(fmt::format("overlap of particle id {} reached {:.3g} of its smaller diameter (limit {:.3g}) at t = {:.9g} s, step {}: the time step is too large or the spheres too soft",
                                     i >= 0 ? p.id[i] : -1, stats.max_overlap_ratio, watchdog_.max_overlap_ratio, t_,
                                     integrator_->counters().steps),
                         t_, integrator_->counters().steps);
  }
  const auto& y = state_.data();
  for (std::size_t k = 0; k < 9 * state_.size(); ++k)
    if (!std::isfinite(y[k])) {
      const std::size_t i = (k % (3 * state_.size())) / 3;
      const char* what[] = {"position", "velocity", "angular velocity"};
      throw NumericalFault(fmt::format("non-finite {} of particle id {} at t = {:.9g} s, step {}",
                                       what[k / (3 * state_.size())], p.id[i], t_, integrator_->counters().steps),
                           t_, integrator_->counters().steps);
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
  const double half = 0.5 * integrator_->step_size();
  auto next_output = [&](double t) {
    return interval > 0 ? interval * (std::floor((t + half) / interval) + 1) : HUGE_VAL;
  };
  double t_out = next_output(t_);
  EvaluationStats stats;
  long k = 0;
  while (t_ < t_end - 0.5 * integrator_->step_size()) {
    if (stop_ && stop_->load()) break;
    integrator_->advance(*dyn_, state_, t_, std::min(t_out, t_end), stats);
    check(stats);
    if (obs) obs->on_step(*this, stats);  // before removals: stats hold this step's indices
    if (scene_.model.sieve) {
      auto gone = remove_passed();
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
