// The immutable model a scene builds: materials, contact laws, boundaries, gravity.
// Only what a scene names is present: the flags say which terms the force evaluation runs.
#pragma once
#include <optional>
#include <vector>

#include "contact/contact_law.hpp"
#include "boundary/periodic_box.hpp"
#include "boundary/plane_wall.hpp"
#include "boundary/sieve_mesh.hpp"
#include "contact/material.hpp"

namespace sievedem {

struct Model {
  std::vector<Material> materials;
  std::vector<ContactLaw> laws;  // materials.size()² entries, laws[a * nm + b]
  PeriodicBox box;
  std::vector<PlaneWall> walls;
  std::optional<SieveMesh> sieve;
  std::optional<Vec3> gravity;   // m/s²
  // An open end (an inclined deck's discharge, [deck]): a sphere whose centre passes x > discharge_x
  // leaves the simulation and is counted as discharged.
  std::optional<double> discharge_x;  // m

  const ContactLaw& law(int a, int b) const { return laws[a * materials.size() + b]; }
  void build_laws();
  bool needs_rotation() const;  // any law with a tangential part
};

}  // namespace sievedem
