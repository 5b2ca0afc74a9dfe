#include "boundary/sieve_mesh.hpp"

#include <cmath>

namespace sievedem {

double SieveMesh::aperture_factor(Lattice l) {
  return l == Lattice::rectangular ? std::sqrt(2.0) : 2.0 / std::sqrt(3.0);
}

double SieveMesh::cell_z() const {
  return lattice == Lattice::rectangular ? apertures * pitch
                                         : apertures * pitch * std::sqrt(3.0) / 2.0;
}

std::vector<Vec3> SieveMesh::centres() const {
  std::vector<Vec3> c;
  // An open deck's last column, at x = L (and a triangular odd row's at −S/2), closes its end.
  const int last = open_x() ? along_x() : along_x() - 1;
  if (lattice == Lattice::rectangular) {
    for (int i = 0; i <= last; ++i)
      for (int k = 0; k < apertures; ++k) c.emplace_back(i * pitch, floor_y, k * pitch);
  } else {
    const double row = pitch * std::sqrt(3.0) / 2.0;
    for (int k = 0; k < apertures; ++k)
      for (int i = open_x() ? -(k % 2) : 0; i <= last; ++i)
        c.emplace_back((i + 0.5 * (k % 2)) * pitch, floor_y, k * row);
  }
  return c;
}

}  // namespace sievedem
