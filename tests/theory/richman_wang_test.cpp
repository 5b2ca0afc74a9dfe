// Tests of theory/richman_wang: thesis eqs (1-3-3)..(1-3-6), (3-4-1), (3-4-2) and Table 3.7.
#include "theory/richman_wang.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_sf_erf.h>
#include <gsl/gsl_sf_log.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace sievedem::theory {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = std::numeric_limits<double>::epsilon();
const double kSqrtPi = std::sqrt(kPi);

// ---- F(phi) = exp(-phi^2) + sqrt(pi) phi erfc(-phi) ------------------------------------------

TEST(TheoryErfcTerm, ValueAndSlopeAtZero) {
  EXPECT_EQ(erfc_term(0.0), 1.0);  // exp(0) + 0: exact
  // F'(phi) = sqrt(pi) erfc(-phi), so F'(0) = sqrt(pi). A central difference with h = 1e-4 has
  // truncation error F'''(0) h^2/6 = 0 (F'' = 2 exp(-phi^2) is even) plus O(h^4), and round-off
  // ~ eps F/h ~ 2e-12.
  const double h = 1e-4;
  EXPECT_NEAR((erfc_term(h) - erfc_term(-h)) / (2 * h), kSqrtPi, 1e-10);
}

// F(phi) - F(-phi) = sqrt(pi) phi [erfc(-phi) + erfc(phi)] = 2 sqrt(pi) phi exactly, because
// erfc(-x) = 2 - erfc(x). Both branches (gsl_sf_erfc above phi = -2, the continued fraction below)
// are exercised; the error allowed is a few ulp of the larger side.
TEST(TheoryErfcTerm, AntisymmetricPartIsTwoSqrtPiPhi) {
  for (double phi : {1e-6, 0.1, 0.5, 1.0, 1.9, 2.0, 2.1, 2.5, 4.0, 8.0}) {
    const double lhs = erfc_term(phi) - erfc_term(-phi);
    EXPECT_NEAR(lhs, 2.0 * kSqrtPi * phi, 8 * kEps * erfc_term(phi)) << "phi = " << phi;
  }
}

// phi -> +inf: F(phi) = 2 sqrt(pi) phi + F(-phi), and F(-x) < exp(-x^2)/(2 x^2) (first term of the
// asymptotic series, see below), so F/(2 sqrt(pi) phi) - 1 < exp(-phi^2)/(4 sqrt(pi) phi^3).
TEST(TheoryErfcTerm, LargePositivePhiIsTwoSqrtPiPhi) {
  for (double phi : {3.0, 5.0, 10.0, 30.0, 1e3}) {
    const double rel = erfc_term(phi) / (2.0 * kSqrtPi * phi) - 1.0;
    const double bound = std::exp(-phi * phi) / (4.0 * kSqrtPi * phi * phi * phi);
    EXPECT_GE(rel, -4 * kEps) << phi;
    EXPECT_LE(rel, bound + 4 * kEps) << phi;
  }
  EXPECT_EQ(erfc_term(INFINITY), INFINITY);
}

// phi = -x -> -inf: F(-x) = sqrt(pi) ierfc(x) = exp(-x^2)/(2x^2) [1 - 3/(2x^2) + 15/(4x^4) - ...],
// an alternating asymptotic series whose partial sums bracket the value. F -> 0.
TEST(TheoryErfcTerm, LargeNegativePhiGoesToZero) {
  for (double x : {3.0, 5.0, 10.0, 20.0, 26.0}) {
    const double lead = std::exp(-x * x) / (2.0 * x * x);
    const double f = erfc_term(-x);
    EXPECT_LE(f, lead * (1 + 4 * kEps)) << x;
    EXPECT_GE(f, lead * (1.0 - 1.5 / (x * x)) * (1 - 4 * kEps)) << x;
    EXPECT_LE(f, lead * (1.0 - 1.5 / (x * x) + 3.75 / (x * x * x * x)) * (1 + 4 * kEps)) << x;
  }
  EXPECT_GE(erfc_term(-40.0), 0.0);
  EXPECT_LT(erfc_term(-40.0), 1e-300);
  EXPECT_EQ(erfc_term(-INFINITY), 0.0);
}

// The continued fraction used below phi = -2 against the direct formula with gsl_sf_erfc, which
// there loses about log10(2 x^2) digits to cancellation: at x = 2.5, about 1.1 digits, so the two
// agree to ~1e-14 relative.
TEST(TheoryErfcTerm, TailBranchMatchesDirectFormula) {
  for (double x : {2.0000001, 2.5, 3.0}) {
    const double direct = std::exp(-x * x) - kSqrtPi * x * gsl_sf_erfc(x);
    EXPECT_NEAR(erfc_term(-x), direct, 1e-13 * direct) << x;
  }
}

