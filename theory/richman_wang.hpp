// Richman & Wang kinetic-theory flux of spheres through a vibrating bumpy sieve, its dimensionless
// forms, the theory's time scale t*, and the mass hold-up it predicts.
//
// Source: Yung (1996) thesis, section 1.3, eqs (1-3-1)..(1-3-6), and section 3.4, eqs (3-4-1),
// (3-4-2), after Richman & Wang, "Granular flows through vibrating surfaces with holes" (thesis
// ref. [15]).
//
// Symbols (SI units):
//   T      granular temperature of the flowing spheres, per velocity component        [m^2/s^2]
//   u      mean velocity of the flowing spheres                                          [m/s]
//   U      mean velocity of the boundary                                                 [m/s]
//   v      slip velocity through the boundary, v = U - u                                 [m/s]
//   N      unit normal of the boundary pointing into the granular material (inward)      [-]
//   B      full second moment of the boundary fluctuation velocity (1-3-2)              [m^2/s^2]
//          (sinusoidal motion vamp_k cos(w_k t) on axis k: B = diag(vamp_k^2 / 2))
//   b      b = I + B/T                                                                   [-]
//   phi    phi = v.N / sqrt(2 T N.b.N)  (1-3-3)                                         [-]
//   nu     solid fraction of the flowing spheres next to the boundary                    [-]
//   rho_p  material density of a sphere                                                  [kg/m^3]
//   rho    bulk density, rho = nu rho_p                                                  [kg/m^3]
//   sigma  diameter of the flowing spheres                                               [m]
//   d      diameter of the boundary (bumpy floor) hemispheres                            [m]
//   s      mean spacing (aperture) of the boundary                                       [m]
//   r      r = sigma/d                                                                   [-]
//   Delta  Delta = s/d                                                                   [-]
//   g      gravitational acceleration                                                    [m/s^2]
//   tau    dimensionless temperature, tau = T/(g sigma)                                  [-]
//   Q      mass flux through the boundary, per unit boundary area                  [kg/(m^2 s)]
//   q      dimensionless flux, q = Q / (rho_p sqrt(sigma g))  (1-3-5)                    [-]
//   m_t    dimensionless mass hold-up, (mass on sieve)/(A rho_p sigma) = N pi sigma^2/(6A) [-]
//   t_bar  dimensionless time t sqrt(g/sigma)  (3-4-2)                                   [-]
//   t*     Richman-Wang time, t* = [1 - (1+r)^2/(1+Delta)^2] t_bar  (3-4-1)             [-]
//
// Where the thesis text differs from what is implemented, the .cpp says so at the line concerned.
#pragma once

#include <array>
#include <functional>
#include <vector>

