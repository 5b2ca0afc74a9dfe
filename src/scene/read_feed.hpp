// [deck] (an inclined screen: gravity tilted, a back plate, an open discharge end) and [feed] (a
// continuous feed at a mass rate onto the deck's upstream end), issue 18 item 5.
#pragma once
#include "scene/read_materials.hpp"
#include "scene/spec.hpp"
#include "scene/table.hpp"

namespace sievedem::reading {

// After [sieve] and [[wall]]: tilts gravity, opens x, adds the back plate (the last wall).
void read_deck(Table& top, Scene& scene, const MaterialIndex& materials);
// After [run], [output] and [integrator] (it needs run.duration and refuses CVODE, checkpoints).
void read_feed(Table& top, Scene& scene, const MaterialIndex& materials);

// The largest excursion |u_k| = (vamp_k/ω_k)(1 + |sin φ_k|) of a boundary motion along axis k, m.
double motion_excursion(const BoundaryMotion& m, int k);

}  // namespace sievedem::reading
