// Spec to runnable scene: the contact laws built from the materials, the particles and state
// installed, and the fixed step's dt and n resolved (the only place they are), with the
// stability, accuracy, output-interval and motion-resolution refusals.
#pragma once
#include "core/state.hpp"
#include "scene/spec.hpp"
#include "scene/start_checks.hpp"

namespace sievedem {

// A fixed step must resolve the motion: the floor moves at most this share of a bump's diameter (of
// the smallest sphere's, for a wall) in one step at its peak speed, and a period takes at least
// kMinStepsPerPeriod steps. The thesis's Case 3 (alpha = 0.5, n = 25) moves 0.06% of db2 per step and
// takes 1500 steps per period; the dt study's coarsest (n = 10) moves about 0.35% at alpha = 1 and
// takes 300 steps per period at alpha = 0.25.
inline constexpr double kMaxFloorStep = 0.01;
inline constexpr double kMinStepsPerPeriod = 100;

// Completes a scene as read: builds the contact laws; with particles, resolves dt and n for them and
// checks their starting state (name_of names particle i in a refusal); with a pour and none yet,
// resolves dt on one of the pour's spheres (they exist only once the pour runs). Throws SceneError.
void build_scene(Scene& scene, const ParticleName& name_of);

// Puts `particles` in `state` into the scene (a pour's, a packing's) and resolves dt and n for them:
// a dt the scene holds (integrator.dt, or resolved by build_scene for its [[particle]] entries) is
// kept and n = t_c/dt recomputed; otherwise dt = t_c/n. Throws SceneError when dt is beyond the
// stability or accuracy bound.
void install_particles(Scene& scene, Particles particles, State state);

// Adds to `out` the pour sphere that sets dt: the one diameter, or the lightest sphere of the drawn
// size distribution (smallest ρ d³), with its material.
void pour_trial_particle(const PourSettings& pour, const Model& model, Particles& out);

}  // namespace sievedem
