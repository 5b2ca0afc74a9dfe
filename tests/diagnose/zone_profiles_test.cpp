// Zone volumes and the mass hold-up are exact for hand-placed spheres.
#include "diagnose/zone_profiles.hpp"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include <cmath>

#include "integrate/fixed_step.hpp"

namespace sievedem {
namespace {

TEST(ZoneProfiles, SliceVolumesAddUpToTheSphere) {
  const double r = 0.005, yc = 0.0123;
  double total = 0;
  for (int k = -3; k < 6; ++k) total += sphere_slice_volume(yc, r, 0.004 * k, 0.004 * (k + 1));
  EXPECT_NEAR(total, 4.0 / 3.0 * M_PI * r * r * r, 1e-20);
  // A half sphere: the slab from the centre up holds exactly half.
  EXPECT_NEAR(sphere_slice_volume(yc, r, yc, yc + 1), 2.0 / 3.0 * M_PI * r * r * r, 1e-20);
  // A cap of height h holds πh²(3r − h)/3.
  const double h = 0.002;
  EXPECT_NEAR(sphere_slice_volume(yc, r, yc + r - h, yc + 1), M_PI * h * h * (3 * r - h) / 3, 1e-20);
}

TEST(ZoneProfiles, SolidFractionAndTemperatureOfPlacedSpheres) {
  // Two spheres wholly inside zone 1 (y in [0.01, 0.02)), velocities ±1 m/s in x: mean 0, T = 1/3.
  const double area = 0.04 * 0.04, r = 0.004;
  ZoneProfiles z(0.0, 0.01, 3, area);
  Particles p;
  p.add(0, 0, 2 * r, 1000);
  p.add(1, 0, 2 * r, 1000);
  State s(2);
  s.pos().col(0) = Vec3(0.01, 0.015, 0.01);
  s.pos().col(1) = Vec3(0.03, 0.015, 0.03);
  s.vel().col(0) = Vec3(1, 0, 0);
  s.vel().col(1) = Vec3(-1, 0, 0);
  z.sample(s, p, {1000});
  const auto a = z.short_term();
  const double v = 4.0 / 3.0 * M_PI * r * r * r;
  EXPECT_NEAR(a.solid_fraction[1], 2 * v / (area * 0.01), 1e-14);
  EXPECT_EQ(a.solid_fraction[0], 0.0);
  EXPECT_NEAR(a.velocity_x[1], 0.0, 1e-15);
  EXPECT_NEAR(a.granular_temperature[1], 1.0 / 3.0, 1e-14);
}

// Issue 12 item 2: unpack read as many sums as this object's zones, whatever the vector held.
TEST(ZoneProfiles, UnpackRefusesSumsOfAnotherZoneCount) {
  ZoneProfiles forty(0.0, 0.01, 40, 0.0016), four_hundred(0.0, 0.01, 400, 0.0016);
  const std::vector<double> v = forty.pack();
  ASSERT_EQ(v.size(), forty.packed_size());
  EXPECT_EQ(v.size(), 2u * (18 * 40 + 2));
  EXPECT_THROW(four_hundred.unpack(v), std::length_error);
  EXPECT_THROW(forty.unpack(std::vector<double>(v.begin(), v.end() - 1)), std::length_error);
  EXPECT_THROW(forty.unpack({}), std::length_error);
  EXPECT_NO_THROW(forty.unpack(v));
}

// W = √(T/(σ g)) with the scene's g; without gravity W has no scale and is NaN.
TEST(ZoneProfiles, FluctuationRatioUsesTheScenesGravityAndIsNanWithout) {
  EXPECT_EQ(fluctuation_ratio(0.04, 0.01, 9.81), std::sqrt(0.04 / (0.01 * 9.81)));
  EXPECT_DOUBLE_EQ(fluctuation_ratio(0.01 * 1.62, 0.01, 1.62), 1.0);  // the Moon's g
  EXPECT_EQ(fluctuation_ratio(0.0, 0.01, 9.81), 0.0);
  EXPECT_TRUE(std::isnan(fluctuation_ratio(0.04, 0.01, 0.0)));
}

// The zone split of the contact part, worked by hand: zones of h = 0.01 m from y = 0, area 1e-4 m².
//   A: centre y = 0.015, l = (0, −0.01, 0), f = (0, 2, 0) N (pushed up from below): −l_y f_y = 0.02 N m,
//      the segment [0.005, 0.015] half in zone 0 and half in zone 1: 0.01 N m each.
//   B: centre y = 0.025, l = (0.008, 0, 0), f = (−3, 0, 0) N: horizontal, wholly zone 2: xx 0.024 N m.
//   C: centre y = 0.012, l = (0.006, 0.008, 0), f = (−1, −1.5, 0) N, the segment [0.012, 0.020] in
//      zone 1: xx −(0.006)(−1) = 0.006, yy −(0.008)(−1.5) = 0.012,
//      xy −(0.006·(−1.5) + 0.008·(−1))/2 = 0.0085 N m.
// Stress = sum / (A h) = sum · 1e6 Pa (the spheres at rest: no kinetic part).
TEST(ZoneProfiles, ContactStressSplitsEachBranchByItsShareOfTheZones) {
  const double area = 1e-4, h = 0.01;
  ZoneProfiles z(0.0, h, 3, area);
  Particles p;
  State s(3);
  for (int i = 0; i < 3; ++i) p.add(i, 0, 1e-4, 1000);
  s.pos().col(0) = Vec3(0, 0.015, 0);
  s.pos().col(1) = Vec3(0, 0.025, 0);
  s.pos().col(2) = Vec3(0, 0.012, 0);
  const std::vector<ContactReport> c = {
      {ContactEvent::wall, 0, 0, Vec3(0, -0.01, 0), Vec3(0, 2, 0)},
      {ContactEvent::pair, 1, 2, Vec3(0.008, 0, 0), Vec3(-3, 0, 0)},
      {ContactEvent::pair, 2, 1, Vec3(0.006, 0.008, 0), Vec3(-1, -1.5, 0)},
  };
  z.sample(s, p, {1000}, &c);
  const auto a = z.short_term();
  const double V = area * h;
  enum { xx, yy, zz, xy, yz, xz };
  const double tol = 1e-12;  // rounding of sums of a few products of order 1e-2 N m, over V = 1e-6 m³
  EXPECT_NEAR(a.stress[yy][0], 0.01 / V, tol / V);
  EXPECT_NEAR(a.stress[yy][1], (0.01 + 0.012) / V, tol / V);
  EXPECT_NEAR(a.stress[xx][1], 0.006 / V, tol / V);
  EXPECT_NEAR(a.stress[xy][1], 0.0085 / V, tol / V);
  EXPECT_NEAR(a.stress[xx][2], 0.024 / V, tol / V);
  EXPECT_EQ(a.stress[yy][2], 0.0);
  EXPECT_EQ(a.stress[xx][0], 0.0);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(a.stress[zz][k], 0.0);
    EXPECT_EQ(a.stress[yz][k], 0.0);
    EXPECT_EQ(a.stress[xz][k], 0.0);
    EXPECT_EQ(a.kinetic_stress[yy][k], 0.0);
    const double tr = a.stress[xx][k] + a.stress[yy][k] + a.stress[zz][k];
    EXPECT_NEAR(a.pressure[k], tr / 3, 1e-9);
  }
  // Zone 1: σ = diag(6000, 22000, 0) Pa with σ_xy = 8500 Pa: p = 28000/3, √J₂ of s = σ − p·1.
  const double p1 = 28000.0 / 3, d0 = 6000 - p1, d1 = 22000 - p1, d2 = -p1;
  EXPECT_NEAR(a.deviatoric_stress[1], std::sqrt(0.5 * (d0 * d0 + d1 * d1 + d2 * d2) + 8500.0 * 8500.0), 1e-6);
  // A segment reaching below the zones keeps only its share inside them: from y = 0.005 down to −0.005.
  std::vector<double> out(18, 0.0);
  z.add_contact(0.005, Vec3(0, -0.01, 0), Vec3(0, 2, 0), out);
  EXPECT_NEAR(out[6 * 0 + 1], 0.01, 1e-15);
  // Without the contacts (CVODE) the total stress is NaN, the kinetic part still there.
  z.reset_short_term();
  z.sample(s, p, {1000}, nullptr);
  EXPECT_TRUE(std::isnan(z.short_term().stress[yy][1]));
  EXPECT_TRUE(std::isnan(z.short_term().pressure[1]));
  EXPECT_EQ(z.short_term().kinetic_stress[yy][1], 0.0);
}

// A bed at rest under gravity on a floor at y = 0 (a plane wall, or a still sieve mesh with its
// bump centres in y = 0 and 9.1 mm diagonal holes that hold the 10 mm spheres), periodic in x and z
// (no side walls): the contact part of σ_yy in a zone is the zone mean of the weight per area of
// the spheres whose centres lie above y, W(y) = (g/A) Σ_{y_i > y} m_i. Exact in equilibrium: sphere
// by sphere the contact forces balance gravity, so the vertical force on the spheres above a plane
// y — carried by the branches crossing it, pair branches between centres and floor branches from a
// centre to the plane or the bump centre — equals their weight. The spheres are equal and the zone
// height is one diameter, but the identity has no smoothing error: W is counted at the centres, as
// the branches start there (a count by sphere slices would differ by up to half the weight of the
// spheres the plane cuts). Off equilibrium the defect is Σ_{y_i > y} F_iy, F_i the net force, so
//   |σ_yy(Y) − W̄(Y)| ≤ Σ_i |F_iy| / A + σ_yy^kinetic(Y)
// is the stated error (the static bed has no other statistical error: every sample is the same).
// The mean shear over the bed: V σ_xy = −½ Σ_c (l_x f_y + l_y f_x) = −½ Σ_c (l × f)_z − Σ_c l_y f_x;
// Σ_c (l × f)_z is the net contact torque Σ_i T_iz up to the difference between |l| and the force
// loop's torque arms (R_i + R_j for a pair, R_i at a bump or wall), and −Σ_c l_y f_x =
// ∫ Σ_{y_i > y} F_ix dy ≤ H Σ_i |F_ix| (H the zones' height), so
//   |σ̄_xy| ≤ (½ Σ_i |T_iz| + ½ Σ_c ||l_c| − arms_c| |f_c| + H Σ_i |F_ix|) / V.
void settled_bed_carries_its_weight(bool mesh) {
  SCOPED_TRACE(mesh ? "still mesh" : "plane floor");
  Material m;
  m.name = "a";
  m.density = 1200;
  m.normal_model = NormalModel::hooke;
  m.stiffness = 2e4;          // k_n, N/m: ω0 = √(k_n/m*) ≈ 8000 rad/s, contact time ≈ 0.4 ms
  m.gamma_n = 4000;           // damping ratio γ_n/(2ω0) ≈ 0.25: e ≈ 0.44
  m.tangential_model = TangentialModel::history;
  m.tangential_stiffness_ratio = 2.0 / 7.0;
  m.gamma_t = 2000;
  m.friction = 0.5;
  Model model;
  model.materials = {m};
  model.gravity = Vec3(0, -9.81, 0);
  if (mesh) {
    SieveMesh sv;
    sv.pitch = 0.01;
    sv.apertures = 5;
    sv.bump_diameter = 0.005;
    model.sieve = sv;
  } else {
    model.walls = {PlaneWall{}};
  }
  const double L = 0.05, d = 0.01;
  model.box.periodic = {true, false, true};
  model.box.hi = Vec3(L, 0, L);
  model.build_laws();
  Particles p;
  const int nx = 4, layers = 8, n = nx * nx * layers;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  State s(n);
  for (int q = 0; q < n; ++q) {
    p.add(q, 0, d, m.density);
    const int ix = q % nx, iz = (q / nx) % nx, iy = q / (nx * nx);
    s.pos().col(q) = Vec3((ix + 0.5 + 0.1 * u(rng)) * L / nx, 0.006 + 0.0115 * iy, (iz + 0.5 + 0.1 * u(rng)) * L / nx);
  }
  ForceField dyn(model, p, NeighborSettings{});
  FixedStep fs(Scheme::velocity_verlet, 1e-5);  // ω0 dt = 0.08
  double t = 0;
  dyn.rebuild_neighbors(s, t);
  EvaluationStats st;
  // Settle (test only, to reach rest sooner): 0.3 s of fall and pile-up under a drag of rate 30/s,
  // then 0.5 s at 300/s. The drag is no force of the bed: the net force F_i below, from which the
  // bound is taken, is that of the contacts and gravity alone.
  for (int k = 0; k < 80000; ++k) {
    fs.step(dyn, s, t, st);
    const double rate = k < 30000 ? 30 : 300;
    s.vel() *= 1 - rate * 1e-5;
    s.omega() *= 1 - rate * 1e-5;
  }
  const double h = d, area = L * L;
  const int zones = 10;
  ZoneProfiles z(0.0, h, zones, area);
  const std::vector<ContactReport> c = dyn.touching_contacts(t, s);
  z.sample(s, dyn.particles(), {m.density}, &c);
  const auto a = z.long_term();
  enum { xx, yy, zz, xy };
  // The net forces and torques, from a copy (the run's histories untouched).
  ForceField probe = dyn;
  Forces f;
  probe.evaluate(t, t, 0.0, s, f);
  double total_weight = 0, fy = 0, fx = 0, tz = 0, slack = 0;
  for (int i = 0; i < n; ++i) {
    total_weight += dyn.particles().mass[i] * 9.81;
    fx += std::abs(f.force[3 * i]);
    fy += std::abs(f.force[3 * i + 1]);
    tz += std::abs(f.torque[3 * i + 2]);
  }
  // The force loop's torque arms: R_i and R_j (a pair), R_i (a bump or a wall); the branch's
  // length differs from their sum by the overlap, or by the bump radius less it.
  for (const ContactReport& r : c) {
    const double arms = r.kind == ContactEvent::pair ? d : 0.5 * d;
    slack += std::abs(r.branch.norm() - arms) * r.force.norm();
  }
  // At rest: the residual force a small part of the weight (else the bound below says little).
  ASSERT_LT(fy, 1e-2 * total_weight);
  int floor_contacts = 0;
  for (const ContactReport& r : c) floor_contacts += r.kind != ContactEvent::pair;
  ASSERT_GT(floor_contacts, 8);
  // W̄(Y) = (g/(A h)) Σ_i m_i · (length of [lower, min(upper, y_i)]), the zone mean of W(y).
  auto weight_mean = [&](int k) {
    double w = 0;
    for (int i = 0; i < n; ++i)
      w += dyn.particles().mass[i] * 9.81 * std::clamp(s.pos()(1, i) - z.lower()[k], 0.0, h);
    return w / (area * h);
  };
  const double bound_yy = fy / area;
  for (int k = 0; k < zones; ++k) {
    const double W = weight_mean(k);
    EXPECT_NEAR(a.stress[yy][k], W, bound_yy + a.kinetic_stress[yy][k] + 1e-9 * total_weight / area) << "zone " << k;
  }
  // The floor zone carries (almost) the whole weight: the lowest centres are R above the floor.
  EXPECT_GT(a.stress[yy][0], 0.4 * total_weight / area);
  // The mean shear over the bed.
  double mean_xy = 0, mean_yy = 0;
  for (int k = 0; k < zones; ++k) mean_xy += a.stress[xy][k] / zones, mean_yy += a.stress[yy][k] / zones;
  const double V = area * h * zones;
  const double shear_bound = (0.5 * tz + 0.5 * slack + h * zones * fx) / V + 1e-9 * total_weight / area;
  EXPECT_LE(std::abs(mean_xy), shear_bound);
  // On a plane floor the bound is the residual's alone: small against σ_yy, so the mean shear is.
  // On the mesh it also holds Σ r_b |f_c| over the bump contacts (the torque the bumps take, which
  // the spheres' torques do not see), so it says less there.
  if (!mesh) EXPECT_LT(shear_bound, 1e-2 * mean_yy);
  // The kinetic part of a bed at rest: nothing against the weight.
  for (int k = 0; k < zones; ++k) EXPECT_LT(a.kinetic_stress[yy][k], 1e-6 * total_weight / area);

  // Without the floor contacts the weight never reaches the floor: the lowest zone misses it by far.
  std::vector<ContactReport> no_floor;
  for (const ContactReport& r : c)
    if (r.kind == ContactEvent::pair) no_floor.push_back(r);
  ZoneProfiles without(0.0, h, zones, area);
  without.sample(s, dyn.particles(), {m.density}, &no_floor);
  EXPECT_GT(std::abs(without.long_term().stress[yy][0] - weight_mean(0)), 100 * (bound_yy + 1e-9 * total_weight / area));
  // The sampling pass changed no history: a second visit reports the same forces.
  const std::vector<ContactReport> again = dyn.touching_contacts(t, s);
  ASSERT_EQ(again.size(), c.size());
  for (std::size_t q = 0; q < c.size(); ++q) EXPECT_EQ(again[q].force, c[q].force);
}

TEST(ZoneProfiles, SettledBedCarriesItsWeightToTheFloor) {
  settled_bed_carries_its_weight(false);
  settled_bed_carries_its_weight(true);
}

}  // namespace
}  // namespace sievedem
