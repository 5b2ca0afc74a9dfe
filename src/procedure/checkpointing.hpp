// Checkpoints of a shaking run: everything the run needs to continue bit for bit — the state
// vector, the particles' constants, the integrator's carried forces, the neighbour list's build
// positions and every contact history (by key), the diagnostics' accumulators and the series so far.
#pragma once
#include <string>

#include "diagnose/sieve_monitor.hpp"
#include "io/checkpoint.hpp"
#include "procedure/simulation.hpp"

namespace sievedem {

io::Checkpoint make_checkpoint(const Simulation& sim, const SieveMonitor& monitor);

// Rebuilds the scene a checkpoint was taken from (its particles included).
// `sets` may change what does not alter the trajectory so far (run.duration, output.*).
Scene scene_from_checkpoint(const io::Checkpoint& c, const std::string& path,
                            const std::vector<std::string>& sets = {});

// Restores a Simulation built from scene_from_checkpoint and its monitor to the checkpoint.
void restore_checkpoint(const io::Checkpoint& c, const std::string& path, Simulation& sim, SieveMonitor& monitor);

}  // namespace sievedem
