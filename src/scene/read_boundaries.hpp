// The boundaries: [box] (periodic axes and bounds), [sieve] (the bump mesh and its motion) and
// [[wall]] planes (with their motion).
#pragma once
#include "scene/read_materials.hpp"
#include "scene/spec.hpp"
#include "scene/table.hpp"

namespace sievedem::reading {

void read_box(Table& top, Model& m);
// sigma: the sphere diameter for the thesis's motion parameters (alpha, Gamma).
void read_sieve(Table& top, Scene& scene, const MaterialIndex& materials, double sigma);
void read_walls(Table& top, Scene& scene, const MaterialIndex& materials, double sigma);

}  // namespace sievedem::reading
