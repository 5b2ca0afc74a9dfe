// A scene in motion: the state, the force evaluation and the integrator, advanced in time with a
// numerical watchdog. Observers see every step (collision counting) and every output time.
#pragma once
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "integrate/dynamics.hpp"
#include "integrate/fixed_step.hpp"
#include "io/scene.hpp"

namespace sievedem {

// A numerical blow-up: stops the run; never written out as data.
class NumericalFault : public std::runtime_error {
 public:
  NumericalFault(const std::string& what, double t, long step)
      : std::runtime_error(what), time(t), step(step) {}
  double time;
  long step;
};

struct WatchdogSettings {
  double max_overlap_ratio = 0.1;  // overlap / smaller diameter beyond which a run stops
};

class Simulation;

class Observer {
 public:
  virtual ~Observer() = default;
  virtual void on_step(const Simulation&, const EvaluationStats&) {}
  virtual void on_output(const Simulation&) {}
};


class Simulation {
 public:
  explicit Simulation(const Scene& scene);
  ~Simulation();

  // Advances to t_end, calling observers after each step and at each multiple of `interval`
  // (0 = never; output times are counted from t = 0). progress(fraction) is called about every
  // 0.1 s of wall time.
  void run_until(double t_end, double interval, Observer* observer,
                 const std::function<void(double)>& progress = {});

  double time() const { return t_; }
  const State& state() const { return state_; }
  State& state() { return state_; }
  const Dynamics& dynamics() const { return *dyn_; }
  Dynamics& dynamics() { return *dyn_; }
  const TimeIntegrator& integrator() const { return *integrator_; }
  TimeIntegrator& integrator() { return *integrator_; }
  FixedStep* fixed_step() { return dynamic_cast<FixedStep*>(integrator_.get()); }
  const Scene& scene() const { return scene_; }
  double wall_seconds() const { return wall_; }
  double dt() const { return integrator_->step_size(); }
  void set_time(double t) { t_ = t; }
  WatchdogSettings& watchdog() { return watchdog_; }
  // A flag (set by a signal handler) that makes run_until return after the current step.
  void set_stop_flag(const std::atomic<bool>* flag) { stop_ = flag; }
  bool stopped() const { return stop_ && stop_->load(); }

  // Removes particles whose centre is below the sieve plane by more than their diameter
  // (passed the mesh); returns their (id, velocity) and time for the passage log.
  struct Passed {
    int64_t id;
    double time;
    Vec3 velocity;
  };
  std::vector<Passed> remove_passed();
  // Passages since the last call (the run loop removes passed particles after every step).
  std::vector<Passed> take_passages() const { return std::move(passages_); }

 private:
  void check(const EvaluationStats& stats) const;
  Scene scene_;
  State state_;
  std::unique_ptr<Dynamics> dyn_;
  std::unique_ptr<TimeIntegrator> integrator_;
  WatchdogSettings watchdog_;
  double t_ = 0;
  double wall_ = 0;
  mutable std::vector<Passed> passages_;
  const std::atomic<bool>* stop_ = nullptr;  // drained by the observer that logs them
};

}  // namespace sievedem
