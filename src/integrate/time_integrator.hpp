// The interface both integrators offer the simulation loop: the same state vector, the same
// force evaluation (ForceField), and the cost accounting that summary.json reports.
#pragma once
#include <string>

#include "forces/force_field.hpp"

namespace sievedem {

struct IntegratorCounters {
  long steps = 0;
  long force_evaluations = 0;  // RHS evaluations
  long neighbor_rebuilds = 0;
  long jacobian_evaluations = 0;
  long linear_solves = 0;
  long root_events = 0;
  long reinitialisations = 0;
  long error_test_failures = 0;
  long convergence_failures = 0;
};

class TimeIntegrator {
 public:
  virtual ~TimeIntegrator() = default;
  // Advances t by one step of the integrator, never beyond t_stop (which the loop sets to the
  // next output time). `stats` describes the last force evaluation with its history updates.
  virtual void advance(ForceField& dyn, State& s, double& t, double t_stop, EvaluationStats& stats) = 0;
  virtual const IntegratorCounters& counters() const = 0;
  virtual std::string name() const = 0;
  // Particle k has been removed from the state (it passed the sieve): drop what the integrator
  // keeps per particle (Verlet's last forces, CVODE's internal state).
  virtual void on_particle_removed(std::size_t k) = 0;
  // A particle has been appended (a feed's insertion), touching nothing: `force` is the force on
  // it now (its weight), for a scheme that keeps the last forces (velocity Verlet's first kick).
  virtual void on_particle_added(const Vec3& force) = 0;
  // The nominal step (fixed step: dt; adaptive: the last step taken), s.
  virtual double step_size() const = 0;
};

}  // namespace sievedem
