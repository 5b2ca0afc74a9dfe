// Physics properties every time integrator keeps, each within that integrator's own accuracy,
// run over the fixed step (symplectic_euler, velocity_verlet) and CVODE (adams, bdf) and ARKODE (erk):
//   - a head-on impact on Walton's law rebounds with e = √(K1/K2), within the fixed step's bound
//     walton_restitution_error(e, n) at n = t_c/dt, or CVODE's 2·N·√n_y·(rtol + atol)·V_s/u0;
//   - an elastic sphere–wall impact (K2 = K1) gains no energy beyond that bound, (1 + δ)² − 1;
//   - a pair collision keeps the total momentum (equal and opposite forces) to round-off.
#include "integrate/time_integrator.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "integrate/cvode.hpp"
#include "integrate/fixed_step.hpp"
#include "run/simulation.hpp"
#include "scene/scene.hpp"

namespace sievedem {
namespace {

constexpr double kK1 = 1.55e5, kRho = 1200.0, kD = 0.01, kE = 0.6;
constexpr double kRtol = 1e-8;  // CVODE's rtol = atol here

struct IntegratorCase {
  const char* name;
  const char* kind;    // fixed | cvode
  const char* method;  // the fixed step's scheme, CVODE's method
};

std::string integrator_table(const IntegratorCase& c) {
  if (std::string(c.kind) == "fixed")
    return fmt::format("[integrator]\nkind = \"fixed\"\nscheme = \"{}\"\nsteps_per_collision = 50\n", c.method);
  return fmt::format("[integrator]\nkind = \"cvode\"\nmethod = \"{}\"\nrtol = {}\natol = {}\n", c.method, kRtol, kRtol);
}

double sphere_mass(double d) { return kRho * M_PI * d * d * d / 6.0; }

// Two spheres (diameters d1, d2) 2e-5 m apart approaching head-on at 1 m/s, centre of mass at rest.
std::string head_on(double e, double d1, double d2, const std::string& integrator) {
  const double m1 = sphere_mass(d1), m2 = sphere_mass(d2), M = m1 + m2, sep = 0.5 * (d1 + d2) + 2e-5;
  return fmt::format(
      "[[material]]\nname = \"a\"\ndensity = {}\nstiffness = {}\nrestitution = {}\nfriction = 0\n"
      "[[particle]]\ndiameter = {}\nposition = [{:.17g}, 0, 0]\nvelocity = [{:.17g}, 0, 0]\n"
      "[[particle]]\ndiameter = {}\nposition = [{:.17g}, 0, 0]\nvelocity = [{:.17g}, 0, 0]\n{}\n[run]\nduration = 4e-4\n",
      kRho, kK1, e, d1, -sep * m2 / M, m2 / M, d2, sep * m1 / M, -m1 / M, integrator);
}

// One sphere 2e-5 m above the plane y = 0, falling onto it at 1 m/s (no gravity), e = 1.
std::string onto_wall(const std::string& integrator) {
  return fmt::format(
      "[[material]]\nname = \"a\"\ndensity = {}\nstiffness = {}\nrestitution = 1\nfriction = 0\n"
      "[[particle]]\ndiameter = {}\nposition = [0, {:.17g}, 0]\nvelocity = [0, -1, 0]\n"
      "[[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n{}\n[run]\nduration = 4e-4\n",
      kRho, kK1, kD, 0.5 * kD + 2e-5, integrator);
}

class IntegratorProperties : public ::testing::TestWithParam<IntegratorCase> {
 protected:
  bool fixed() const { return std::string(GetParam().kind) == "fixed"; }
  // The bound on |Δe| of one impact with restitution e, reduced mass m*, impact speed u0 (m/s)
  // and scene speed V_s, after the run `sim`.
  double restitution_tolerance(const Simulation& sim, double e, double mstar, double u0) const {
    if (fixed()) {
      const double tc = walton_contact_time(kK1, kK1 / (e * e), mstar);
      return e * walton_restitution_error(e, tc / sim.dt());
    }
    // Each accepted step errs by at most √n_y·(rtol·V_s + atol·V) per velocity component, the
    // branches are linear oscillators and the relative velocity is a difference of two
    // (verification/extremes/README.md): |Δe| ≤ 2·N·√n_y·(rtol + atol)·V_s/u0, V_s = u0 here.
    const double n_y = static_cast<double>(sim.state().data().size());
    return 2.0 * sim.integrator().counters().steps * std::sqrt(n_y) * 2 * kRtol;
  }
};

TEST_P(IntegratorProperties, HeadOnRestitutionIsWaltons) {
  Simulation sim(parse_scene(head_on(kE, kD, kD, integrator_table(GetParam())), "t"));
  sim.run_until(4e-4, 0.0, nullptr);
  const double e = sim.state().vel()(0, 1) - sim.state().vel()(0, 0);  // u_in = 1 m/s
  const double tol = restitution_tolerance(sim, kE, 0.5 * sphere_mass(kD), 1.0);
  EXPECT_LT(tol, 0.05 * kE) << "a bound this loose tests nothing";
  EXPECT_NEAR(e, kE, tol);
  EXPECT_GT(sim.state().pos()(0, 1) - sim.state().pos()(0, 0), kD) << "still in contact";
}

TEST_P(IntegratorProperties, AnElasticWallImpactGainsNoEnergy) {
  Simulation sim(parse_scene(onto_wall(integrator_table(GetParam())), "t"));
  sim.run_until(4e-4, 0.0, nullptr);
  const double v = sim.state().vel()(1, 0);
  ASSERT_GT(v, 0.0) << "not rebounding";
  ASSERT_GT(sim.state().pos()(1, 0), 0.5 * kD) << "still in contact";
  const double de = restitution_tolerance(sim, 1.0, sphere_mass(kD), 1.0);
  // E_out/E_in = e_num² ≤ (1 + |Δe|)²: no gain beyond the integrator's error.
  EXPECT_LE(v * v, (1 + de) * (1 + de));
  EXPECT_GT(v * v, (1 - de) * (1 - de)) << "an elastic impact lost energy";
}

TEST_P(IntegratorProperties, APairCollisionKeepsTheMomentum) {
  const double d1 = kD, d2 = 2 * kD, m1 = sphere_mass(d1), m2 = sphere_mass(d2);
  Simulation sim(parse_scene(head_on(kE, d1, d2, integrator_table(GetParam())), "t"));
  const double p_in = m1 * sim.state().vel()(0, 0);
  sim.run_until(4e-4, 0.0, nullptr);
  const double p = m1 * sim.state().vel()(0, 0) + m2 * sim.state().vel()(0, 1);
  // Zero at the start (centre of mass at rest); equal and opposite forces leave the round-off of
  // a = F·(1/m) per step and evaluation.
  EXPECT_NEAR(p, 0.0, 1e-12 * std::abs(p_in)) << "momentum " << p << " kg m/s of " << p_in;
  EXPECT_NE(sim.state().vel()(0, 0), m2 / (m1 + m2)) << "no collision";
}

INSTANTIATE_TEST_SUITE_P(EveryIntegrator, IntegratorProperties,
                         ::testing::Values(IntegratorCase{"symplectic_euler", "fixed", "symplectic_euler"},
                                           IntegratorCase{"velocity_verlet", "fixed", "velocity_verlet"},
                                           IntegratorCase{"cvode_adams", "cvode", "adams"},
                                           IntegratorCase{"cvode_bdf", "cvode", "bdf"},
                                           IntegratorCase{"arkode_erk", "cvode", "erk"}),
                         [](const ::testing::TestParamInfo<IntegratorCase>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace sievedem
