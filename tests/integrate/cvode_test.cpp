// CvodeIntegrator and the laws' rate forms it runs on (integrate/cvode.hpp; the frozen branches in
// contact/normal_walton.hpp, the rate in contact/tangential_walton_braun.hpp): the pieces agree
// with walton_normal()/walton_braun(); head-on and oblique impacts with events switch exactly at
// the law's kinks and reach the exact restitution; without events the law is integrated across
// the kinks; steps land on t_stop; costs are counted; contacts are not missed in long free
// flights; histories reach ForceField; every SUNDIALS failure names the call.
#include "integrate/cvode.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <string>

#include "integrate/fixed_step.hpp"
#include "scene/scene.hpp"
#include "run/simulation.hpp"

namespace sievedem {
namespace {

constexpr double kTight = 1e-12;  // arithmetic on O(1) numbers: round-off only
constexpr double kK1 = 1.55e5, kRho = 1200.0, kD = 0.01;
double sphere_mass(double d = kD) { return kRho * M_PI * d * d * d / 6.0; }

std::string cvode_table(const char* method, double rtol, bool events = true) {
  return fmt::format("[integrator]\nkind = \"cvode\"\nmethod = \"{}\"\nrtol = {}\natol = {}\nevents = {}\n", method, rtol, rtol,
                     events ? "true" : "false");
}

// Two spheres (diameters d1, d2) approaching head-on at 1 m/s, centre of mass at rest.
std::string head_on(double e, double d1, double d2, const std::string& integrator, double mu = 0.0) {
  const double m1 = sphere_mass(d1), m2 = sphere_mass(d2), M = m1 + m2, sep = 0.5 * (d1 + d2) + 2e-5;
  return fmt::format(
      "[[material]]\nname = \"a\"\ndensity = {}\nstiffness = {}\nrestitution = {}\nfriction = {}\n"
      "tangential_stiffness_ratio = 0.773\n"
      "[[particle]]\ndiameter = {}\nposition = [{:.17g}, 0, 0]\nvelocity = [{:.17g}, 0, 0]\n"
      "[[particle]]\ndiameter = {}\nposition = [{:.17g}, 0, 0]\nvelocity = [{:.17g}, 0, 0]\n{}\n[run]\nduration = 4e-4\n",
      kRho, kK1, e, mu, d1, -sep * m2 / M, m2 / M, d2, sep * m1 / M, -m1 / M, integrator);
}

std::string oblique_wall(double mu, double vt, double vn, const std::string& integrator, double duration = 4e-4) {
  return fmt::format(
      "[[material]]\nname = \"a\"\ndensity = {}\nstiffness = {}\nrestitution = 0.9\nfriction = {}\n"
      "tangential_stiffness_ratio = 0.773\n"
      "[[particle]]\ndiameter = {}\nposition = [0, {:.17g}, 0]\nvelocity = [{}, {}, 0]\n"
      "[[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n{}\n[run]\nduration = {}\n",
      kRho, kK1, mu, kD, 0.5 * kD + 2e-5, vt, -vn, integrator, duration);
}

CvodeIntegrator& cvode_of(Simulation& sim) { return dynamic_cast<CvodeIntegrator&>(sim.integrator()); }

// ---- whole impacts ----

TEST(Cvode, HeadOnSwitchesAtTheKinksAndReachesTheExactRestitution) {
  for (const char* method : {"adams", "bdf"}) {
    const double e = 0.6;
    Simulation sim(parse_scene(head_on(e, 0.01, 0.02, cvode_table(method, 1e-9)), "t"));
    cvode_of(sim).log_events(true);
    sim.run_until(4e-4, 0.0, nullptr);
    const double u = sim.state().vel()(0, 1) - sim.state().vel()(0, 0);
    EXPECT_NEAR(u, e, 1e-6) << method;
    const auto& ev = cvode_of(sim).events();
    ASSERT_EQ(ev.size(), 4u) << method;
    EXPECT_EQ(ev[0].to, NormalBranch::loading);
    EXPECT_EQ(ev[1].to, NormalBranch::unloading);
    EXPECT_EQ(ev[2].to, NormalBranch::released);
    EXPECT_EQ(ev[3].to, NormalBranch::separated);
    // Force duration t_c = (π/2)(1+e)√(m*/K1), from the roots.
    const double m1 = sphere_mass(0.01), m2 = sphere_mass(0.02);
    const double tc = walton_contact_time(kK1, kK1 / (e * e), m1 * m2 / (m1 + m2));
    EXPECT_NEAR(ev[2].t - ev[0].t, tc, 1e-7 * tc) << method;
    EXPECT_NEAR(ev[0].t, 2e-5, 1e-15);
    const IntegratorCounters& c = sim.integrator().counters();
    EXPECT_EQ(c.root_events, 4);
    // The first CVodeInit and one restart per switch but the last: released → separated leaves
    // the right-hand side the same (no force on either side), so CVODE keeps its history.
    EXPECT_EQ(c.reinitialisations, 4);
    EXPECT_GT(c.force_evaluations, c.steps);
    if (std::string(method) == "bdf") {
      EXPECT_GT(c.jacobian_evaluations, 0);
      EXPECT_GT(c.linear_solves, 0);
    } else {
      EXPECT_EQ(c.jacobian_evaluations, 0);
    }
  }
}

// ARKODE's explicit Runge–Kutta (method "erk"): the same four switches, a restart (ERKStepReset)
// at each but the last, and the restitution and contact time within bounds derived from rtol.
// Bounds. The error test keeps each step's local error at WRMS ≤ 1 of the weights, so one
// component may take √n_y of its weight: per step a velocity error ≤ √n_y (rtol·V_s + atol·V)
// and a position error ≤ √n_y ((rtol + atol)·L + 16 u |x|) (cvode/solver.cpp), n_y = 18 (two
// spheres, no slots at μ = 0), V_s = 1 m/s (the relative speed), V ≤ V_s and L = 1e-3 d_min here.
// Each switch adds the error of the interpolated state at the root (Hermite, degree 4, on
// 5th-order steps: of the order of a step's local error), counted as one more step. A contact is
// half a period of each branch's harmonic oscillator, whose flow keeps the energy norm, so local
// errors add without growth over the N steps + switches: the relative velocity u (two spheres)
// is off by at most B_v = 2 N √n_y (rtol V_s + atol V), and the release time by the position
// error 2 N √n_y ((rtol + atol) L + 16 u |x|) over the release speed e V_s plus t_c B_v/(e V_s)
// (a velocity error δv shifts the end of a contact of length t_c by at most t_c δv/(e V_s)).
TEST(Cvode, ErkHeadOnRestitutionAndContactTimeWithinBoundsThatFallWithRtol) {
  const double e = 0.6, d1 = 0.01, d2 = 0.02, V_s = 1.0;
  const double m1 = sphere_mass(d1), m2 = sphere_mass(d2), mstar = m1 * m2 / (m1 + m2);
  const double tc = walton_contact_time(kK1, kK1 / (e * e), mstar);
  const double L = std::min(1e-3 * d1, V_s * std::sqrt(mstar / kK1)), V = L * std::sqrt(kK1 / mstar);
  const double x_max = 0.5 * (d1 + d2), ny = 18;
  double last_bound = HUGE_VAL;
  for (const double rtol : {1e-6, 1e-9, 1e-12}) {
    Simulation sim(parse_scene(head_on(e, d1, d2, cvode_table("erk", rtol)), "t"));
    cvode_of(sim).log_events(true);
    sim.run_until(4e-4, 0.0, nullptr);
    EXPECT_EQ(sim.integrator().name(), "arkode_erk");
    const auto& ev = cvode_of(sim).events();
    ASSERT_EQ(ev.size(), 4u) << rtol;
    EXPECT_EQ(ev[0].to, NormalBranch::loading);
    EXPECT_EQ(ev[1].to, NormalBranch::unloading);
    EXPECT_EQ(ev[2].to, NormalBranch::released);
    EXPECT_EQ(ev[3].to, NormalBranch::separated);
    const IntegratorCounters& c = sim.integrator().counters();
    EXPECT_EQ(c.root_events, 4);
    EXPECT_EQ(c.reinitialisations, 4);  // ERKStepCreate and a reset at each switch but the last
    const double N = static_cast<double>(c.steps + c.root_events);
    const double B_v = 2 * N * std::sqrt(ny) * (rtol * V_s + rtol * V);
    const double B_x = 2 * N * std::sqrt(ny) * (2 * rtol * L + 16 * DBL_EPSILON * x_max);
    const double B_t = B_x / (e * V_s) + tc * B_v / (e * V_s);
    const double u = sim.state().vel()(0, 1) - sim.state().vel()(0, 0);
    EXPECT_NEAR(u, e * V_s, B_v) << "rtol " << rtol << ", " << c.steps << " steps";
    EXPECT_NEAR(ev[2].t - ev[0].t, tc, B_t) << "rtol " << rtol;
    EXPECT_LT(B_v, last_bound);
    last_bound = B_v;
    // The bound is not loose by orders beyond the measured error at the tightest tolerance only by
    // the round-off: at rtol 1e-6 the error must be a visible part of it (the test can fail).
    if (rtol == 1e-6) EXPECT_GT(std::abs(u - e * V_s), 1e-4 * B_v) << "bound far too loose to test anything";
  }
}

TEST(Cvode, WithoutEventsTheKinksAreIntegratedAcross) {
  Simulation sim(parse_scene(head_on(0.9, kD, kD, cvode_table("adams", 1e-6, false)), "t"));
  sim.run_until(4e-4, 0.0, nullptr);
  const double u = sim.state().vel()(0, 1) - sim.state().vel()(0, 0);
  EXPECT_NEAR(u, 0.9, 2e-3);
  EXPECT_EQ(sim.integrator().counters().root_events, 0);
  EXPECT_EQ(sim.integrator().name(), "cvode_adams_noevents");
}

TEST(Cvode, ObliqueImpactAgreesWithTheFixedStepLimit) {
  // μ = 0.8 at 45°: partial slip with a reversal. Velocity Verlet converges as C/n here (with
  // friction the tangential increments are first order), so its error at n = 2e4 is about
  // |VV(2e4) − VV(1e4)|; allowed: twice that.
  auto verlet = [](double n) {
    auto sim = std::make_unique<Simulation>(parse_scene(
        oblique_wall(0.8, 0.5, 0.5, fmt::format("[integrator]\nkind = \"fixed\"\nsteps_per_collision = {}\n", n)), "t"));
    sim->run_until(4e-4, 0.0, nullptr);
    return sim;
  };
  const auto ref = verlet(20000), half = verlet(10000);
  const double tol_v = 2 * std::abs(ref->state().vel()(0, 0) - half->state().vel()(0, 0));
  const double tol_w = 2 * std::abs(ref->state().omega()(2, 0) - half->state().omega()(2, 0));
  for (const char* method : {"adams", "bdf", "erk"}) {
    Simulation sim(parse_scene(oblique_wall(0.8, 0.5, 0.5, cvode_table(method, 1e-8)), "t"));
    sim.run_until(4e-4, 0.0, nullptr);
    EXPECT_NEAR(sim.state().vel()(0, 0), ref->state().vel()(0, 0), tol_v) << method;
    EXPECT_NEAR(sim.state().vel()(1, 0), 0.45, 1e-6) << method;
    EXPECT_NEAR(sim.state().omega()(2, 0), ref->state().omega()(2, 0), tol_w) << method;
    EXPECT_GE(sim.integrator().counters().root_events, 6) << method;  // stick/slide and a reversal
  }
}

TEST(Cvode, StepsLandOnTheStopTimeAndOutputsAreExact) {
  struct Times : Observer {
    std::vector<double> t;
    void on_output(const Simulation& s) override { t.push_back(s.time()); }
  } obs;
  Simulation sim(parse_scene(head_on(0.9, kD, kD, cvode_table("adams", 1e-6)), "t"));
  sim.run_until(4e-4, 5e-5, &obs);
  EXPECT_EQ(sim.time(), 4e-4);
  ASSERT_EQ(obs.t.size(), 8u);
  for (std::size_t k = 0; k < obs.t.size(); ++k) EXPECT_NEAR(obs.t[k], 5e-5 * (k + 1), 1e-18);
}

TEST(Cvode, NoContactIsMissedInALongFreeFlight) {
  // 0.1 m apart at 1 m/s: free flight is a polynomial, so without the approach cap one step would
  // carry the spheres through each other unseen.
  const std::string text = fmt::format(
      "[[material]]\nname = \"a\"\ndensity = {}\nstiffness = {}\nrestitution = 0.9\n"
      "[[particle]]\ndiameter = 0.01\nposition = [-0.055, 0, 0]\nvelocity = [0.5, 0, 0]\n"
      "[[particle]]\ndiameter = 0.01\nposition = [0.055, 0, 0]\nvelocity = [-0.5, 0, 0]\n{}\n[run]\nduration = 0.2\n",
      kRho, kK1, cvode_table("adams", 1e-6));
  Simulation sim(parse_scene(text, "t"));
  sim.run_until(0.2, 0.0, nullptr);
  EXPECT_NEAR(sim.state().vel()(0, 1), 0.45, 1e-5);
  EXPECT_GT(sim.integrator().counters().neighbor_rebuilds, 10);  // the list kept up with the flight
}

TEST(Cvode, ADroppedSphereBouncesOffThePlane) {
  // Falling from rest: the approach speed starts at zero, so the cap must use the acceleration.
  const std::string text = fmt::format(
      "gravity = [0, -9.81, 0]\n[[material]]\nname = \"a\"\ndensity = {}\nstiffness = {}\nrestitution = 0.9\n"
      "[[particle]]\ndiameter = 0.01\nposition = [0, 0.01, 0]\n[[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n{}\n"
      "[run]\nduration = 0.05\n",
      kRho, kK1, cvode_table("adams", 1e-6));
  Simulation sim(parse_scene(text, "t"));
  double lowest = 1;
  struct Low : Observer {
    double* y;
    void on_step(const Simulation& s, const EvaluationStats&) override { *y = std::min(*y, s.state().pos()(1, 0)); }
  } obs;
  obs.y = &lowest;
  sim.run_until(0.05, 0.0, &obs);
  // First impact at √(2·0.005/g) = 0.0319 s with 0.313 m/s; the overlap stays ~ v√(m/K1).
  EXPECT_GT(lowest, 0.005 - 1e-4);
  EXPECT_LT(lowest, 0.005);
  EXPECT_GT(sim.state().vel()(1, 0), 0.0);  // on its way up again at 0.05 s
}

TEST(Cvode, HistoriesAreWrittenBackToDynamics) {
  Simulation sim(parse_scene(oblique_wall(0.8, 0.5, 0.5, cvode_table("adams", 1e-7)), "t"));
  sim.run_until(1.2e-4, 0.0, nullptr);  // in contact (from 4e-5 s), past the end of loading
  const ContactHistory& h = sim.dynamics().wall_history()[0];
  EXPECT_TRUE(h.touching);
  EXPECT_GT(h.alpha_max, 0.0);
  EXPECT_GT(h.tangential.force.norm(), 0.0);
  EXPECT_NEAR(h.tangential.force[1], 0.0, 1e-12);  // in the tangent plane of the wall
  sim.run_until(4e-4, 0.0, nullptr);
  EXPECT_FALSE(sim.dynamics().wall_history()[0].touching);
}

TEST(Cvode, PeriodicWrapRebuildsAndContinues) {
  // Two spheres collide across the periodic boundary of x; the neighbour list rebuilds (and
  // wraps) mid-run, which re-initialises CVODE.
  const std::string text = fmt::format(
      "[[material]]\nname = \"a\"\ndensity = {}\nstiffness = {}\nrestitution = 0.9\n"
      "[box]\nperiodic = [\"x\"]\nlo = [0, -1, -1]\nhi = [0.05, 1, 1]\n"
      "[[particle]]\ndiameter = 0.01\nposition = [0.045, 0, 0]\nvelocity = [0.5, 0, 0]\n"
      "[[particle]]\ndiameter = 0.01\nposition = [0.015, 0, 0]\nvelocity = [-0.5, 0, 0]\n{}\n[run]\nduration = 0.02\n",
      kRho, kK1, cvode_table("adams", 1e-8));
  Simulation sim(parse_scene(text, "t"));
  sim.run_until(0.02, 0.0, nullptr);
  EXPECT_NEAR(sim.state().vel()(0, 0), -0.45, 1e-6);
  EXPECT_NEAR(sim.state().vel()(0, 1), 0.45, 1e-6);
  EXPECT_GT(sim.integrator().counters().neighbor_rebuilds, 1);
}

TEST(Cvode, SundialsFailuresNameTheCallAndFlag) {
  // A non-finite state makes every RHS evaluation fail (recoverably): CVODE (ARKODE) gives up.
  for (const char* method : {"adams", "erk"}) {
    Scene sc = parse_scene(head_on(0.9, kD, kD, cvode_table(method, 1e-6)), "t");
    Simulation sim(sc);
    sim.state().vel()(0, 0) = std::nan("");
    EvaluationStats st;
    double t = 0;
    try {
      sim.integrator().advance(sim.dynamics(), sim.state(), t, 1e-4, st);
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      const char* expected = std::string(method) == "erk" ? "failed with ARK_" : "CVode failed with CV_";
      EXPECT_NE(what.find(expected), std::string::npos) << what;
      EXPECT_NE(what.find("at t = "), std::string::npos) << what;
    }
  }
}

TEST(Cvode, TheTightestAcceptedToleranceRunsFarFromTheOrigin) {
  // Issue 14 item 3: at the reader's floor rtol = atol = 100·DBL_EPSILON the absolute position
  // tolerance (rtol + atol)·L is 4.4e-19 m, below one ulp (1.4e-17 m) of a coordinate 0.1 m from
  // the origin, and CVODE stopped at t = 0 with CV_TOO_MUCH_ACC (u·‖y‖_WRMS = 50 > 1). With the
  // round-off term 16·u·|x| in the weight it must run the head-on impact through.
  for (const char* method : {"adams", "erk"}) {
  std::string text = head_on(0.9, kD, kD, cvode_table(method, kCvodeMinTolerance));
  // Shift both spheres by +0.1 m in x (the text has "position = [x, 0, 0]").
  std::size_t pos = 0;
  while ((pos = text.find("position = [", pos)) != std::string::npos) {
    pos += std::string("position = [").size();
    const std::size_t comma = text.find(',', pos);
    const double x = std::stod(text.substr(pos, comma - pos)) + 0.1;
    text.replace(pos, comma - pos, fmt::format("{:.17g}", x));
  }
  Simulation sim(parse_scene(text, "far.toml"));
  EXPECT_EQ(cvode_of(sim).settings().rtol, kCvodeMinTolerance);
  ASSERT_NO_THROW(sim.run_until(4e-4, 0.0, nullptr));
  const auto v = sim.state().vel();
  // e = 0.9 exactly for Walton's law; CVODE at this rtol resolves it far below 1e-6 (its error at
  // rtol = 1e-9 is below 5e-8, verification/cvode/README.md).
  EXPECT_NEAR(v(0, 1) - v(0, 0), 0.9, 1e-6) << method;
  }
}

TEST(Cvode, RefusesAnRtolTooLooseToResolveAContact) {
  // rtol = 0.1 admits a velocity error of 40 % of the impact speed per step: the extremes grid
  // found energy gained with exit 0. Refused before any step, with the bound to use.
  // The scene reader refuses it (exit 2, naming integrator.rtol), and so does the integrator itself
  // for a caller that builds its settings directly.
  try {
    parse_scene(head_on(0.5, kD, kD, cvode_table("adams", 0.1)), "t");
    FAIL() << "accepted by the scene reader";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("integrator.rtol"), std::string::npos) << e.what();
  }
  CvodeSettings loose;
  loose.rtol = 0.1;
  try {
    CvodeIntegrator integrator(loose);
    FAIL() << "accepted by CvodeIntegrator";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("use rtol <= 0.01"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(Simulation(parse_scene(head_on(0.5, kD, kD, cvode_table("adams", 1e-2)), "t")));
  // erk: the loosest rtol is kErkMaxRtol = 1e-3 (cvode.hpp: at 1e-2 an oblique pair gained 29 %).
  EXPECT_THROW(parse_scene(head_on(0.5, kD, kD, cvode_table("erk", 1e-2)), "t"), SceneError);
  CvodeSettings erk_loose;
  erk_loose.method = Multistep::erk;
  erk_loose.rtol = 2e-3;
  EXPECT_THROW(CvodeIntegrator{erk_loose}, std::invalid_argument);
  EXPECT_NO_THROW(Simulation(parse_scene(head_on(0.5, kD, kD, cvode_table("erk", kErkMaxRtol)), "t")));
}

TEST(Cvode, RefusesLawsWithoutRoots) {
  const std::string text = fmt::format(
      "[[material]]\nname = \"a\"\ndensity = {}\nstiffness = {}\ngamma_n = 100.0\nnormal_model = \"hooke\"\n"
      "[[particle]]\ndiameter = 0.01\nposition = [-0.006, 0, 0]\nvelocity = [0.5, 0, 0]\n"
      "[[particle]]\ndiameter = 0.01\nposition = [0.006, 0, 0]\nvelocity = [-0.5, 0, 0]\n{}\n[run]\nduration = 1e-3\n",
      kRho, kK1, cvode_table("adams", 1e-6));
  try {
    Simulation sim(parse_scene(text, "t"));
    FAIL() << "no exception";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.key(), "integrator.kind");
  }
}


// ---- issue 14: stiff contacts, frame independence, stalls, the energy check ----

constexpr double kGlass = 2500.0;
double glass_mass(double d) { return kGlass * M_PI * d * d * d / 6.0; }

// Glass spheres of 4 and 7 mm, K1 = 1e9 N/m, e = 0.05, head-on at 1 m/s (centre of mass drifting
// at `drift` m/s along x). The impact overlap is v√(m*/K1) = 2.7e-7 m, 15× below 1e-3 d_min, and
// the release root starts at e²·α_max = 6.6e-10 m.
std::string stiff_head_on(const std::string& integrator, double drift = 0.0) {
  const double d1 = 0.004, d2 = 0.007, m1 = glass_mass(d1), m2 = glass_mass(d2), M = m1 + m2, sep = 0.5 * (d1 + d2) + 1e-7;
  return fmt::format(
      "[[material]]\nname = \"glass\"\ndensity = {}\nstiffness = 1e9\nrestitution = 0.05\nfriction = 0\n"
      "[[particle]]\ndiameter = {}\nposition = [{:.17g}, 0, 0]\nvelocity = [{:.17g}, 0, 0]\n"
      "[[particle]]\ndiameter = {}\nposition = [{:.17g}, 0, 0]\nvelocity = [{:.17g}, 0, 0]\n{}\n[run]\nduration = 2e-4\n",
      kGlass, d1, -sep * m2 / M, m2 / M + drift, d2, sep * m1 / M, -m1 / M + drift, integrator);
}

// CVODE's bound on an impact's restitution error (verification/extremes/README.md): each accepted
// step errs by at most √n_y·(rtol·V_s + atol·V) ≤ √n_y·(rtol + atol)·V_s per velocity component,
// the branches are linear oscillators (no amplification) and the relative velocity is a difference
// of two: |Δe| ≤ 2·N·√n_y·(rtol + atol)·V_s/u0.
double restitution_bound(long steps, int n_y, double rtol, double atol, double vs, double u0) {
  return 2.0 * steps * std::sqrt(n_y) * (rtol + atol) * vs / u0;
}

double kinetic(const Simulation& sim) {
  const auto& p = sim.dynamics().particles();
  double e = 0;
  for (std::size_t i = 0; i < sim.state().size(); ++i)
    e += 0.5 * p.mass[i] * sim.state().vel().col(i).squaredNorm() + 0.5 / p.inv_inertia[i] * sim.state().omega().col(i).squaredNorm();
  return e;
}

TEST(CvodeStiff, HeadOnGlassAtLooseTolerancesIsRightOrStopped) {
  // Issue 14: e = 3.32 (energy ×11) at rtol 1e-2, e = −0.035 at 1e-3/1e-4 (pulled back together),
  // BDF captured, all with exit 0: the release root was masked (below a scene-wide noise level) and
  // the unloading line continued into attraction. Now: a correct e within CVODE's bound with no
  // energy gained, the spheres apart, the release located by the root finder — or a fault.
  for (const char* method : {"adams", "bdf"})
    for (double rtol : {1e-2, 1e-3, 1e-4}) {
      const std::string what = fmt::format("{} rtol {}", method, rtol);
      Simulation sim(parse_scene(stiff_head_on(cvode_table(method, rtol)), "t"));
      cvode_of(sim).log_events(true);
      const double e0 = kinetic(sim);
      try {
        sim.run_until(2e-4, 0.0, nullptr);
      } catch (const NumericalFault& f) {
        EXPECT_NE(std::string(f.what()).find("rtol"), std::string::npos) << what << ": " << f.what();
        continue;
      }
      const double u = sim.state().vel()(0, 1) - sim.state().vel()(0, 0);
      const double bound = restitution_bound(sim.integrator().counters().steps, 18, rtol, rtol, 1.0, 1.0);
      EXPECT_GE(u, 0.0) << what;
      EXPECT_LE(std::abs(u - 0.05), bound) << what << ": e = " << u;
      EXPECT_LE(kinetic(sim), e0 * (1 + 1e-9)) << what << ": energy gained";
      const double gap = sim.state().pos()(0, 1) - sim.state().pos()(0, 0) - 0.0055;
      EXPECT_GT(gap, 0.0) << what << ": still overlapping";
      bool released = false;
      for (const CvodeEvent& ev : cvode_of(sim).events())
        released = released || (ev.from == NormalBranch::unloading && ev.to == NormalBranch::released && !ev.late);
      EXPECT_TRUE(released) << what << ": the release root was not located";
    }
}

TEST(CvodeStiff, SteepFrictionalWallImpactEndsInBoundedTime) {
  // Issue 14: μ = 2 at 80° on the same stiff glass: 60 s and 5.9 M steps of 8.6e-16 s for a third
  // of the run at rtol 1e-4 (a Zeno stall as μN → 0 sliding), and at rtol 1e-2 the sphere ended
  // inside the wall. Now either a fault or, within seconds, a rebound off the wall with e_n = e
  // within CVODE's bound and a tangential impulse within Coulomb's, spin from the same impulse.
  const double d = 0.004, th = 80 * M_PI / 180, un = std::cos(th), ut = std::sin(th);
  for (double rtol : {1e-2, 1e-4}) {
    const std::string text = fmt::format(
        "[[material]]\nname = \"glass\"\ndensity = {}\nstiffness = 1e9\nrestitution = 0.05\nfriction = 2\n"
        "tangential_stiffness_ratio = 0.773\n"
        "[[particle]]\ndiameter = {}\nposition = [0, {:.17g}, 0]\nvelocity = [{:.17g}, {:.17g}, 0]\n"
        "[[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n"
        "[integrator]\nkind = \"cvode\"\nmethod = \"adams\"\nrtol = {}\n[run]\nduration = 2e-5\n",
        kGlass, d, 0.5 * d + 2e-7, ut, -un, rtol);
    Simulation sim(parse_scene(text, "t"));
    const double e0 = kinetic(sim);
    const auto wall0 = std::chrono::steady_clock::now();
    try {
      sim.run_until(2e-5, 0.0, nullptr);
    } catch (const NumericalFault& f) {
      EXPECT_NE(std::string(f.what()).find("rtol"), std::string::npos) << f.what();
      continue;
    }
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(), 10.0) << rtol;
    const double atol = 1e-9;
    const int n_y = 9 + 3 * 8;
    const double B = restitution_bound(sim.integrator().counters().steps, n_y, rtol, atol, 1.0, un);
    const Vec3 v = sim.state().vel().col(0);
    EXPECT_GT(sim.state().pos()(1, 0), 0.5 * d) << rtol << ": inside the wall";
    EXPECT_LE(std::abs(v[1] / un - 0.05), B) << rtol;
    const double dvt = ut - v[0], cap = 2.0 * (1 + v[1] / un) * un;
    EXPECT_GE(dvt, -B * un) << rtol;
    EXPECT_LE(dvt, cap + B * un) << rtol;
    EXPECT_NEAR(-sim.state().omega()(2, 0) * 0.5 * d, 2.5 * dvt, 2.5 * B * un + 1e-9) << rtol;
    EXPECT_LE(kinetic(sim), e0 * (1 + 1e-9)) << rtol;
  }
}

TEST(CvodeStiff, ErrorWeightsDoNotDependOnTheFrame) {
  // Issue 14 item 2: rtol·|v_i| made a uniform 5 m/s drift cost 37 % more RHS evaluations and the
  // contact time 14–400× less accurate. With the relative-speed scale the drifting impact takes the
  // same steps, to the round-off of the shifted positions (allowed: 10 % of the evaluations), and
  // reaches the same e within CVODE's bound and the same force duration to its round-off.
  auto run = [](double drift, double& e, double& tc, long& rhs, long& steps) {
    // A skin of 1 m: the neighbour list's step cap and rebuilds (which do depend on how far the
    // particles move in the box) stay out of the comparison.
    Simulation sim(parse_scene(head_on(0.6, 0.01, 0.02, cvode_table("adams", 1e-6)) + "\n[neighbor]\nskin = 1.0\n", "t"));
    for (std::size_t i = 0; i < 2; ++i) sim.state().vel()(0, i) += drift;
    cvode_of(sim).log_events(true);
    sim.run_until(4e-4, 0.0, nullptr);
    e = sim.state().vel()(0, 1) - sim.state().vel()(0, 0);
    const auto& ev = cvode_of(sim).events();
    double t0 = NAN, t1 = NAN;
    for (const CvodeEvent& x : ev) {
      if (x.to == NormalBranch::loading && std::isnan(t0)) t0 = x.t;
      if (x.to == NormalBranch::released && std::isnan(t1)) t1 = x.t;
    }
    tc = t1 - t0;
    rhs = cvode_of(sim).cvode_counters().rhs_evaluations;
    steps = sim.integrator().counters().steps;
  };
  double e0, tc0, e5, tc5;
  long rhs0, rhs5, n0, n5;
  run(0.0, e0, tc0, rhs0, n0);
  run(5.0, e5, tc5, rhs5, n5);
  EXPECT_LE(std::abs(rhs5 - rhs0), 0.1 * rhs0) << rhs0 << " vs " << rhs5;
  const double B = restitution_bound(std::max(n0, n5), 18, 1e-6, 1e-6, 1.0, 1.0);
  EXPECT_LE(std::abs(e5 - 0.6), B);
  EXPECT_LE(std::abs(e5 - e0), 2 * B);
  const double m1 = sphere_mass(0.01), m2 = sphere_mass(0.02);
  const double tc = walton_contact_time(kK1, kK1 / 0.36, m1 * m2 / (m1 + m2));
  // The same steps give the same error (3.7e-10 s here); 2× allows for the rounding of positions
  // shifted by 2 mm (the issue saw 14–400×).
  EXPECT_LE(std::abs(tc5 - tc), 2 * std::abs(tc0 - tc) + 1e-15) << "drift " << tc5 - tc << " vs " << tc0 - tc;
}

TEST(CvodeStiff, AStallIsAFaultThatNamesTheContactAndTheRemedy) {
  // The stall guard: with a budget of 200 steps per 1e-2 t_c, the stiff Walton–Braun hugging at the
  // start of a gross-sliding contact (Adams, rtol 1e-9: steps of ~1e-13 s) stops as a fault.
  Simulation sim(parse_scene(oblique_wall(0.1, 1.0, 0.1, cvode_table("adams", 1e-9)), "t"));
  cvode_of(sim).stall_budget(200);
  try {
    sim.run_until(4e-4, 0.0, nullptr);
    FAIL() << "no fault";
  } catch (const NumericalFault& f) {
    const std::string what = f.what();
    EXPECT_EQ(f.kind, NumericalFault::Kind::integrator);
    EXPECT_NE(what.find("CVODE stalled"), std::string::npos) << what;
    EXPECT_NE(what.find("particle id 0 – wall 0"), std::string::npos) << what;
    EXPECT_NE(what.find("rtol"), std::string::npos) << what;
    EXPECT_NE(what.find("kind = \"fixed\""), std::string::npos) << what;
    ASSERT_EQ(f.ids.size(), 1u);
  }
}

// Impacts of the extremes grid (verification/extremes, its scene built the same way): glass
// (ρ = 2500 kg/m³, K1 = 1e9 N/m, ratk 0.773), 1 m/s at 80° from the normal, a 4 mm sphere on a plane
// wall or against a 40 mm sphere (centre of mass at rest), the contact starting after half an
// impact overlap of free flight. duration: the grid's, t_hit + 3·t_c + the force-free tail of the
// released overlap (CVODE's first step depends on it, and with it the whole step sequence).
std::string grid_impact(bool wall, double e, double mu, double rtol, double& duration) {
  const double rho = 2500, d1 = 0.004, d2 = 0.04, k1 = 1e9, th = 80 * M_PI / 180, un = std::cos(th), ut = std::sin(th);
  const double m1 = rho * M_PI * d1 * d1 * d1 / 6, m2 = rho * M_PI * d2 * d2 * d2 / 6, M = m1 + m2;
  const double mstar = wall ? m1 : m1 * m2 / M;
  const double alpha_s = un / std::sqrt(k1 / mstar), gap = 0.5 * alpha_s, t_hit = gap / un;
  duration = t_hit + 3 * walton_contact_time(k1, k1 / (e * e), mstar) + 2 * alpha_s * (1 - e * e) / (e * un);
  std::string s = fmt::format(
      "[[material]]\nname = \"glass\"\ndensity = {}\nstiffness = {}\nrestitution = {}\nfriction = {}\n"
      "tangential_stiffness_ratio = 0.773\n",
      rho, k1, e, mu);
  auto particle = [](double d, double x, double y, double vx, double vy) {
    return fmt::format("[[particle]]\ndiameter = {:.17g}\nposition = [{:.17g}, {:.17g}, 0]\nvelocity = [{:.17g}, {:.17g}, 0]\n", d, x, y,
                       vx, vy);
  };
  if (wall) {
    s += particle(d1, -ut * t_hit, 0.5 * d1 + gap, ut, -un) + "[[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n";
  } else {
    const double sep = 0.5 * (d1 + d2) + gap;
    s += particle(d1, -sep * m2 / M, -m2 / M * ut * t_hit, m2 / M * un, m2 / M * ut);
    s += particle(d2, sep * m1 / M, m1 / M * ut * t_hit, -m1 / M * un, -m1 / M * ut);
  }
  return s + fmt::format("[integrator]\nkind = \"cvode\"\nmethod = \"bdf\"\nrtol = {0}\natol = {0}\n[run]\nduration = {1:.17g}\n", rtol,
                         duration);
}

TEST(CvodeStiff, ABranchEndTheStepsCannotReachIsSwitchedThere) {
  // Issue 14's Zeno stall as μN → 0 in slide mode (e = 0.05, μ = 2, BDF at rtol = atol = 1e-10): the
  // steps shrank to 1e-17 s with α − α0 = 1e-18 m, a few ulps of the coordinate, and the release
  // root's sign change was never seen; the stall guard stopped the run after 2e5 steps. The end is
  // now switched within its noise once a step is shorter than the minimum step (stuck_at_end()),
  // and the impact is right: the wall's normal is fixed, so e_num = −v_y′/u0 is the head-on one,
  // within the grid's CVODE bound B_e = 2·N·√n_y·(rtol + atol)·v0/u0 (n_y = 9 + 3·8 stored-force
  // components); no energy gained beyond round-off; the sphere off the wall at the end.
  double duration;
  Simulation sim(parse_scene(grid_impact(true, 0.05, 2.0, 1e-10, duration), "t"));
  const double e0 = kinetic(sim), un = std::cos(80 * M_PI / 180);
  const auto t0 = std::chrono::steady_clock::now();
  sim.run_until(duration, 0.0, nullptr);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const long steps = sim.integrator().counters().steps;
  const double B = 2.0 * steps * std::sqrt(9.0 + 24.0) * 2e-10 / un;
  EXPECT_NEAR(sim.state().vel()(1, 0) / un, 0.05, B) << steps << " steps";
  EXPECT_LE(kinetic(sim), e0 * (1 + 1e-9));
  EXPECT_GT(sim.state().pos()(1, 0), 0.002);
  EXPECT_LT(steps, 20000);  // the stall took 2e5 (the stall guard's budget)
  EXPECT_LT(wall, 5.0);
}

TEST(CvodeStiff, AStallAtAContactEventIsAFaultNamingTheContactAndItsMode) {
  // Issue 14 item 1: the per-event step budget (step_caps.cpp). The 4/40 mm glass pair at 80°,
  // μ = 2, e = 0.05, BDF at rtol = atol = 1e-12 takes steps of 5e-18 s (2e-11 of √(m*/K1)) from the
  // start of the contact, below what moves the coordinates, and recovers by itself after ~2.5e4 of
  // them (the full extremes grid: a pass; the default budget is 1e5). A budget of 1000
  // (event_budget()) stops it at the 1001st such step since the switch, fast (~1000 steps per 0.2 s
  // of one BDF pair; 5 s allows for a machine 25× busier), naming the pair, its mode and what to
  // change.
  double duration;
  Simulation sim(parse_scene(grid_impact(false, 0.05, 2.0, 1e-12, duration), "t"));
  cvode_of(sim).event_budget(1000);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    sim.run_until(duration, 0.0, nullptr);
    FAIL() << "no fault";
  } catch (const NumericalFault& f) {
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const std::string what = f.what();
    EXPECT_EQ(f.kind, NumericalFault::Kind::integrator);
    EXPECT_NE(what.find("CVODE stalled at one contact: 1001 steps shorter than the minimum step"), std::string::npos) << what;
    EXPECT_NE(what.find("particle id 0 – particle id 1"), std::string::npos) << what;
    EXPECT_NE(what.find("(loading, sticking, overlap 0 m"), std::string::npos) << what;  // its mode, at its start
    EXPECT_NE(what.find("rtol = 1e-12"), std::string::npos) << what;
    EXPECT_NE(what.find("method = \"adams\""), std::string::npos) << what;
    EXPECT_NE(what.find("kind = \"fixed\""), std::string::npos) << what;
    EXPECT_EQ(f.ids, (std::vector<int64_t>{0, 1}));
    EXPECT_LT(f.step, 2000) << what;  // the budget, not the stall guard (2e5 steps)
    EXPECT_LT(wall, 5.0);
  }
}

