// [[material]] tables: each material's density and contact law with its parameters, one contact
// model per scene; and the lookup of a material by name for the tables that name one.
#pragma once
#include <map>
#include <string>

#include "scene/spec.hpp"
#include "scene/table.hpp"

namespace sievedem::reading {

// Material name -> index in Model::materials.
using MaterialIndex = std::map<std::string, int>;

// Reads every [[material]] of `top` into scene.model.materials (at least one, all with the same
// normal_model and tangential_model).
MaterialIndex read_materials(Table& top, Scene& scene);

// The material named by key k of t (refused unless a [[material]] name); default_material: 0 (the
// first) when t has no key k.
int material_of(Table& t, const std::string& k, const MaterialIndex& materials);
int default_material(Table& t, const std::string& k, const MaterialIndex& materials);

}  // namespace sievedem::reading
