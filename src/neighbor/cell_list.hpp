// Neighbour search: cell list + Verlet skin. Candidate pairs are those whose surfaces are closer
// than `skin` (nearest periodic image); the list is valid while no two particles have closed in by
// the skin since the build (neighbor/rebuild_rule.hpp says how that is checked).
#pragma once
#include <cstdint>
#include <vector>

#include "boundary/periodic_box.hpp"
#include "core/state.hpp"

namespace sievedem {

struct IndexPair {
  int i, j;       // particle indices (for bumps, j is the bump index)
  uint64_t key;   // (rank_i << 32) | rank_j with rank_i < rank_j (core/state.hpp's Particles::rank):
                  // stable across rebuilds and removals, renumbered by a spatial sort
};

inline uint64_t pair_key(int64_t a, int64_t b) {
  return (static_cast<uint64_t>(a) << 32) | static_cast<uint64_t>(b);
}

// Particle–particle candidates with surface gap < skin, sorted by key. Uses a cell list; the
// result is the same set as brute_force_pairs (tested).
std::vector<IndexPair> cell_list_pairs(const State& s, const Particles& p, const PeriodicBox& box,
                                       double skin);

// The periodic image of a listed pair, fixed from one build to the next (particles move less
// than skin/2 ≪ L/2 in between): code = 9(k_x+1) + 3(k_y+1) + (k_z+1), k = the whole box
// lengths taken off x_j − x_i (x_b − x_i for a bump) by the nearest-image rule. Adding
// image_shift(code) equals PeriodicBox::min_image bit for bit.
constexpr uint8_t kNoImage = 13;
struct ImageShifts {
  Vec3 shift[27];
  explicit ImageShifts(const PeriodicBox& box);
  const Vec3& operator[](uint8_t code) const { return shift[code]; }
};
uint8_t image_code(const PeriodicBox& box, const Vec3& d);

// Buffers of the cell-list build, kept from one build to the next so that a rebuild allocates
// nothing once they have grown.
struct CellListWork {
  std::vector<int> cell_count, cell_start, slot_of_cell_item, cell_neighbors;
  std::vector<int> particle_cell;
  std::vector<double> xs, rs;          // positions and radii in cell order
  std::vector<int> index_of_slot;
  std::vector<int64_t> rank_of_slot;
  std::vector<std::vector<IndexPair>> pairs;    // per thread
  std::vector<std::vector<uint8_t>> images;     // per thread
};

// cell_list_pairs with each pair's image, built by `threads` threads (the result does not depend
// on their number): particles are binned once into cell order, and each particle's candidates
// are read from the contiguous bins of its 27 neighbour cells.
void cell_list_pairs(const State& s, const Particles& p, const PeriodicBox& box, double skin,
                     std::vector<IndexPair>& pairs, std::vector<uint8_t>& images, CellListWork& work,
                     int threads = 1);

// Bumps binned in x and z once (they move rigidly, and the bump list's margin covers their
// excursion), so that a bump-list build visits only the bumps near each particle.
struct BumpGrid {
  std::vector<int> start, items;  // bumps of bin (a, c) at items[start[a·nz + c] .. start[..+1])
  int nx = 1, nz = 1;
  double lo_x = 0, lo_z = 0, width_x = 1, width_z = 1;
  double ymin = 0, ymax = 0;
  double reach = 0;  // the largest centre distance a bin search covers
  bool empty() const { return items.empty(); }
};
BumpGrid make_bump_grid(const PeriodicBox& box, const std::vector<Vec3>& bump_centre, double reach);
void bump_pairs(const State& s, const Particles& p, const PeriodicBox& box, const std::vector<Vec3>& bump_centre,
                double bump_radius, double skin, const BumpGrid& grid, std::vector<IndexPair>& pairs,
                std::vector<uint8_t>& images);
std::vector<IndexPair> brute_force_pairs(const State& s, const Particles& p,
                                         const PeriodicBox& box, double skin);

// Particle–fixed-sphere candidates (the sieve's bumps), gap < skin + margin (the bumps' largest
// excursion), sorted by key = (rank << 32) | bump.
std::vector<IndexPair> bump_pairs(const State& s, const Particles& p, const PeriodicBox& box,
                                  const std::vector<Vec3>& bump_centre, double bump_radius,
                                  double skin);

}  // namespace sievedem