// Issue 14: the WRMS norm over the integrated components only. A second, mirrored copy of a
// frictional head-on impact far away (y → −y) doubles every integrated component's error and
// the count of integrated components, so the norm √(Σ(e_i w_i)²/N_int) is the same and so is
// the step sequence. The slot pool (8 slots of 3 forces) did not double: while its free slots
// counted in N_y, one pair had N_y = 18 + 24 with 21 integrated, two had 36 + 24 with 42, and the
// two runs took different steps.
std::string two_head_ons(int copies, const char* method) {
  std::string s = fmt::format("[[material]]\nname = \"a\"\ndensity = {}\nstiffness = {}\nrestitution = 0.9\nfriction = 0.5\n"
                              "tangential_stiffness_ratio = 0.773\n", kRho, kK1);
  const double sep = kD + 2e-5;  // m, between the centres: 2e-5 m apart
  for (int c = 0; c < copies; ++c) {
    const double y = c == 0 ? 0.05 : -0.05;  // m: mirrored, so that |y| (the round-off term of the weight) is the same
    s += fmt::format("[[particle]]\ndiameter = {}\nposition = [{:.17g}, {}, 0]\nvelocity = [0.5, 0, 0]\n", kD, -0.5 * sep, y);
    s += fmt::format("[[particle]]\ndiameter = {}\nposition = [{:.17g}, {}, 0]\nvelocity = [-0.5, 0, 0]\n", kD, 0.5 * sep, y);
  }
  return s + cvode_table(method, 1e-8) + "\n[run]\nduration = 4e-4\n";
}

