// Pouring (thesis 2.6.3, subroutines Init and Findrad): random centres in the cell above a closed
// sieve (S2 < σ), radii started at half the nearest-neighbour distance and grown to their set
// values while the contact forces push overlapping spheres apart (gravity off, as in Findrad),
// then velocities zeroed and the spheres settled under gravity until the kinetic energy per
// particle falls below a threshold.
#pragma once
#include <atomic>
#include <functional>
#include <string>

#include "procedure/packing.hpp"

namespace sievedem {

struct PourReport {
  double growth_time = 0, settle_time = 0;  // s (simulated)
  double kinetic_energy_per_particle = 0;   // J, at the end
  bool settled = false;                     // below the threshold (else max_time was reached)
  bool interrupted = false;                 // *stop was set (SIGINT/SIGTERM): the packing is not finished
  long steps = 0;
  double wall_seconds = 0;
};

// Returns at once with report.interrupted set once *stop is set (checked after every step); the packing it
// returns then is not a finished one and must not be written as one.
Packing pour(const Scene& scene, PourReport& report,
             const std::function<void(const std::string&, double, const std::string&)>& progress = {},
             const std::atomic<bool>* stop = nullptr);

}  // namespace sievedem
