// What `sievedem compare` reads from one run file (io/run_file.hpp), through the io/hdf5_util
// readers, after the file's seal is checked:
//
//   /scene                  sigma = [pour] diameter, rho_p = density of the pour's [[material]],
//                           sieve pitch and aperture S2, bump diameter d, cell A = cell_x cell_z,
//                           floor motion vamp_k, f_k, phi_k; g = |gravity| (9.81 m/s^2 if absent)
//   /series/time            t_k, k = 0..n-1 [s]
//   /series/mass_holdup_remaining  m_t(t_k) of every sphere not yet passed [-]
//   /series/floor_y         floor plane position y_f(t_k) [m]
//   /profiles/zone_lower, zone_upper, and for the chosen zone K the columns
//   /profiles/solid_fraction, granular_temperature, velocity_y  (row k: averages over the
//                           output interval (t_{k-1}, t_k]; row 0 belongs to no interval)
//
// The zone K is the lowest one whose centre lies above the floor top, the highest point the
// bumps reach, y_f,max + d/2 (--zone overrides).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace sievedem {

// What compare takes from a run file.
struct RunMeasurements {
  std::string path;  // the run file, for messages
  bool sealed = false;  // the file's seal was checked; false: no seal (a run still being written or killed)

  // From /scene.
  double sigma = 0;             // sphere diameter sigma [m]
  double particle_density = 0;  // rho_p [kg/m^3]
  double gravity = 0;           // g = |gravity| [m/s^2]
  double pitch = 0;             // sieve lattice pitch S [m]
  double aperture = 0;          // S2 while shaking [m]
  double bump_diameter = 0;     // d = db2 [m]
  bool rectangular = true;      // square lattice (the thesis's); else triangular
  double cell_x = 0, cell_z = 0;  // [m]
  double area = 0;                // A = cell_x cell_z [m^2]
  std::array<double, 3> velocity_amplitude{0, 0, 0};  // vamp_k [m/s]
  std::array<double, 3> frequency{0, 0, 0};           // f_k [Hz]
  std::array<double, 3> phase{0, 0, 0};               // phi_k [rad]
  double floor_y0 = 0;                                 // floor plane at t = 0 [m]

  // From /series (the rows complete in every dataset used).
  std::vector<double> time;              // t_k [s]
  std::vector<double> holdup_remaining;  // m_t [-]
  std::vector<double> floor_y;           // y_f [m]

  // From /profiles.
  std::vector<double> zone_lower, zone_upper;  // every zone [m]
  int zone = -1;                               // K, the zone used
  bool zone_given = false;                     // K from --zone (else the floor rule)
  double floor_top = 0;                        // y_f,max + d/2 [m]
  std::vector<double> solid_fraction;          // nu of zone K, one per output [-]
  std::vector<double> temperature;             // T of zone K [m^2/s^2]
  std::vector<double> velocity_y;              // u_y of zone K [m/s]

  double mass_per_holdup() const { return particle_density * sigma * area; }  // kg per unit m_t
};

// Reads a run file. zone: a 0-based zone index (zone 0 lowest), or none for the floor rule.
// Throws io::IoError (a std::runtime_error) naming the file and the dataset when the file is not
// a sievedem run file or lacks what compare needs; std::invalid_argument for a zone out of range.
RunMeasurements read_run_measurements(const std::string& path, std::optional<int> zone = {});

// The lowest zone whose centre (lower + upper)/2 lies above floor_top; throws std::runtime_error
// when there is none.
int floor_zone(const std::vector<double>& lower, const std::vector<double>& upper, double floor_top);

// The highest the bump tops reach: max over the outputs of y_f, and over a period of the motion
// y_f0 + (vamp_y/w)(sin(w t + phi) - sin phi), plus d/2 [m].
double floor_top(const RunMeasurements& run);

}  // namespace sievedem
