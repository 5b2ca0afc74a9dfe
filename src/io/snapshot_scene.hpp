// What the viewers need of a model at a snapshot besides the particles (io/run_file.hpp's
// SnapshotScene, io/lammps_dump.hpp's frame box): the sieve bumps and the floor where the prescribed
// motion has them at time t, u(t) = BoundaryMotion::displacement(t) added to their t = 0 places.
#pragma once

#include <cstdint>

#include "core/state.hpp"
#include "io/lammps_dump.hpp"
#include "io/run_file.hpp"
#include "model/model.hpp"

namespace sievedem::io {

// Bumps: SieveMesh::centres() + u(t), diameter db2 each. Floor: the sieve plane over its cell
// [0, nsieve·S] in x and z, or else the first wall whose normal is ±y over the periodic box's x and z
// extent (none if the box has no length there). step: the integrator's step count.
SnapshotScene snapshot_scene(const Model& model, const Particles& particles, double t, int64_t step);

// The dump frame of a snapshot (pointers into the arguments, which must outlive it).
DumpFrame dump_frame(const PeriodicBox& box, int64_t step, const std::vector<int64_t>& id,
                     const std::vector<int>& material, const double* position, const double* velocity,
                     const std::vector<double>& radius);

}  // namespace sievedem::io
