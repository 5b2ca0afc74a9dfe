// The fixed step's restitution error bound on Walton's law (contact/time_step.hpp), which the
// scene reader uses to refuse inaccurate steps: its conservativeness against measured head-on
// two-sphere collisions down to a few steps per contact.
#include "integrate/fixed_step.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "scene/scene.hpp"
#include "run/simulation.hpp"

namespace sievedem {
namespace {

constexpr double kK1 = 1.55e5, kRho = 1200.0, kD = 0.01;

// Head-on, equal spheres at 1 m/s, μ = 0, the contact starting at phase φ of a step (as in
// verification/two_sphere): the gap closes in (2 + φ) steps.
double measured_restitution(double e, double n, double phi) {
  const double m = kRho * M_PI * kD * kD * kD / 6, mstar = m / 2;
  const double tc = walton_contact_time(kK1, kK1 / (e * e), mstar), dt = tc / n;
  const double sep = kD + 1.0 * (2 + phi) * dt;
  const std::string text = fmt::format(
      "[[material]]\nname = \"a\"\ndensity = {}\nstiffness = {}\nrestitution = {:.17g}\nfriction = 0.0\n"
      "[[particle]]\ndiameter = {}\nposition = [{:.17g}, 0, 0]\nvelocity = [0.5, 0, 0]\n"
      "[[particle]]\ndiameter = {}\nposition = [{:.17g}, 0, 0]\nvelocity = [-0.5, 0, 0]\n"
      "[integrator]\nsteps_per_collision = 100\n[run]\nduration = 1.0\n",
      kRho, kK1, e, kD, -0.5 * sep, kD, 0.5 * sep);
  Scene sc = parse_scene(text, "two.toml");
  sc.integrator.dt = dt;  // past the reader's accuracy check: the bound itself is under test
  Simulation sim(sc);
  // Through the contact and its force-free tail ((1 − e²)/(e ω1), two_sphere's README), then on.
  const double tail = (1 - e * e) / (e * std::sqrt(kK1 / mstar));
  sim.run_until(std::ceil((tc + tail) / dt + 6) * dt, 0.0, nullptr);
  const auto v = sim.state().vel();
  EXPECT_GT(sim.state().pos()(0, 1) - sim.state().pos()(0, 0), kD) << "not separated yet";
  return (v(0, 1) - v(0, 0)) / 1.0;  // e = −u_out/u_in, u_in = −1 m/s
}

TEST(FixedStepAccuracy, RestitutionBoundIsConservativeAgainstTwoSphereRuns) {
  // The bound must hold at every start phase and every n, whole or not: a bed's contacts last no
  // whole number of steps. The previous bound (π⁴/(48n³) at e = 1) held at n = 5, 10, 25 and was
  // exceeded 2.7× at n = 4.5 and 29× at n = 50.5. Twenty phases per (e, n), from the reader's
  // loosest accepted n for e = 1 down to n = 2.8; the allowance 1e-12 is round-off of ~1000 steps.
  for (double e : {0.3, 0.6, 0.9, 1.0})
    for (double n : {2.8, 3.5, 4.5, 5.0, 7.5, 10.0, 10.5, 25.5, 50.5}) {
      // A predicted error of 100 % or more says nothing (e = 0.3 at n < 4: the spheres stay captured).
      if (walton_restitution_error(e, n) >= 1) continue;
      double worst = 0;
      for (int k = 0; k < 20; ++k) worst = std::max(worst, std::abs(measured_restitution(e, n, 0.025 + 0.05 * k) - e) / e);
      const double bound = walton_restitution_error(e, n);
      EXPECT_LE(worst, bound + 1e-12) << "e = " << e << ", n = " << n;
      std::printf("[ restitution ] e = %.1f n = %5.1f  measured |de|/e = %.3e  bound %.3e\n", e, n, worst, bound);
    }
}

}  // namespace
}  // namespace sievedem
