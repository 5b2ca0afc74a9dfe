// A scene in motion: the state, the force evaluation and the integrator, advanced in time with a
// numerical watchdog. Observers see every step (collision counting) and every output time.
#pragma once
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "forces/force_field.hpp"
#include "integrate/fixed_step.hpp"
#include "integrate/integrator_settings.hpp"
#include "model/model.hpp"
#include "neighbor/rebuild_rule.hpp"
#include "run/observer.hpp"
#include "run/watchdog.hpp"

namespace sievedem {

// What a simulation is made of: the built model, the particles and their state, and how they are
// advanced and watched. A scene (scene/scene.hpp) is one, with its procedure and outputs besides.
struct SimulationSetup {
  std::string path;        // where it was read from, for messages
  Model model;
  Particles particles;
  State state;
  IntegratorSettings integrator;
  NeighborSettings neighbor;
  WatchdogSettings watchdog;
};

class Simulation {
 public:
  explicit Simulation(const SimulationSetup& setup);
  ~Simulation();

  // Advances to t_end, calling observers after each step and at each multiple of `interval`
  // (0 = never; output times are counted from t = 0). progress(fraction) is called about every
  // 0.1 s of wall time.
  void run_until(double t_end, double interval, Observer* observer,
                 const std::function<void(double)>& progress = {});

  double time() const { return t_; }
  const State& state() const { return state_; }
  State& state() { return state_; }
  const ForceField& dynamics() const { return *dyn_; }
  ForceField& dynamics() { return *dyn_; }
  const TimeIntegrator& integrator() const { return *integrator_; }
  TimeIntegrator& integrator() { return *integrator_; }
  FixedStep* fixed_step() { return dynamic_cast<FixedStep*>(integrator_.get()); }
  const SimulationSetup& setup() const { return setup_; }
  double wall_seconds() const { return wall_; }
  double dt() const { return integrator_->step_size(); }
  void set_time(double t) { t_ = t; }
  WatchdogSettings& watchdog() { return watchdog_; }
  const OverlapSummary& overlap_summary(int kind) const { return overlap_[kind]; }
  void restore_overlap_summary(int kind, const OverlapSummary& s) { overlap_[kind] = s; }
  // A flag (set by a signal handler) that makes run_until return after the current step.
  void set_stop_flag(const std::atomic<bool>* flag) { stop_ = flag; }
  bool stopped() const { return stop_ && stop_->load(); }

  // Removes particles whose centre is below the sieve plane by more than their diameter
  // (passed the mesh); returns their (id, velocity) and time for the passage log.
  struct Passed {
    int64_t id;
    double time;
    Vec3 velocity;
    Vec3 position = Vec3::Zero();  // m, the centre when it was removed
  };
  std::vector<Passed> remove_passed();
  // Removes particles whose centre is past the model's open end, x > discharge_x (an inclined
  // deck's discharge), unless already below the mesh plane by more than their radius; the run
  // loop does after every step, into take_discharges().
  std::vector<Passed> remove_discharged();
  std::vector<Passed> take_discharges() const { return std::move(discharges_); }
  // Appends a particle (a feed): it must touch nothing (its force is then its weight).
  void add_particle(int64_t id, int material, double diameter, const Vec3& x, const Vec3& v);
  // Called after every step's removals (a feed inserting spheres), before the output check.
  void set_feed(std::function<void(Simulation&)> feed) { feed_ = std::move(feed); }
  // Passages since the last call (the run loop removes passed particles after every step).
  std::vector<Passed> take_passages() const { return std::move(passages_); }

 private:
  void check(const EvaluationStats& stats);
  [[noreturn]] void fault(NumericalFault::Kind kind, const std::string& what, std::vector<int64_t> ids) const;
  std::string overlap_cause(int kind, int i, int j, double ratio) const;
  double energy(const EvaluationStats& stats, double* scale) const;
  SimulationSetup setup_;
  State state_;
  std::unique_ptr<ForceField> dyn_;
  std::unique_ptr<TimeIntegrator> integrator_;
  WatchdogSettings watchdog_;
  OverlapSummary overlap_[3];
  bool work_free_ = false;          // the energy check applies (see WatchdogSettings)
  std::vector<int> bounded_axes_;   // axes the box bounds without wrapping (not the sieve's y)
  bool energy_fresh_ = true;        // the next check starts a new energy baseline
  double energy_min_ = 0, energy_scale_ = 0;
  double t_ = 0;
  double wall_ = 0;
  mutable std::vector<Passed> passages_;
  mutable std::vector<Passed> discharges_;
  std::function<void(Simulation&)> feed_;
  const std::atomic<bool>* stop_ = nullptr;  // drained by the observer that logs them
};

}  // namespace sievedem
