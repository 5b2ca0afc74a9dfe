// Pouring (thesis 2.6.3, subroutines Init and Findrad): random centres in the cell above a closed
// sieve (S2 < σ), radii started at half the nearest-neighbour distance and grown to their set
// values while the contact forces push overlapping spheres apart (gravity off, as in Findrad),
// then velocities zeroed and the spheres settled under gravity until the kinetic energy per
// particle falls below a threshold.
#pragma once
#include <atomic>
#include <functional>
#include <string>
#include <vector>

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

// The growth's starting radii (Findrad's start): r0_i = half the distance to the nearest centre
// (unequal spheres split it in the ratio of their set radii rset, r0_i = |x_j − x_i| r_i/(r_i + r_j)),
// at most rset_i and at least 0.05 rset_i, so that no start radius is zero. Where two centres lie so
// close that even those floors overlap (|x_j − x_i| < r0_i + r0_j; the watchdog measures the overlap
// against the starting diameter and stops the pour at its first step), the later sphere j is drawn
// again by redraw(j) and the radii recomputed, at most max_rounds times (then std::runtime_error).
// A draw without such a pair leaves every centre and the caller's random stream untouched.
std::vector<double> starting_radii(State& s, const Particles& p, const PeriodicBox& box, const std::vector<double>& rset,
                                   bool unequal, const std::function<void(int)>& redraw, int max_rounds = 100);

// Returns at once with report.interrupted set once *stop is set (checked after every step); the packing it
// returns then is not a finished one and must not be written as one.
Packing pour(const Scene& scene, PourReport& report,
             const std::function<void(const std::string&, double, const std::string&)>& progress = {},
             const std::atomic<bool>* stop = nullptr);

}  // namespace sievedem
