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

#include "integrate/dynamics.hpp"
#include "integrate/fixed_step.hpp"
#include "io/scene.hpp"

namespace sievedem {

// The particles and state a numerical fault left, for the diagnostic snapshot.
struct FaultSnapshot {
  Particles particles;
  State state;
};

// A numerical blow-up: stops the run; never written out as data (the run loop writes the snapshot
// beside the last good checkpoint, as a diagnostic).
class NumericalFault : public std::runtime_error {
 public:
  enum class Kind { non_finite, overlap, energy_growth, left_box, integrator };  // integrator: a stalled or failed step
  NumericalFault(const std::string& what, double t, long step)
      : std::runtime_error(what), time(t), step(step) {}
  NumericalFault(Kind kind, const std::string& what, double t, long step, std::vector<int64_t> ids,
                 std::shared_ptr<const FaultSnapshot> snapshot)
      : std::runtime_error(what), time(t), step(step), kind(kind), ids(std::move(ids)),
        snapshot(std::move(snapshot)) {}
  double time;
  long step;
  Kind kind = Kind::non_finite;
  std::vector<int64_t> ids;                        // the particles it names
  std::shared_ptr<const FaultSnapshot> snapshot;  // the state after the failed step (may be null)
};

// What stops a run (checked after every step):
// - a non-finite position, velocity or angular velocity;
// - an overlap beyond max_overlap_ratio of the flowing sphere's diameter (sphere–sphere: the smaller
//   of the two; sphere–bump and sphere–wall: the sphere's, never the bump's); the message names the
//   contact kind and partner and compares the overlap with the impact overlap v·√(m*/K1) of the
//   fastest approach in the bed and the step with its accuracy bound (walton_restitution_error), so
//   that a load on a soft spring is not blamed on the time step;
// - a centre outside the box on an axis the box bounds and does not wrap (never the sieve's y axis,
//   where passing through the mesh is the point), when check_bounds;
// - total energy E = E_kin + E_rot + E_elastic − Σ m g·x rising more than max_energy_rise·E_scale above
//   its lowest value since the start of the run_until call (or the last removal), when nothing does work
//   on the particles: no wall or mesh moves, the normal law is not the energy-adding thesis reset, gravity
//   has no periodic component (either integrator: CVODE's error test does not see a mislocated
//   switch, issue 14). E_scale = E_kin + E_rot + E_elastic + Σ m |g| d after the first step: the energy in
//   motion plus that which lifts every sphere by its diameter. The bound 1 (energy may not double) sits
//   above the transient error of a stable symplectic step, which peaks within one contact at about
//   ω·dt·E (symplectic Euler's staggered energy) or (ω·dt)²/4·E (velocity Verlet): measured on the
//   two-sphere scene at n = 3, 0.66 and 0.22; on the thesis bed at rest at n = 3, 0.016; an unstable
//   step grows E geometrically and crosses it within a few steps. 0 turns the check off.
struct WatchdogSettings {
  double max_overlap_ratio = 0.1;  // overlap / the sphere diameter (above) beyond which a run stops
  double max_energy_rise = 1.0;    // of E_scale; 0 = no energy check
  bool check_bounds = true;        // centres inside the box's bounded, non-periodic axes
};

// Overlap statistics of one contact kind over the steps of the run (carried through a checkpoint,
// so a restarted run's equal an uninterrupted one's): every contact at every step counts once in
// the histogram.
struct OverlapSummary {
  static constexpr double kReportRatio = 0.01;  // time_above counts steps with any α > 0.01·d
  double max_ratio = 0.0;                       // largest α/d
  uint64_t histogram[OverlapKindStats::kBins] = {};
  double time_above = 0.0;                      // s
  uint64_t samples() const;
  // The upper edge of the bin holding the p-quantile of contact-steps (0 when there were none):
  // an upper bound on the quantile, within one bin (a quarter octave, 19 %) of it.
  double quantile(double p) const;
  void add(const OverlapKindStats& s, double dt);
};
// "sphere-sphere", "sphere-bump", "sphere-wall" for ContactEvent::Kind.
const char* contact_kind_name(int kind);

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
  };
  std::vector<Passed> remove_passed();
  // Passages since the last call (the run loop removes passed particles after every step).
  std::vector<Passed> take_passages() const { return std::move(passages_); }

 private:
  void check(const EvaluationStats& stats);
  [[noreturn]] void fault(NumericalFault::Kind kind, const std::string& what, std::vector<int64_t> ids) const;
  std::string overlap_cause(int kind, int i, int j, double ratio) const;
  double energy(const EvaluationStats& stats, double* scale) const;
  Scene scene_;
  State state_;
  std::unique_ptr<Dynamics> dyn_;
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
  const std::atomic<bool>* stop_ = nullptr;  // drained by the observer that logs them
};

}  // namespace sievedem