TEST(Cvode, ComponentsThatAreNotIntegratedDoNotChangeTheSteps) {
  // BDF too: its difference-quotient Jacobian divides by the weights (a zero weight gives an
  // infinite increment to a component that no force reads).
  for (const char* method : {"adams", "bdf"}) {
  long rhs[2], steps[2];
  double u[2];
  for (int copies = 1; copies <= 2; ++copies) {
    Simulation sim(parse_scene(two_head_ons(copies, method), "t"));
    sim.run_until(4e-4, 0.0, nullptr);
    rhs[copies - 1] = cvode_of(sim).cvode_counters().rhs_evaluations;  // without BDF's Jacobian columns (one per component)
    steps[copies - 1] = sim.integrator().counters().steps;
    u[copies - 1] = sim.state().vel()(0, 1) - sim.state().vel()(0, 0);
  }
  EXPECT_EQ(steps[1], steps[0]) << method;
  EXPECT_EQ(rhs[1], rhs[0]) << method;
  // The norms differ in their last bits (a sum of 42 squares against one of 21), so the steps and
  // root times do too: u agrees far better than either run's error |u − e| ≈ 2e-7, within rtol.
  EXPECT_NEAR(u[1], u[0], 1e-8) << method;
  EXPECT_NEAR(u[0], 0.9, 1e-5) << method;  // e: the impact is resolved (rtol 1e-8; the head-on test holds 1e-6 at 1e-9)
  }
}

TEST(Cvode, TheEnergyWatchdogWatchesCvodeToo) {
  // Issue 14: the energy check was off for CVODE, so e = 3.32 (energy ×11) passed. Energy put in
  // from outside mid-run (velocities doubled, no work done by any boundary) now stops the run.
  struct Pump : Observer {
    bool done = false;
    void on_step(const Simulation& s, const EvaluationStats&) override {
      if (done || s.time() < 2.5e-4) return;  // after the impact (it ends by 2.3e-4 s)
      done = true;
      const_cast<Simulation&>(s).state().vel() *= 2.0;
    }
  } pump;
  Simulation sim(parse_scene(head_on(0.9, kD, kD, cvode_table("adams", 1e-6)), "t"));
  try {
    sim.run_until(1e-3, 0.0, &pump);
    FAIL() << "no fault";
  } catch (const NumericalFault& f) {
    EXPECT_EQ(f.kind, NumericalFault::Kind::energy_growth) << f.what();
  }
}

}  // namespace
}  // namespace sievedem