TEST(TheoryErfcTerm, IsIncreasingAndPositive) {
  double prev = 0.0;
  for (double phi = -6.0; phi <= 6.0; phi += 0.25) {
    const double f = erfc_term(phi);
    EXPECT_GT(f, prev) << phi;  // F' = sqrt(pi) erfc(-phi) > 0
    prev = f;
  }
}

// ---- pieces and flux --------------------------------------------------------------------------

TEST(TheoryRichmanWang, BoundaryMomentAndNormalSpread) {
  const Mat3 b = sinusoidal_boundary_moment({0.2, 0.767, 0.0});
  EXPECT_DOUBLE_EQ(b[0][0], 0.02);
  EXPECT_DOUBLE_EQ(b[1][1], 0.5 * 0.767 * 0.767);
  EXPECT_EQ(b[2][2], 0.0);
  EXPECT_EQ(b[0][1], 0.0);
  const double T = 0.03;
  // T N.b.N with b = I + B/T: for N = y it is T (1 + B_yy/T)
  EXPECT_NEAR(normal_spread(T, b, {0, 1, 0}), T * (1.0 + b[1][1] / T), 4 * kEps);
  EXPECT_NEAR(normal_spread(T, b, {1, 0, 0}), T + 0.02, 4 * kEps);
  const double c = std::sqrt(0.5);
  EXPECT_NEAR(normal_spread(T, b, {c, c, 0}), T + 0.5 * (0.02 + b[1][1]), 4 * kEps);
  EXPECT_NEAR(normal_spread(0.0, b, {0, 1, 0}), b[1][1], 4 * kEps);  // defined at T = 0
  EXPECT_THROW(normal_spread(T, b, {0, 2, 0}), std::invalid_argument);
  EXPECT_THROW(normal_spread(-1.0, b, {0, 1, 0}), std::invalid_argument);
  EXPECT_THROW(normal_spread(0.0, b, {0, 0, 1}), std::invalid_argument);  // nothing fluctuates
}

TEST(TheoryRichmanWang, SlipParameter) {
  const Mat3 b = sinusoidal_boundary_moment({0, 0.5, 0});
  // (1-3-3): phi = v.N / sqrt(2 T N.b.N), N.b.N = 1 + 0.125/0.05
  const double phi = slip_parameter({0.3, 0.2, -0.1}, 0.05, b, {0, 1, 0});
  EXPECT_NEAR(phi, 0.2 / std::sqrt(2.0 * 0.05 * (1.0 + 0.125 / 0.05)), 4 * kEps);
}

