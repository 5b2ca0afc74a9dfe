// The numerical watchdog's settings, its fault and the overlap statistics it keeps (Simulation
// checks them after every step).
#pragma once
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "core/state.hpp"
#include "forces/force_field.hpp"

namespace sievedem {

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

}  // namespace sievedem
