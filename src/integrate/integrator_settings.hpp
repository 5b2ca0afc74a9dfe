// What a scene asks of the integrator: the settings make_integrator() consumes.
#pragma once

namespace sievedem {

enum class IntegratorKind { fixed, cvode };
// adams, bdf: CVODE; erk: ARKODE's explicit Runge–Kutta (ERKStep), same events and error weights.
enum class CvodeMethod { adams, bdf, erk };
// symplectic_euler: thesis 2.6.6 (Integ1/Integ2); velocity_verlet: LAMMPS, LIGGGHTS (fixed_step.hpp).
enum class Scheme { symplectic_euler, velocity_verlet };
const char* to_string(Scheme s);

struct IntegratorSettings {
  IntegratorKind kind = IntegratorKind::fixed;
  Scheme scheme = Scheme::velocity_verlet;
  double dt = 0;                   // s (resolved from steps_per_collision when that is given)
  double steps_per_collision = 0;  // n = t_c/dt (resolved from dt when that is given)
  double contact_time = 0;         // t_c of the two smallest equal spheres, s
  // CVODE
  CvodeMethod method = CvodeMethod::adams;
  double rtol = 1e-6, atol = 1e-9, max_step = 0;  // max_step 0 = none
  bool events = true;
};

}  // namespace sievedem
