// [[particle]] tables (the spheres a scene lists) and the [pour] table (spheres poured onto the
// floor before the run).
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "scene/read_materials.hpp"
#include "scene/spec.hpp"
#include "scene/table.hpp"

namespace sievedem::reading {

// Reads the [[particle]] entries into scene.particles and scene.state; returns the file and line of
// each one's position, for the start checks.
std::vector<std::pair<std::string, int>> read_particles(Table& top, Scene& scene, const MaterialIndex& materials);

// Reads [pour] into scene.pour (after the boundaries: it checks the floor and the cross-section);
// returns the line of pour.aperture (0 when not given), for the check against the shaking aperture.
int read_pour(Table& top, Scene& scene, const MaterialIndex& materials);

// The size keys of [pour] (and [feed]): diameter, or diameters with mass_fractions or
// number_fractions (and materials), or distribution with classes; draws p.count diameters from p.seed.
void read_size_distribution(Table& t, PourSettings& p, const MaterialIndex& materials, const Model& model);

}  // namespace sievedem::reading