TEST(TheoryRichmanWang, OpenFactor) {
  EXPECT_NEAR(open_factor(1.0, 2.0), 1.0 - 4.0 / 9.0, 2 * kEps);
  EXPECT_EQ(open_factor(2.0, 2.0), 0.0);
  EXPECT_EQ(open_factor(2.0, 1.5), 0.0);  // narrower than a sphere: no passage
  EXPECT_THROW(open_factor(0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(open_factor(1.0, -1.0), std::invalid_argument);
}

RichmanWangInput thesis_like_input() {
  RichmanWangInput in;
  in.temperature = 0.02;                                           // m^2/s^2
  in.boundary_moment = sinusoidal_boundary_moment({0, 0.767, 0});  // alpha = 1, Vn^2 = 3
  in.solid_fraction = 0.55;
  in.particle_density = 1200;
  const auto m = thesis_mesh_ratios(0.01, 0.0108, 0.01);
  in.r = m.r;
  in.delta = m.delta;
  return in;
}

// With no slip, phi = 0, F = 1, and the flux is (1-3-5) exactly.
TEST(TheoryRichmanWang, FluxReducesToPhiZeroForm) {
  const auto in = thesis_like_input();
  const auto f = richman_wang_flux(in);
  EXPECT_EQ(f.phi, 0.0);
  EXPECT_EQ(f.erfc_term, 1.0);
  const double spread = in.temperature + 0.5 * 0.767 * 0.767;
  const double open = open_factor(in.r, in.delta);
  const double rho = in.solid_fraction * in.particle_density;
  EXPECT_NEAR(f.Q, rho * std::sqrt(spread / (2 * kPi)) * open, 8 * kEps * f.Q);
  EXPECT_NEAR(f.q, f.q_phi0, 8 * kEps * f.q);
  // (1-3-5) by hand: q = nu (tau N.b.N)^(1/2)/(2 pi)^(1/2) [open], tau N.b.N = spread/(g sigma)
  const double q = in.solid_fraction * std::sqrt(spread / (9.81 * 0.01) / (2 * kPi)) * open;
  EXPECT_NEAR(f.q_phi0, q, 8 * kEps * q);
  EXPECT_NEAR(f.q, f.Q / (in.particle_density * std::sqrt(0.01 * 9.81)), 8 * kEps * f.q);
}

// With slip, Q / Q(phi = 0) = F(phi), and for large phi the flux is the convective one,
// rho * open * v.N (F -> 2 sqrt(pi) phi).
TEST(TheoryRichmanWang, FluxWithSlip) {
  auto in = thesis_like_input();
  in.slip_velocity = {0, 0.4, 0};
  const auto f = richman_wang_flux(in);
  EXPECT_GT(f.phi, 0.0);
  EXPECT_NEAR(f.q / f.q_phi0, erfc_term(f.phi), 8 * kEps * f.erfc_term);
  in.slip_velocity = {0, 50.0, 0};  // phi ~ 64
  const auto g = richman_wang_flux(in);
  const double convective = in.solid_fraction * in.particle_density * g.open_factor * 50.0;
  EXPECT_NEAR(g.Q, convective, 16 * kEps * convective);
  in.slip_velocity = {0, -50.0, 0};  // moving away from the floor
  EXPECT_LT(richman_wang_flux(in).Q, 1e-300);
}

TEST(TheoryRichmanWang, RejectsBadInput) {
  auto in = thesis_like_input();
  in.solid_fraction = 1.0;
  EXPECT_THROW(richman_wang_flux(in), std::invalid_argument);
  in = thesis_like_input();
  in.particle_density = 0;
  EXPECT_THROW(richman_wang_flux(in), std::invalid_argument);
  in = thesis_like_input();
  in.normal = {0, 0.9, 0};
  EXPECT_THROW(richman_wang_flux(in), std::invalid_argument);
  EXPECT_THROW(thesis_mesh_ratios(0.01, 0.015, 0.01), std::invalid_argument);  // d < 0
}

// ---- Table 3.7 --------------------------------------------------------------------------------

// Independent form: with d = sqrt(2) p - S2 and s = S2, (1+r)/(1+Delta) = (d + sigma)/(d + S2)
// = 1 - eps, eps = (S2 - sigma)/(sqrt(2) p), so the open factor is 2 eps - eps^2.
TEST(TheoryTable37, OpenFactorOfTheThesisMesh) {
  for (double s2 : {0.0104, 0.0108, 0.0112}) {
    const auto m = thesis_mesh_ratios(0.01, s2, 0.01);
    EXPECT_NEAR(m.d, std::sqrt(2.0) * 0.01 - s2, 1e-18);
    const double eps = (s2 - 0.01) / (std::sqrt(2.0) * 0.01);
    EXPECT_NEAR(open_factor(m.r, m.delta), 2 * eps - eps * eps, 1e-14);
  }
}

// t*/t = [1 - (1+r)^2/(1+Delta)^2] sqrt(g/sigma) (3-4-1, 3-4-2). The code, with g = 9.81, gives
// 1.7467, 3.4433, 5.0898 s^-1, i.e. 1.747, 3.443, 5.090 (DESIGN.md) to 3 decimals.
// The thesis prints 1.734, 3.442, 5.09. Its 3.442 and 5.09 are what g = 9.8 gives (3.4416,
// 5.0872), the g with which it also computed Table 3.1 (see vibration_test.cpp). Its 1.734 is not
// reproduced by g = 9.8 (1.7458), by g = 9.81, nor by rounding sqrt(2) to 1.414 (1.7470); it would
// need g = 9.67. It is an arithmetic or transcription slip in the thesis; the code keeps the
// formula.
TEST(TheoryTable37, TimeRatios) {
  const double s2[3] = {0.0104, 0.0108, 0.0112};
  const double design[3] = {1.747, 3.443, 5.090};  // 3 decimals: +-0.0005
  const double thesis[3] = {1.734, 3.442, 5.09};
  const double thesis_half_unit[3] = {0.0005, 0.0005, 0.005};
  for (int i = 0; i < 3; ++i) {
    const auto m = thesis_mesh_ratios(0.01, s2[i], 0.01);
    const double r981 = tstar_per_time(m.r, m.delta, 0.01, 9.81);
    const double r98 = tstar_per_time(m.r, m.delta, 0.01, 9.8);
    EXPECT_NEAR(r981, design[i], 0.0005) << s2[i];
    if (i == 0) {
      EXPECT_GT(std::abs(r98 - thesis[i]), 0.01);  // the thesis's slip, see above
      EXPECT_GT(std::abs(r981 - thesis[i]), 0.01);
    } else {
      EXPECT_NEAR(r98, thesis[i], thesis_half_unit[i]) << s2[i];
    }
    EXPECT_NEAR(tstar(20.0, m.r, m.delta, 0.01, 9.81), 20.0 * r981, 1e-13);
  }
}

// ---- hold-up ODE ------------------------------------------------------------------------------

// Constant q: m_t = m0 - q t. The Runge-Kutta steps integrate a constant rate exactly, so only
// summation round-off remains: (number of steps ~ 1e2) x eps x m0 ~ 1e-12.
TEST(TheoryHoldUp, ConstantRateMatchesClosedForm) {
  const double m0 = 20.0, q = 0.3;
  std::vector<double> times;
  for (int i = 0; i <= 60; ++i) times.push_back(i * 1.0);
  const auto m = integrate_hold_up(m0, times, [q](double, double) { return q; });
  ASSERT_EQ(m.size(), times.size());
  for (std::size_t i = 0; i < times.size(); ++i)
    EXPECT_NEAR(m[i], m0 - q * times[i], 1e-11) << times[i];
}

// q = k m_t: m_t = m0 exp(-k t). The driver bounds each step's local error by abs_tol +
// rel_tol |m| (1e-10 each); over the ~50 steps to t = 10/k the global error stays below
// 50 x 2e-10 relative to m0.
TEST(TheoryHoldUp, LinearRateMatchesExponential) {
  const double m0 = 10.0, k = 0.5;
  std::vector<double> times;
  for (int i = 0; i <= 20; ++i) times.push_back(i * 1.0);
  const auto m = integrate_hold_up(m0, times, [k](double mt, double) { return k * mt; });
  for (std::size_t i = 0; i < times.size(); ++i)
    EXPECT_NEAR(m[i], m0 * std::exp(-k * times[i]), 1e-8 * m0) << times[i];
}

// Time-dependent q (a measured temperature, say): q = c t gives m0 - c t^2/2.
TEST(TheoryHoldUp, TimeDependentRate) {
  const std::vector<double> times = {1.0, 2.0, 3.0, 4.5};
  const auto m = integrate_hold_up(5.0, times, [](double, double t) { return 0.2 * t; });
  for (std::size_t i = 0; i < times.size(); ++i)
    EXPECT_NEAR(m[i], 5.0 - 0.1 * (times[i] * times[i] - 1.0), 1e-10);
}

// An empty sieve stays empty: m0 = 1, q = 0.5 empties at t = 2.
TEST(TheoryHoldUp, StaysEmpty) {
  const auto m =
      integrate_hold_up(1.0, {0.0, 1.0, 1.9, 2.5, 4.0}, [](double, double) { return 0.5; });
  EXPECT_NEAR(m[1], 0.5, 1e-11);
  EXPECT_NEAR(m[2], 0.05, 1e-11);
  EXPECT_EQ(m[3], 0.0);
  EXPECT_EQ(m[4], 0.0);
}

TEST(TheoryHoldUp, ErrorsPropagate) {
  const std::vector<double> times = {0.0, 1.0};
  EXPECT_THROW(integrate_hold_up(
                   1.0, times,
                   [](double, double) -> double { throw std::logic_error("measured data ended"); }),
               std::logic_error);
  EXPECT_THROW(integrate_hold_up(1.0, times, [](double, double) { return NAN; }),
               std::runtime_error);
  EXPECT_THROW(integrate_hold_up(1.0, {0.0, 0.0}, [](double, double) { return 0.0; }),
               std::invalid_argument);
  EXPECT_THROW(integrate_hold_up(-1.0, times, [](double, double) { return 0.0; }),
               std::invalid_argument);
  EXPECT_THROW(integrate_hold_up(1.0, times, HoldUpRate{}), std::invalid_argument);
}

// ---- GSL status checking ----------------------------------------------------------------------

TEST(TheoryGslCheck, ThrowsNamingTheCallAndDoesNotAbort) {
  install_gsl_error_handler();
  gsl_sf_result r;
  const int status = gsl_sf_log_e(-1.0, &r);  // a domain error: GSL's default handler aborts
  EXPECT_NE(status, GSL_SUCCESS);
  try {
    check_gsl(status, "gsl_sf_log_e");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("gsl_sf_log_e failed"), std::string::npos) << what;
    EXPECT_NE(what.find("domain"), std::string::npos) << what;
  }
  EXPECT_NO_THROW(check_gsl(GSL_SUCCESS, "anything"));
}

}  // namespace
}  // namespace sievedem::theory
