// The geometry of one contact, for both integrators (ForceField::evaluate_with's three loops and
// CVODE's right-hand side and root functions): sphere i against a sphere j, a sieve bump (a fixed
// sphere moving with the mesh) or a plane wall.
//   separation  d = x_j − x_i + s             (s: the pair's periodic image shift, fixed per build)
//   sphere      |d| = √(d·d),  n = d·(1/|d|),  α = R_i + R_j − |d|
//   plane       h = (x_i − p0)·ν,  n = −ν,  α = R_i − h   (ν the wall's unit normal, into the box)
//   velocity    v = v_i − v_j + (R_i ω_i + R_j ω_j) × n  (the contact point of i relative to j's;
//               a bump or a wall does not rotate: v = v_i − v_b + R_i (ω_i × n))
//   rates       u = v_i − v_j (centres):  α̇ = n·u,  dn/dt = (α̇ n − u)/|d|  (sphere), 0 (plane)
// Forced inline: this is the force loop's innermost code, and the loops keep their own order of
// loads and early exits (a pair beyond reach is dropped on |d|² before any square root).
#pragma once
#include <cmath>

#include "core/vec3.hpp"

namespace sievedem {

struct ContactFrame {
  Vec3 n;        // unit normal, from i towards the other body
  double alpha;  // m, overlap (> 0 while touching)
  double dist;   // m, centre distance |d| (sphere) or the centre's height h above the plane
};

// d = x_j − x_i + s, component by component (m).
SIEVEDEM_INLINE Vec3 separation(const Vec3& xj, const Vec3& xi, const Vec3& shift) {
  return Vec3(xj[0] - xi[0] + shift[0], xj[1] - xi[1] + shift[1], xj[2] - xi[2] + shift[2]);
}

// Two spheres with separation d, dist2 = d·d, r_sum = R_i + R_j.
SIEVEDEM_INLINE ContactFrame sphere_frame(const Vec3& d, double dist2, double r_sum) {
  ContactFrame f;
  f.dist = std::sqrt(dist2);
  f.n = d * (1.0 / f.dist);
  f.alpha = r_sum - f.dist;
  return f;
}

// Sphere (centre x, radius R) against the plane through p0 with unit normal ν.
SIEVEDEM_INLINE ContactFrame plane_frame(const Vec3& x, double radius, const Vec3& p0, const Vec3& normal) {
  ContactFrame f;
  f.dist = (x - p0).dot(normal);
  f.n = -normal;
  f.alpha = radius - f.dist;
  return f;
}

// v += (R_i ω_i + R_j ω_j) × n, given the sum Rw = R_i ω_i + R_j ω_j (pairs).
SIEVEDEM_INLINE void add_rolling(Vec3& v, const Vec3& rw, const Vec3& n) { v += cross(rw, n); }
// v += R_i (ω_i × n) (a sphere on a bump or a wall).
SIEVEDEM_INLINE void add_rolling(Vec3& v, double radius, const Vec3& w, const Vec3& n) { v += radius * cross(w, n); }

// α̇ = n·u, u = v_i − v_j the centres' relative velocity (or v_i − v_wall).
SIEVEDEM_INLINE double overlap_rate(const Vec3& n, const Vec3& u) { return n.dot(u); }
// dn/dt = (α̇ n − u)/|d| for a sphere–sphere or sphere–bump frame (a plane's n is constant).
SIEVEDEM_INLINE Vec3 normal_rate(const ContactFrame& f, double alpha_dot, const Vec3& u) {
  return (alpha_dot * f.n - u) / f.dist;
}

}  // namespace sievedem
