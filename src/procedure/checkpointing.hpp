// Checkpoints of a shaking run: everything the run needs to continue bit for bit — the state
// vector, the particles' constants, the integrator's carried forces (CVODE: its save), the neighbour list's build
// positions and every contact history (by key), the diagnostics' accumulators and the series so far.
#pragma once
#include <string>

#include "procedure/run_outputs.hpp"
#include "io/checkpoint.hpp"
#include "io/run_file.hpp"
#include "run/simulation.hpp"

namespace sievedem {

io::Checkpoint make_checkpoint(const Simulation& sim, const SieveMonitor& monitor);

// make_checkpoint, and the run goes on from it as a restart from it would: a CVODE integrator starts
// afresh (order 1) from the checkpoint's CVODE save (integrate/cvode/resume.cpp), so that a run
// restarted from this checkpoint continues bit for bit. Not at a signal (the run stops there).
// A fixed-step run is not touched.
io::Checkpoint take_checkpoint(Simulation& sim, const SieveMonitor& monitor);

// Whether a CVODE run restarted from c continues bit for bit: c holds the CVODE save and was taken
// at a checkpoint time, where the run that wrote it restarted CVODE too (not at a signal, not by an
// older build without the save).
bool cvode_restart_is_exact(const io::Checkpoint& c);

// Rebuilds the scene a checkpoint was taken from (its particles included).
// `sets` may change what does not alter the trajectory so far (run.duration, output.*), except what
// shapes the checkpointed diagnostics: output.zones, output.zone_height and the output interval
// (output.interval, or run.duration/100 where it is unset) are refused with a SceneError naming the key.
Scene scene_from_checkpoint(const io::Checkpoint& c, const std::string& path,
                            const std::vector<std::string>& sets = {});

// What the checkpoint's run had written to its run file, read from DIR/run.h5 beside the checkpoint
// (path): the profile rows and snapshots a restart copies into the continued run file. Read before the
// continued run truncates that file (a restart into the same folder). Throws IoError naming the run file
// when it is missing, damaged, another run's or shorter than the checkpoint says.
io::RunFileHistory run_file_history(const io::Checkpoint& c, const std::string& path);

// Restores a Simulation built from scene_from_checkpoint and its monitor to the checkpoint, and writes
// the run so far to the monitor's attached outputs: the series and passages from the checkpoint, the
// profile rows and snapshots from history (when given). Throws IoError when an array has the wrong size.
void restore_checkpoint(const io::Checkpoint& c, const std::string& path, Simulation& sim, SieveMonitor& monitor,
                        const io::RunFileHistory* history = nullptr);

}  // namespace sievedem
