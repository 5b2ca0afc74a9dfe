// Neighbour search: cell list + Verlet skin. Candidate pairs are those whose surfaces are closer
// than `skin` (nearest periodic image); the list is valid until some particle has moved more than
// skin/2 since the build (then no pair outside the list can touch).
#pragma once
#include <cstdint>
#include <vector>

#include "geometry/periodic_box.hpp"
#include "model/particles.hpp"

namespace sievedem {

struct IndexPair {
  int i, j;       // particle indices (for bumps, j is the bump index)
  uint64_t key;   // (id_i << 32) | id_j with id_i < id_j; stable across rebuilds and removals
};

inline uint64_t pair_key(int64_t a, int64_t b) {
  return (static_cast<uint64_t>(a) << 32) | static_cast<uint64_t>(b);
}

// Particle–particle candidates with surface gap < skin, sorted by key. Uses a cell list; the
// result is the same set as brute_force_pairs (tested).
std::vector<IndexPair> cell_list_pairs(const State& s, const Particles& p, const PeriodicBox& box,
                                       double skin);
std::vector<IndexPair> brute_force_pairs(const State& s, const Particles& p,
                                         const PeriodicBox& box, double skin);

// Particle–fixed-sphere candidates (the sieve's bumps), gap < skin + margin (the bumps' largest
// excursion), sorted by key = (id << 32) | bump.
std::vector<IndexPair> bump_pairs(const State& s, const Particles& p, const PeriodicBox& box,
                                  const std::vector<Vec3>& bump_centre, double bump_radius,
                                  double skin);

}  // namespace sievedem
