// Fixed, collision-resolved time stepping on the state vector.
//   symplectic_euler (thesis 2.6.6, Integ1/Integ2): v ← v + (F/m)·dt, then x ← x + v·dt
//   velocity_verlet (LAMMPS, LIGGGHTS): half kick, drift, force, half kick
// For a velocity-independent force both are the same leapfrog map. Walton's force is continuous
// at its three kinks (contact start, loading/unloading switch, end) and only its slope jumps, so
// a kink costs (force rate)·dt² of impulse: the restitution error is second order in dt (third
// for e = 1 at whole n, where the start and end kinks cancel); verification/two_sphere measures it.
// A force that jumps (the thesis's α0 reset) makes it first order. Both are stable for an
// isolated contact while ω·dt < 2 with ω the stiffest contact frequency.
#pragma once
#include <string>

#include "contact/time_step.hpp"
#include "integrate/integrator_settings.hpp"
#include "integrate/time_integrator.hpp"

namespace sievedem {

class FixedStep : public TimeIntegrator {
 public:
  FixedStep(Scheme scheme, double dt) : scheme_(scheme), dt_(dt) {}
  Scheme scheme() const { return scheme_; }
  double dt() const { return dt_; }

  // One step from t to t + dt. Returns the stats of the force evaluation it made.
  void step(ForceField& dyn, State& s, double& t, EvaluationStats& stats);
  void advance(ForceField& dyn, State& s, double& t, double t_stop, EvaluationStats& stats) override {
    (void)t_stop;  // output times are whole numbers of steps
    step(dyn, s, t, stats);
  }
  const IntegratorCounters& counters() const override { return counters_; }
  IntegratorCounters& counters() { return counters_; }
  std::string name() const override { return to_string(scheme_); }
  double step_size() const override { return dt_; }
  void on_particle_removed(std::size_t k) override;
  void on_particle_added(const Vec3& force) override;

  // Verlet carries the last forces between steps: part of a checkpoint.
  bool primed() const { return primed_; }
  const Forces& last_forces() const { return forces_; }
  void restore(bool primed, Forces f) { primed_ = primed; forces_ = std::move(f); }

 private:
  void kick(const ForceField& dyn, State& s, double h) const;
  Scheme scheme_;
  double dt_;
  bool primed_ = false;
  Forces forces_;
  IntegratorCounters counters_;
};

// Largest stable fixed step for the stiffest isolated contact of the model: 2/ω_max.
struct StabilityBound {
  double dt_max = 0;   // s
  double omega = 0;    // rad/s
  std::string which;   // the contact and spring that set it
};
StabilityBound stability_bound(const Model& m, const Particles& p);

}  // namespace sievedem
