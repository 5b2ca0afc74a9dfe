// Stability at the extremes, both integrators: K1 from 1e3 to 1e9 N/m, e from 0.05 to 1, μ from 0 to
// 2, diameters equal or 10× apart, n from 2 to 1e4. A fixed step beyond the stability bound is
// refused when the scene is built; one just inside it runs to the end with finite values; CVODE
// runs every case; a blow-up forced past the build check is stopped by the watchdog with its time,
// particle and step, before any non-finite value is reported as a result.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>
#include <tuple>

#include "integrate/cvode.hpp"
#include "integrate/fixed_step.hpp"
#include "scene/scene.hpp"
#include "run/simulation.hpp"

namespace sievedem {
namespace {

constexpr double kRho = 1200.0, kD1 = 0.01;
double sphere_mass(double d) { return kRho * M_PI * d * d * d / 6.0; }

struct Extreme {
  double k1, e, mu, ratio;  // ratio: d2/d1
};

std::string name_of(const Extreme& x) {
  return fmt::format("K1={:g} e={:g} mu={:g} d2/d1={:g}", x.k1, x.e, x.mu, x.ratio);
}

// Head-on (with a tangential component of 0.3 v when μ > 0, so that friction acts), the relative
// speed chosen so that the overlap stays near 1 % of the smaller diameter: v = 0.01·d·√(K1/m*).
struct Collision {
  std::string body;
  double duration;
  double speed;
};
Collision collision(const Extreme& x) {
  const double d2 = kD1 * x.ratio, m1 = sphere_mass(kD1), m2 = sphere_mass(d2), M = m1 + m2, ms = m1 * m2 / M;
  const double v = 0.01 * kD1 * std::sqrt(x.k1 / ms);
  const double sep = 0.5 * (kD1 + d2) + 1e-3 * kD1;
  const double tc = walton_contact_time(x.k1, x.k1 / (x.e * x.e), ms);
  const double w = x.mu > 0 ? 0.3 * v : 0.0;
  Collision c;
  c.speed = v;
  c.duration = 1e-3 * kD1 / v + 3 * tc;
  c.body = fmt::format(
      "[[material]]\nname = \"a\"\ndensity = {}\nstiffness = {}\nrestitution = {}\nfriction = {}\n"
      "tangential_stiffness_ratio = 0.773\n"
      "[[particle]]\ndiameter = {}\nposition = [{:.17g}, 0, 0]\nvelocity = [{:.17g}, {:.17g}, 0]\n"
      "[[particle]]\ndiameter = {}\nposition = [{:.17g}, 0, 0]\nvelocity = [{:.17g}, {:.17g}, 0]\n",
      kRho, x.k1, x.e, x.mu, kD1, -sep * m2 / M, v * m2 / M, w * m2 / M, d2, sep * m1 / M, -v * m1 / M, -w * m1 / M);
  return c;
}
std::string run_table(double duration) { return fmt::format("[run]\nduration = {:.17g}\n", duration); }

bool finite(const State& s) {
  for (double v : s.data())
    if (!std::isfinite(v)) return false;
  return true;
}

class Extremes : public ::testing::TestWithParam<std::tuple<double, double, double, double>> {
 protected:
  Extreme x() const {
    const auto [k1, e, mu, ratio] = GetParam();
    return {k1, e, mu, ratio};
  }
};

// The n at the stability bound: t_c / (2/ω_max) from the scene's own numbers.
double n_at_bound(const Collision& c) {
  Scene sc = parse_scene(c.body + "[integrator]\nsteps_per_collision = 1e6\n" + run_table(c.duration), "x");
  const StabilityBound b = stability_bound(sc.model, sc.particles);
  return sc.integrator.contact_time / b.dt_max;
}

TEST_P(Extremes, AFixedStepBeyondTheBoundIsRefusedAtBuildTime) {
  const Collision c = collision(x());
  const double n_min = n_at_bound(c);
  for (double n : {2.0, 0.9 * n_min}) {
    if (n >= n_min) continue;  // e = 1 without friction: n = 2 is inside the bound
    const std::string text = c.body + fmt::format("[integrator]\nsteps_per_collision = {}\n", n) + run_table(c.duration);
    try {
      parse_scene(text, "x");
      ADD_FAILURE() << name_of(x()) << ": n = " << n << " (bound " << n_min << ") was accepted";
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find("stability bound"), std::string::npos) << e.what();
      EXPECT_NE(e.key().find("integrator"), std::string::npos) << e.key();
    }
  }
}

// Inside the bound a fixed step is stable but, near it, far from accurate: at n = 1.1·n_min a
// contact lasts a step or two and the scheme's energy during it can exceed the watchdog's limit.
// Either the run ends with finite values and no energy gained, or the watchdog stops it with a
// fault that names time, particle and step; n = 1e4 always runs.
TEST_P(Extremes, FixedStepsInsideTheBoundRunOrAreStoppedByTheWatchdog) {
  const Collision c = collision(x());
  const double n_min = n_at_bound(c);
  for (double n : {std::max(2.0, 1.1 * n_min), 1e4})
    for (const char* scheme : {"symplectic_euler", "velocity_verlet"}) {
      const std::string text =
          c.body + fmt::format("[integrator]\nscheme = \"{}\"\nsteps_per_collision = {}\n", scheme, n) + run_table(c.duration);
      std::optional<Scene> scene;
      try {
        scene = parse_scene(text, "x");
      } catch (const SceneError& e) {
        // Stable but refused for accuracy (fixed_step.hpp's restitution bound, 10 %): near the
        // stability bound only, never at n = 1e4.
        EXPECT_NE(std::string(e.what()).find("predicted restitution error"), std::string::npos) << e.what();
        EXPECT_LT(n, 1e4) << name_of(x());
        continue;
      }
      Simulation sim(*scene);
      try {
        sim.run_until(c.duration, 0.0, nullptr);
      } catch (const NumericalFault& f) {
        EXPECT_LT(n, 1e4) << name_of(x()) << " " << scheme << ": " << f.what();
        const std::string what = f.what();
        EXPECT_NE(what.find("t = "), std::string::npos) << what;
        EXPECT_NE(what.find("step"), std::string::npos) << what;
        EXPECT_NE(what.find("id "), std::string::npos) << what;
        continue;
      }
      EXPECT_TRUE(finite(sim.state())) << name_of(x()) << " " << scheme << " n = " << n;
      // No energy gained beyond the leapfrog's own: its modified energy ½m u₋u₊ + ½Kα² is kept, so
      // the kinetic energy after a contact is at most 1/(1 − (ω dt/2)²) of the one before, ω dt =
      // 2·n_min/n for the stiffest spring.
      const Particles& p = sim.dynamics().particles();
      const double w = x().mu > 0 ? 0.3 * c.speed : 0.0;
      const double ke0 = 0.5 * (p.mass[0] * p.mass[1] / (p.mass[0] + p.mass[1])) * (c.speed * c.speed + w * w);
      const double ke = kinetic_energy(sim.state(), p) + rotational_energy(sim.state(), p);
      const double half = n_min / n;
      EXPECT_LE(ke, ke0 / (1 - half * half) * (1 + 1e-9)) << name_of(x()) << " " << scheme << " n = " << n;
    }
}

TEST_P(Extremes, CvodeRunsEveryCase) {
  const Collision c = collision(x());
  for (const char* method : {"adams", "bdf", "erk"}) {
    const std::string text = c.body + fmt::format("[integrator]\nkind = \"cvode\"\nmethod = \"{}\"\nrtol = 1e-6\natol = 1e-6\n", method) +
                             run_table(c.duration);
    Simulation sim(parse_scene(text, "x"));
    ASSERT_NO_THROW(sim.run_until(c.duration, 0.0, nullptr)) << name_of(x()) << " " << method;
    EXPECT_TRUE(finite(sim.state())) << name_of(x()) << " " << method;
    if (x().mu == 0) {
      // Head-on along x: the normal rebound is e exactly, to the tolerance (about 1e-4 at rtol 1e-6).
      const double u = sim.state().vel()(0, 1) - sim.state().vel()(0, 0);
      EXPECT_NEAR(u / c.speed, x().e, 2e-4) << name_of(x()) << " " << method;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(KEMuDiameters, Extremes,
                         ::testing::Combine(::testing::Values(1e3, 1e6, 1e9), ::testing::Values(0.05, 1.0),
                                            ::testing::Values(0.0, 2.0), ::testing::Values(1.0, 10.0)));

// Forced past the build check (dt set after the scene was built), a fixed step blows up: a sphere
// squeezed off-centre between two plane walls (overlaps 1.5e-3 d and 0.5e-3 d), e = 1 (a linear
// spring: Walton's dissipation above α_max would otherwise bound the motion), dt = 2.5 × 2/ω:
// the leapfrog's amplification is about 20 per step.
TEST(Stability, ABlowUpIsStoppedByTheWatchdogWithTimeParticleAndStep) {
  const std::string text = fmt::format(
      "[[material]]\nname = \"a\"\ndensity = {}\nstiffness = 1.55e5\nrestitution = 1.0\n"
      "[[particle]]\ndiameter = {}\nposition = [0, {:.17g}, 0]\n"
      "[[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n[[wall]]\npoint = [0, {:.17g}, 0]\nnormal = [0, -1, 0]\n"
      "[integrator]\nsteps_per_collision = 50\n{}",
      kRho, kD1, 0.4985 * kD1, 0.998 * kD1, run_table(0.1));
  for (const char* scheme : {"symplectic_euler", "velocity_verlet"}) {
    Scene sc = parse_scene(text, "x");
    sc.integrator.scheme = std::string(scheme) == "velocity_verlet" ? Scheme::velocity_verlet : Scheme::symplectic_euler;
    sc.integrator.dt = 2.5 * stability_bound(sc.model, sc.particles).dt_max;
    Simulation sim(sc);
    try {
      sim.run_until(0.1, 0.0, nullptr);
      ADD_FAILURE() << scheme << ": no fault";
    } catch (const NumericalFault& f) {
      const std::string what = f.what();
      EXPECT_NE(what.find("id 0"), std::string::npos) << what;  // "particle id 0" or "particle is id 0"
      EXPECT_NE(what.find("t = "), std::string::npos) << what;
      EXPECT_NE(what.find("step"), std::string::npos) << what;
      EXPECT_GT(f.time, 0.0);
      EXPECT_GT(f.step, 0);
      EXPECT_LT(f.step, 1000) << "the growth is geometric";
      EXPECT_TRUE(finite(sim.state())) << what;
    }
  }
}

// Spheres too soft for their speed overlap beyond the watchdog's limit under either integrator:
// CVODE integrates them accurately, the watchdog still refuses the physics.
TEST(Stability, TooSoftSpheresAreStoppedUnderBothIntegrators) {
  for (const std::string integ : {"[integrator]\nsteps_per_collision = 100\n", "[integrator]\nkind = \"cvode\"\n"}) {
    const std::string text = R"(
[[material]]
name = "a"
density = 1200.0
stiffness = 1e3
restitution = 0.9
[[particle]]
diameter = 0.01
position = [-0.0051, 0, 0]
velocity = [5, 0, 0]
[[particle]]
diameter = 0.01
position = [0.0051, 0, 0]
velocity = [-5, 0, 0]
)" + integ + run_table(0.01);
    Simulation sim(parse_scene(text, "x"));
    try {
      sim.run_until(0.01, 0.0, nullptr);
      FAIL() << "no fault for " << integ;
    } catch (const NumericalFault& f) {
      EXPECT_NE(std::string(f.what()).find("overlap of particle id"), std::string::npos) << f.what();
      EXPECT_TRUE(finite(sim.state()));
    }
  }
}

}  // namespace
}  // namespace sievedem
