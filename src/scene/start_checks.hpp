// The starting state's geometry, checked before a run: centres inside the box, overlaps with
// spheres, walls and sieve bumps within kMaxStartOverlap.
#pragma once
#include <cstddef>
#include <functional>
#include <string>
#include <tuple>

#include "scene/spec.hpp"

namespace sievedem {

// Names particle i in a start-check message: file, line and key.
using ParticleName = std::function<std::tuple<std::string, int, std::string>(std::size_t)>;

// The largest overlap (of the smaller diameter) two spheres, a sphere and a wall or a sphere and a
// sieve bump may have at the start: a settled bed's overlaps are far smaller (m g / K1 ~ 4e-11 m for
// one thesis sphere, ~1e-8 m under a deep bed), a misplaced sphere's far larger.
inline constexpr double kMaxStartOverlap = 0.01;

// Refuses (SceneError with the file, line and key name_of gives for the particle) a starting state
// with a centre outside the box on a bounded non-periodic axis (not the sieve's y, where passing is
// normal), or spheres overlapping each other, a wall or a sieve bump by more than kMaxStartOverlap
// of the smaller diameter.
void check_start_state(const Scene& scene, const ParticleName& name_of);

// Refuses (SceneError naming `source` and the particle id) a starting state with a centre outside the
// box on a bounded non-periodic axis, or spheres overlapping each other, a wall or a sieve bump by
// more than kMaxStartOverlap of the smaller diameter. For a packing installed into a scene.
void check_start(const Scene& scene, const std::string& source);

}  // namespace sievedem
