#include "scene/read_materials.hpp"

#include <fmt/format.h>

#include "scene/keys.hpp"

namespace sievedem::reading {

namespace {

// The contact laws by name: the one place a scene's law names become laws.
NormalModel read_normal_model(Table& t) {
  return t.choice<NormalModel>("normal_model", normal_model_choices(), NormalModel::walton);
}
TangentialModel read_tangential_model(Table& t, TangentialModel fallback) {
  return t.choice<TangentialModel>("tangential_model", tangential_model_choices(), fallback);
}

// The contact-law keys of a [[material]] (normal_model already read): each law takes only its
// own parameters, and refuses the others' by name.
void read_contact_parameters(Table& t, Material& mat) {
  const NormalModel nm = mat.normal_model;
  const bool walton = nm == NormalModel::walton || nm == NormalModel::walton_thesis_reset;
  const std::string law = std::string("normal_model = \"") + to_string(nm) + "\"";
  auto refuse = [&](const std::string& k, const std::string& why) {
    if (t.has(k)) t.fail(k, "given with " + law, why);
  };
  if (nm == NormalModel::hertz) {
    refuse("stiffness", "youngs_modulus and poisson_ratio (hertz has no linear stiffness)");
    mat.youngs_modulus = t.number("youngs_modulus", between(1, 1e30, "Pa (1e30: rigid)"));
    mat.poisson_ratio = t.number("poisson_ratio", between(-1, 0.5, "1", true, true));
  } else {
    mat.stiffness = t.number("stiffness", between(1, 1e12, "N/m"));
    refuse("youngs_modulus", "stiffness (N/m); youngs_modulus is the hertz law's");
    refuse("poisson_ratio", "stiffness (N/m); poisson_ratio is the hertz law's");
  }
  if (nm == NormalModel::hooke) {
    refuse("restitution", "gamma_n (1/s): hooke's damping is F = m_eff·gamma_n·(rate of overlap), as LAMMPS's gamman");
    mat.gamma_n = t.number("gamma_n", nonnegative("1/s"), 0.0);
  } else {
    mat.restitution = t.number("restitution", between(0, 1, "1", true, false));
    refuse("gamma_n", "restitution (gamma_n is the hooke law's damping)");
  }
  if (nm != NormalModel::hooke && nm != NormalModel::hertz) refuse("limit_damping", "hooke or hertz (the laws with a dashpot)");
  mat.limit_damping = t.boolean("limit_damping", false);
  mat.friction = t.number("friction", between(0, 10, "1"), 0.0);
  const TangentialModel fallback = walton                     ? TangentialModel::walton_braun
                                   : nm == NormalModel::hooke ? TangentialModel::history
                                                              : TangentialModel::mindlin;
  mat.tangential_model = read_tangential_model(t, fallback);
  const TangentialModel tm = mat.tangential_model;
  if (tm == TangentialModel::none) mat.friction = 0.0;
  if ((tm == TangentialModel::walton_braun || tm == TangentialModel::history) && nm == NormalModel::hertz)
    t.fail("tangential_model", std::string("\"") + to_string(tm) + "\" with " + law,
           "\"mindlin\" or \"none\" (a linear tangential spring needs a linear normal stiffness)");
  if (tm == TangentialModel::mindlin && nm != NormalModel::hertz)
    t.fail("tangential_model", "\"mindlin\" with " + law, "normal_model = \"hertz\" (k_t = 8G*·a needs the Hertz contact radius)");
  if (tm == TangentialModel::walton_braun || tm == TangentialModel::history) {
    // K0/K1 (Walton–Braun: Mindlin's ratio for acrylic) or k_t/k_n (LAMMPS's default 2/7).
    const double ratio = tm == TangentialModel::history ? 2.0 / 7.0 : kDefaultTangentialStiffnessRatio;
    mat.tangential_stiffness_ratio = t.number("tangential_stiffness_ratio", between(0, 10, "1"), ratio);
  } else {
    refuse("tangential_stiffness_ratio", "tangential_model = \"walton_braun\" or \"history\"");
  }
  if (tm == TangentialModel::history) {
    mat.gamma_t = t.number("gamma_t", nonnegative("1/s"), 0.5 * mat.gamma_n);  // LAMMPS: NULL = gamman/2
    mat.tangential_damping = t.integer("dampflag", 0, 1, 1) == 1;
  } else {
    refuse("gamma_t", "tangential_model = \"history\"");
    refuse("dampflag", "tangential_model = \"history\"");
  }
  if (tm == TangentialModel::mindlin)
    mat.tangential_damping_ratio = t.number("tangential_damping_ratio", nonnegative("1 (eta_t/eta_n)"), 0.0);
  else
    refuse("tangential_damping_ratio", "tangential_model = \"mindlin\"");
}

}  // namespace

MaterialIndex read_materials(Table& top, Scene& sc) {
  Model& m = sc.model;
  MaterialIndex material_index;
  for (Table t : top.tables("material")) {
    t.refuse_unknown(keys::material);
    Material mat;
    mat.name = t.string("name", "a unique name");
    if (mat.name.empty()) t.fail("name", "\"\"", "a unique, non-empty name");
    if (material_index.count(mat.name)) t.fail("name", "\"" + mat.name + "\" used twice", "a unique name");
    mat.density = t.number("density", between(1, 1e5, "kg/m^3"));
    mat.normal_model = read_normal_model(t);
    read_contact_parameters(t, mat);
    t.finish(keys::material);
    material_index[mat.name] = static_cast<int>(m.materials.size());
    m.materials.push_back(mat);
  }
  if (m.materials.empty()) top.fail_missing("material", "at least one [[material]] table");
  // One contact model per scene (LAMMPS, too, refuses to mix functional forms); parameters mix.
  for (std::size_t i = 0; i < m.materials.size(); ++i)
    if (const Material& mat = m.materials[i];
        mat.normal_model != m.materials[0].normal_model || mat.tangential_model != m.materials[0].tangential_model) {
      const auto [file, line] = key_place(sc, fmt::format("material[{}].normal_model", i), fmt::format("material[{}].tangential_model", i),
                                          fmt::format("material[{}].name", i));
      throw SceneError(file, line, "material.normal_model / material.tangential_model",
                       "\"" + mat.name + "\" uses " + to_string(mat.normal_model) + " + " + to_string(mat.tangential_model) +
                           ", \"" + m.materials[0].name + "\" " + to_string(m.materials[0].normal_model) + " + " +
                           to_string(m.materials[0].tangential_model),
                       "the same normal_model and tangential_model in every [[material]]");
    }
  return material_index;
}

int material_of(Table& t, const std::string& k, const MaterialIndex& material_index) {
  std::string allowed;
  for (const auto& kv : material_index) allowed += (allowed.empty() ? "" : " | ") + ("\"" + kv.first + "\"");
  const std::string nm = t.string(k, allowed);
  auto it = material_index.find(nm);
  if (it == material_index.end()) t.fail(k, "\"" + nm + "\" is not a [[material]] name", allowed);
  return it->second;
}

int default_material(Table& t, const std::string& k, const MaterialIndex& material_index) {
  return t.has(k) ? material_of(t, k, material_index) : 0;
}

}  // namespace sievedem::reading
