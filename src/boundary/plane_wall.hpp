// A plane wall: an infinite-mass boundary (thesis 2.4.2) with a prescribed motion.
#pragma once
#include "core/state.hpp"
#include "boundary/motion.hpp"

namespace sievedem {

struct PlaneWall {
  Vec3 point = Vec3::Zero();   // m, a point of the plane at t = 0
  Vec3 normal = Vec3::UnitY(); // unit, pointing into the region where particles live
  int material = 0;
  BoundaryMotion motion;

  // Signed distance of x from the plane at time t (m), positive on the particles' side.
  double distance(const Vec3& x, double t) const {
    return (x - point - motion.displacement(t)).dot(normal);
  }
};

}  // namespace sievedem
