// The small tables that set how a scene runs: gravity, [integrator], [neighbor], [run], [output]
// and [watchdog].
#pragma once
#include "scene/spec.hpp"
#include "scene/table.hpp"

namespace sievedem::reading {

void read_gravity(Table& top, Model& m);
void read_integrator(Table& top, Scene& scene);
void read_neighbor(Table& top, Scene& scene);
// After [pour]: the procedure defaults to "pour_and_shake" with a pour, "run" without.
void read_run(Table& top, Scene& scene);
void read_output(Table& top, Scene& scene);
void read_watchdog(Table& top, Scene& scene);

}  // namespace sievedem::reading
