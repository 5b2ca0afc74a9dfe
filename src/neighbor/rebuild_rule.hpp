// When the contact lists are rebuilt: the settings the force field's neighbour upkeep consumes.
//   safe:   rebuild once the two largest displacements since the last build, measured from the
//           bed's mean displacement, add up to more than the skin, or a sphere has moved more than
//           skin + the mesh's excursion against the mesh (no contact can then be missed; a bed
//           translated or shaken as a whole keeps its lists: ForceField::maintain_neighbors);
//   thesis: eq. 2-6-4, every dtup = skin/(2·v_rms) (at most 200 steps), v_rms the rms deviation
//           of the speeds from their mean: cheaper, not safe (the fastest sphere outruns v_rms).
#pragma once

namespace sievedem {

enum class NeighborRule { safe, thesis };

constexpr int kSortParticles = 2000;
constexpr int kDefaultSortEvery = 1000;  // steps, as LAMMPS's atom_modify sort default

struct NeighborSettings {
  double skin = 0.0;              // m; 0 = one tenth of the smallest diameter
  NeighborRule rule = NeighborRule::safe;
  bool brute_force = false;       // all-pairs build (small N, and the reference in tests)
  // Steps between spatial sorts of the particle arrays (at a run's first rebuild and the first
  // after each multiple of sort_every·dt: ForceField::sort_particles); 0 = never; −1 = 1000 for a fixed step on a bed
  // of at least kSortParticles spheres (a smaller bed's arrays stay in cache in any order), never
  // for an adaptive integrator (its history is in the arrays' order).
  int sort_every = -1;
};

}  // namespace sievedem
