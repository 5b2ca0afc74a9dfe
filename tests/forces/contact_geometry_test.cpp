// The contact-geometry kernel: normals, overlaps and contact-point velocities by hand, and the
// rates α̇ and dn/dt against central differences of the frames along a motion.
#include "forces/contact_geometry.hpp"

#include <gtest/gtest.h>

namespace sievedem {
namespace {

TEST(ContactGeometry, SphereFrameAndImageShift) {
  // x_j − x_i = (0.9, 0, 0) − (0, 0, 0), seen through the image at −1 m: d = (−0.1, 0, 0).
  const Vec3 d = separation(Vec3(0.9, 0, 0), Vec3::Zero(), Vec3(-1, 0, 0));
  const ContactFrame f = sphere_frame(d, d.squaredNorm(), 0.15);
  EXPECT_NEAR(f.dist, 0.1, 1e-15);
  EXPECT_NEAR(f.alpha, 0.05, 1e-15);
  EXPECT_NEAR((f.n - Vec3(-1, 0, 0)).norm(), 0.0, 1e-15);
}

TEST(ContactGeometry, PlaneFrame) {
  const ContactFrame f = plane_frame(Vec3(3, 0.004, -2), 0.005, Vec3(0, 0.001, 0), Vec3::UnitY());
  EXPECT_NEAR(f.dist, 0.003, 1e-15);
  EXPECT_NEAR(f.alpha, 0.002, 1e-15);
  EXPECT_EQ(f.n, Vec3(0, -1, 0));
}

TEST(ContactGeometry, RollingAddsTheContactPointsSpin) {
  // i spins about z at 10 rad/s, radius 0.1, normal +x: its contact point moves at ω × (R n) = +y.
  Vec3 v = Vec3::Zero();
  add_rolling(v, 0.1, Vec3(0, 0, 10), Vec3::UnitX());
  EXPECT_NEAR((v - Vec3(0, 1, 0)).norm(), 0.0, 1e-15);
  Vec3 w = Vec3::Zero();  // a pair: (R_i ω_i + R_j ω_j) × n
  add_rolling(w, 0.1 * Vec3(0, 0, 10) + 0.2 * Vec3(0, 0, 5), Vec3::UnitX());
  EXPECT_NEAR((w - Vec3(0, 2, 0)).norm(), 0.0, 1e-15);
}

TEST(ContactGeometry, RatesAreTheFramesDerivatives) {
  const Vec3 xi(0.01, 0.02, -0.03), xj(0.09, 0.05, 0.02), vi(0.3, -1.2, 0.4), vj(-0.5, 0.7, 0.1);
  auto frame_at = [&](double t) {
    const Vec3 d = separation(xj + t * vj, xi + t * vi, Vec3::Zero());
    return sphere_frame(d, d.squaredNorm(), 0.12);
  };
  const ContactFrame f = frame_at(0);
  const Vec3 u = vi - vj;
  const double alpha_dot = overlap_rate(f.n, u);
  const Vec3 ndot = normal_rate(f, alpha_dot, u);
  const double h = 1e-6;
  const ContactFrame a = frame_at(h), b = frame_at(-h);
  EXPECT_NEAR(alpha_dot, (a.alpha - b.alpha) / (2 * h), 1e-8);
  EXPECT_NEAR((ndot - (a.n - b.n) / (2 * h)).norm(), 0.0, 1e-6 * ndot.norm());
  EXPECT_NEAR(ndot.dot(f.n), 0.0, 1e-12);  // n stays a unit vector
}

}  // namespace
}  // namespace sievedem
