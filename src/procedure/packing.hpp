// Packings: particle sets at rest that a pour writes and a shake starts from. Stored as the
// final-state CSV (id,diameter,x,y,z,vx,vy,vz,wx,wy,wz; SI).
#pragma once
#include <string>

#include "io/scene.hpp"

namespace sievedem {

struct Packing {
  Particles particles;
  State state;
};

// Reads a packing; every particle gets `material` of the scene. Errors name the file and line.
Packing read_packing(const std::string& path, const Scene& scene, int material);
void write_packing(const std::string& path, const Particles& p, const State& s);

// Puts a packing into a scene as its particles and resolves the time step for them.
void install_packing(Scene& scene, const Packing& packing);

}  // namespace sievedem
