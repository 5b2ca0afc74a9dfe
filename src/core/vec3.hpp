// 3-vectors: the Eigen type and the helpers of the force loops on interleaved arrays
// (x0, y0, z0, x1, ...), written out component by component.
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>

// The force loop's small functions (contact laws, vector helpers) are forced inline: GCC stops
// inlining into a large loop body and would keep even a cross product out of line.
#if defined(__GNUC__)
#define SIEVEDEM_INLINE inline __attribute__((always_inline))
#else
#define SIEVEDEM_INLINE inline
#endif

namespace sievedem {

using Vec3 = Eigen::Vector3d;

// Element i of an interleaved array a.
SIEVEDEM_INLINE Vec3 load3(const double* a, int i) { return Vec3(a[3 * i], a[3 * i + 1], a[3 * i + 2]); }
SIEVEDEM_INLINE void store3(double* a, int i, const Vec3& v) {
  a[3 * i] = v[0];
  a[3 * i + 1] = v[1];
  a[3 * i + 2] = v[2];
}
SIEVEDEM_INLINE void add3(double* a, int i, const Vec3& v) {
  a[3 * i] += v[0];
  a[3 * i + 1] += v[1];
  a[3 * i + 2] += v[2];
}
// a × b, the same operations as Eigen's cross().
SIEVEDEM_INLINE Vec3 cross(const Vec3& a, const Vec3& b) {
  return Vec3(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]);
}

}  // namespace sievedem