namespace sievedem::theory {

using Vec3 = std::array<double, 3>;  // x, y, z components; y is the sieve normal in the thesis
using Mat3 = std::array<Vec3, 3>;    // row-major 3x3

// ---- GSL status checking (shared by the whole theory module) -----------------------------------
// Installs, once, a GSL error handler that records the reason instead of aborting the program.
// Every theory function that calls GSL installs it before its first call.
void install_gsl_error_handler();
// Throws std::runtime_error "<call> failed: <gsl_strerror> (<reason recorded by the handler>)"
// when status != GSL_SUCCESS.
void check_gsl(int status, const char* call);

// ---- Pieces of the flux -----------------------------------------------------------------------
// B = diag(vamp_k^2 / 2) for boundary velocity vamp_k cos(w_k t) on each axis [m^2/s^2]: the time
// average of vamp^2 cos^2 is vamp^2/2 (as in eq 3-0-5).
Mat3 sinusoidal_boundary_moment(const Vec3& vamp);

// T N.b.N = T + N.B.N [m^2/s^2]: the variance of the normal relative velocity of a sphere and the
// boundary. Throws std::invalid_argument for T < 0, |N| != 1 or a non-positive result.
double normal_spread(double temperature, const Mat3& boundary_moment, const Vec3& normal);

// phi of eq (1-3-3) [-].
double slip_parameter(const Vec3& slip_velocity, double temperature, const Mat3& boundary_moment,
                      const Vec3& normal);

// F(phi) = exp(-phi^2) + sqrt(pi) phi erfc(-phi), the bracket of eq (1-3-4) [-].
// F(0) = 1, F(phi) - F(-phi) = 2 sqrt(pi) phi, F -> 2 sqrt(pi) phi as phi -> +inf, F -> 0 as -inf.
double erfc_term(double phi);

// 1 - ((1+r)/(1+Delta))^2, the open-area factor of eqs (1-3-4), (1-3-5), (3-4-1) [-].
// Returns 0 for Delta <= r: an aperture narrower than a sphere passes nothing, where the formula
// would turn negative. Throws std::invalid_argument for r <= 0 or Delta <= 0.
double open_factor(double r, double delta);

// r and Delta from lengths [m].
struct MeshRatios {
  double d = 0;      // boundary sphere diameter [m]
  double r = 0;      // sigma/d [-]
  double delta = 0;  // s/d [-]
};
MeshRatios mesh_ratios(double sigma, double spacing, double d);
// The thesis's mesh (section 3.4): hemispheres of diameter d = sqrt(2) pitch - S2 on a square
// lattice of the given pitch, aperture S2 taken as the mean spacing s.
MeshRatios thesis_mesh_ratios(double sigma, double aperture_s2, double pitch);

// ---- The flux ---------------------------------------------------------------------------------
struct RichmanWangInput {
  double temperature = 0;           // T [m^2/s^2]
  Vec3 slip_velocity{0, 0, 0};      // v = U - u [m/s]
  Vec3 normal{0, 1, 0};             // N, inward unit normal [-] (the sieve floor at y = 0)
  Mat3 boundary_moment{};           // B [m^2/s^2]
  double solid_fraction = 0;        // nu [-], in [0, 1)
  double particle_density = 1200;   // rho_p [kg/m^3] (acrylic, thesis chapter 3)
  double r = 0;                     // sigma/d [-]
  double delta = 0;                 // s/d [-]
  double particle_diameter = 0.01;  // sigma [m] (for q only)
  double gravity = 9.81;            // g [m/s^2] (for q only)
};

struct RichmanWangFlux {
  double phi = 0;            // (1-3-3) [-]
  double normal_spread = 0;  // T N.b.N [m^2/s^2]
  double open_factor = 0;    // 1 - ((1+r)/(1+Delta))^2 [-]
  double erfc_term = 0;      // F(phi) [-]
  double Q = 0;              // (1-3-4) [kg/(m^2 s)]
  double q = 0;              // Q / (rho_p sqrt(sigma g)) [-]
  double q_phi0 = 0;         // (1-3-5): q with phi set to 0 [-]
};

RichmanWangFlux richman_wang_flux(const RichmanWangInput& in);

// Eq (1-3-5): q at phi = 0, q = nu (tau N.b.N / (2 pi))^(1/2) [1 - ((1+r)/(1+Delta))^2],
// with tau_nbn = T N.b.N / (g sigma) [-].
double dimensionless_flux_phi0(double solid_fraction, double tau_nbn, double r, double delta);

// ---- Time scale -------------------------------------------------------------------------------
// t*/t = [1 - (1+r)^2/(1+Delta)^2] sqrt(g/sigma) [1/s], eqs (3-4-1), (3-4-2).
double tstar_per_time(double r, double delta, double sigma, double g);
// t* [-] for real time t [s].
double tstar(double t, double r, double delta, double sigma, double g);

// ---- Mass hold-up -----------------------------------------------------------------------------
// dm_t/dt = -q(m_t, t), the continuous form of eq (1-3-6). The time variable is the one q is a
// rate per: with the dimensionless q of (1-3-5), t is t_bar = t sqrt(g/sigma); with q divided by
// the open factor, t is t*. The callable may close over measured T, nu, ... as functions of time.
using HoldUpRate = std::function<double(double m_t, double t)>;

struct HoldUpOptions {
  double abs_tol = 1e-10;      // absolute tolerance on m_t [-]
  double rel_tol = 1e-10;      // relative tolerance on m_t [-]
  double initial_step = 1e-6;  // first trial step, in the units of t
};

// Integrates with GSL's gsl_odeiv2 driver (Runge-Kutta-Prince-Dormand 8(9)) from times[0], where
// m_t = m0, and returns m_t at each of `times` (strictly increasing). An empty sieve stays empty:
// while m_t <= 0 a positive q is not applied, and returned values are clamped at 0.
// Exceptions thrown by q are rethrown; GSL failures throw std::runtime_error.
std::vector<double> integrate_hold_up(double m0, const std::vector<double>& times,
                                      const HoldUpRate& q, const HoldUpOptions& options = {});

}  // namespace sievedem::theory
