// The bumpy wall / sieve mesh (thesis 2.4.3, 2.5): fixed spheres of diameter db2 on a lattice of
// pitch S in the plane y = floor_y, nsieve apertures along x and z of the periodic cell.
//   rectangular: cell = nsieve·S in x and z (eq. 2-5-1); aperture S2 = √2·S − db2 (eq. 2-5-3)
//   triangular:  rows S·√3/2 apart, cell = nsieve·S in x, nsieve·S·√3/2 in z (nsieve even);
//                the hole between three bumps passes a sphere of diameter 2S/√3 − db2.
// The thesis's bumps are hemispheres with their flat side down; here they are whole spheres. The
// lower halves touch only particles whose centres are already below the plane of the bump centres,
// i.e. past the narrowest section, and push them on downward, so passage is unchanged.
#pragma once
#include <string>
#include <vector>

#include "core/state.hpp"
#include "boundary/motion.hpp"

namespace sievedem {

enum class Lattice { rectangular, triangular };

struct SieveMesh {
  Lattice lattice = Lattice::rectangular;
  double pitch = 0.0;          // S, m
  int apertures = 0;           // nsieve
  // An open deck ([deck]): x is not periodic, the deck runs x in [0, L], L = apertures_x·S, and the
  // bumps close both ends (columns at x = 0 and x = L; a triangular lattice's odd rows also one at
  // x = −S/2), so that no aperture at an end is wider than the lattice's.
  int apertures_x = 0;         // apertures along x of an open deck; 0 = nsieve, periodic
  double bump_diameter = 0.0;  // db2, m
  double floor_y = 0.0;        // m
  int material = 0;
  BoundaryMotion motion;

  bool open_x() const { return apertures_x > 0; }
  int along_x() const { return open_x() ? apertures_x : apertures; }
  double cell_x() const { return along_x() * pitch; }
  double cell_z() const;
  double area() const { return cell_x() * cell_z(); }  // A, m²
  static double aperture_factor(Lattice l);            // √2 or 2/√3
  double aperture() const { return aperture_factor(lattice) * pitch - bump_diameter; }  // S2, m
  std::vector<Vec3> centres() const;  // at t = 0
};

}  // namespace sievedem
