// Tests of theory/rate_laws: thesis section 1.2.5, eqs (1-2-1), (1-2-8)..(1-2-11), and the fits.
#include "theory/rate_laws.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace sievedem::theory {
namespace {

// Synthetic curve y = f(t) + N(0, noise^2), fixed seed (libstdc++'s normal_distribution is
// deterministic for a given engine and seed).
template <class F>
Curve synthetic(F f, const std::vector<double>& t, double noise, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, noise);
  Curve c;
  c.source = "synthetic";
  for (double ti : t) {
    c.t.push_back(ti);
    c.y.push_back(f(ti) + (noise > 0 ? n(rng) : 0.0));
  }
  return c;
}

std::vector<double> grid(double t0, double dt, int n) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i) t.push_back(t0 + dt * i);
  return t;
}

// The reported residual variance s^2 = RSS/dof estimates noise^2; (dof s^2/noise^2) is chi-square
// with dof degrees of freedom, of relative standard deviation sqrt(2/dof). Allow 4 of those.
void expect_residual_variance(const FitResult& fit, double noise) {
  const double ratio = fit.rss / fit.dof / (noise * noise);
  const double band = 4.0 * std::sqrt(2.0 / fit.dof);
  EXPECT_NEAR(ratio, 1.0, band) << "RSS/dof = " << fit.rss / fit.dof;
}

void expect_within_3_se(const FitResult& fit, const std::string& name, double truth) {
  const auto& p = fit.parameter(name);
  EXPECT_GT(p.std_error, 0.0) << name;
  EXPECT_LE(std::abs(p.value - truth), 3.0 * p.std_error)
      << name << " = " << p.value << " +- " << p.std_error << ", truth " << truth;
}

// ---- the laws ---------------------------------------------------------------------------------

TEST(TheoryRateLaws, ClosedFormsSolveTheirRateEquations) {
  // Central difference, h = 1e-5: truncation ~ f''' h^2/6 < 1e-9, round-off ~ eps f/h < 1e-10.
  const double h = 1e-5;
  for (double t : {0.0, 0.7, 3.0}) {
    const double dk = (kaye(t + h, 20, 3, 0.4) - kaye(t - h, 20, 3, 0.4)) / (2 * h);
    EXPECT_NEAR(dk, kaye_rate(kaye(t, 20, 3, 0.4), 3, 0.4), 1e-8);  // (1-2-8), minus sign
    const std::vector<double> w0 = {12, 8}, k = {0.15, 1.2};
    const double ds = (standish(t + h, w0, k) - standish(t - h, w0, k)) / (2 * h);
    EXPECT_NEAR(ds, standish_rate(t, w0, k), 1e-8);  // (1-2-11)
  }
  EXPECT_EQ(kaye(0.0, 20, 3, 0.4), 20.0);
  EXPECT_EQ(whitby(0.0, 2.0, 0.9), 0.0);
  EXPECT_DOUBLE_EQ(whitby(4.0, 2.0, 0.5), 4.0);
  EXPECT_THROW(standish(1.0, {1.0}, {1.0, 2.0}), std::invalid_argument);
  EXPECT_EQ(parse_rate_law("kaye"), RateLaw::kaye);
  EXPECT_EQ(rate_law_name(RateLaw::standish), "standish");
  EXPECT_THROW(parse_rate_law("gaudin"), std::invalid_argument);
}

// ---- fits recover known parameters --------------------------------------------------------

TEST(TheoryRateLawFit, WhitbyRecoversParameters) {
  const double a = 2.5, b = 0.8, noise = 0.05;
  const auto c =
      synthetic([&](double t) { return whitby(t, a, b); }, grid(0.1, 0.1, 100), noise, 11);
  const auto fit = fit_whitby(c);
  ASSERT_EQ(fit.parameters.size(), 2u);
  EXPECT_EQ(fit.dof, 98);
  expect_within_3_se(fit, "a", a);
  expect_within_3_se(fit, "b", b);
  expect_residual_variance(fit, noise);
}

TEST(TheoryRateLawFit, KayeRecoversParameters) {
  const double w0 = 20, wr = 3, k = 0.4, noise = 0.1;
  const auto c =
      synthetic([&](double t) { return kaye(t, w0, wr, k); }, grid(0, 0.125, 120), noise, 22);
  const auto fit = fit_kaye(c);
  EXPECT_EQ(fit.dof, 117);
  expect_within_3_se(fit, "W0", w0);
  expect_within_3_se(fit, "Wr", wr);
  expect_within_3_se(fit, "K", k);
  expect_residual_variance(fit, noise);
}

TEST(TheoryRateLawFit, StandishRecoversTwoClasses) {
  const std::vector<double> w0 = {12, 8}, k = {0.15, 1.2};
  const double noise = 0.05;
  const auto c =
      synthetic([&](double t) { return standish(t, w0, k); }, grid(0, 0.1, 200), noise, 33);
  const auto fit = fit_standish(c, 2);
  ASSERT_EQ(fit.parameters.size(), 4u);
  EXPECT_EQ(fit.dof, 196);
  // ordered by increasing k
  expect_within_3_se(fit, "W1", w0[0]);
  expect_within_3_se(fit, "k1", k[0]);
  expect_within_3_se(fit, "W2", w0[1]);
  expect_within_3_se(fit, "k2", k[1]);
  expect_residual_variance(fit, noise);
}

// Standish with one class is Kaye with Wr = 0 (1-2-9).
TEST(TheoryRateLawFit, StandishOneClassIsKayeWithoutResidue) {
  const auto c =
      synthetic([](double t) { return 15.0 * std::exp(-0.3 * t); }, grid(0, 0.2, 80), 0.05, 44);
  const auto fit = fit_rate_law(c, RateLaw::standish, 1);
  expect_within_3_se(fit, "W1", 15.0);
  expect_within_3_se(fit, "k1", 0.3);
}

// Noise-free data: the fit converges to the generating parameters. The GSL step test stops at a
// relative step of 1e-12, and the problem is well conditioned, so 1e-8 is generous.
TEST(TheoryRateLawFit, NoiseFreeDataIsFittedExactly) {
  const auto c = synthetic([](double t) { return kaye(t, 20, 3, 0.4); }, grid(0, 0.25, 40), 0.0, 0);
  const auto fit = fit_kaye(c);
  EXPECT_NEAR(fit.parameter("W0").value, 20.0, 20.0 * 1e-8);
  EXPECT_NEAR(fit.parameter("Wr").value, 3.0, 3.0 * 1e-8);
  EXPECT_NEAR(fit.parameter("K").value, 0.4, 0.4 * 1e-8);
  EXPECT_LT(fit.rss, 1e-16);
}

// The standard errors mean what they say: over 200 independent noisy curves the spread of the
// fitted K matches the mean reported standard error. The sample standard deviation of 200 draws
// has a relative error of about 1/sqrt(2 * 200) = 5 %; allow 4 of those.
TEST(TheoryRateLawFit, KayeStandardErrorsMatchRepeatedFits) {
  const double k = 0.4, noise = 0.2;
  const int reps = 200;
  double sum = 0, sum2 = 0, se_sum = 0;
  for (int r = 0; r < reps; ++r) {
    const auto c =
        synthetic([&](double t) { return kaye(t, 20, 3, k); }, grid(0, 0.25, 60), noise, 1000u + r);
    const auto fit = fit_kaye(c);
    const auto& p = fit.parameter("K");
    sum += p.value;
    sum2 += p.value * p.value;
    se_sum += p.std_error;
  }
  const double mean = sum / reps;
  const double sd = std::sqrt((sum2 - reps * mean * mean) / (reps - 1));
  const double se = se_sum / reps;
  EXPECT_NEAR(sd / se, 1.0, 0.2) << "sd " << sd << ", mean reported se " << se;
  EXPECT_NEAR(mean, k, 4.0 * sd / std::sqrt(reps));
}

TEST(TheoryRateLawFit, WhitbySkipsTimeZeroAndRejectsNegativeTime) {
  auto c = synthetic([](double t) { return whitby(t, 2.0, 1.0); }, grid(0, 0.5, 21), 0.01, 5);
  c.y[0] = 0.0;
  const auto fit = fit_whitby(c);
  EXPECT_EQ(fit.points, 20u);
  c.t[0] = -0.5;
  EXPECT_THROW(fit_whitby(c), std::invalid_argument);
}

TEST(TheoryRateLawFit, RejectsTooFewPointsAndBadOptions) {
  Curve c;
  c.t = {0, 1, 2};
  c.y = {5, 3, 2};
  EXPECT_THROW(fit_kaye(c), std::invalid_argument);  // 3 points, 3 parameters
  c.t.push_back(3);
  c.y.push_back(1.5);
  FitOptions o;
  o.initial = {1.0};
  EXPECT_THROW(fit_kaye(c, o), std::invalid_argument);
  EXPECT_THROW(fit_standish(c, 0), std::invalid_argument);
}

// A short run's hold-up (thesis-sieve.toml for 0.05 s: flat, then the first spheres pass) does not
// pin Kaye's three parameters down: GSL runs out of iterations. The error says so and what to try,
// not only GSL's "exceeded max number of iterations".
TEST(TheoryRateLawFit, NonConvergenceSaysWhatToChange) {
  Curve c;
  c.source = "series.csv";
  c.t = {0, 0.01, 0.02, 0.03, 0.04, 0.05};
  c.y = {19.995, 19.995, 19.995, 19.995, 19.962, 19.602};
  try {
    fit_kaye(c);
    FAIL() << "the fit converged";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("kaye fit did not converge in 500 iterations"), std::string::npos) << what;
    EXPECT_NE(what.find("run longer"), std::string::npos) << what;
    EXPECT_NE(what.find("fit another law"), std::string::npos) << what;
  }
}

// ---- CSV reader -------------------------------------------------------------------------------

Curve parse(const std::string& text, const std::string& x = "time", const std::string& y = "m_t") {
  std::istringstream in(text);
  return parse_curve_csv(in, "curve.csv", x, y);
}

std::string error_of(const std::string& text, const std::string& x = "time",
                     const std::string& y = "m_t") {
  try {
    parse(text, x, y);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(TheoryCurveCsv, ReadsNamedColumns) {
  const auto c = parse(
      "# hold-up from run 7\r\n"
      "\"time\", mass, m_t\r\n"
      "0, 1.5, 20\r\n"
      "\r\n"
      "0.5, 1.4, 19.25\r\n"
      "# a comment\n"
      "1.0e0,1.3,18.5\n");
  EXPECT_EQ(c.t, (std::vector<double>{0, 0.5, 1.0}));
  EXPECT_EQ(c.y, (std::vector<double>{20, 19.25, 18.5}));
  const auto m = parse("t,mass\n0,1\n1,2\n", "t", "mass");
  EXPECT_EQ(m.y, (std::vector<double>{1, 2}));
}

TEST(TheoryCurveCsv, ErrorsNameFileAndLine) {
  EXPECT_EQ(error_of("time,m_t\n0,1\n1,abc\n"), "curve.csv:3: column 'm_t': 'abc' is not a number");
  EXPECT_EQ(error_of("time,m_t\n0,1\n1\n"),
            "curve.csv:3: expected 2 fields as in the header, got 1");
  EXPECT_EQ(error_of("time,mass\n0,1\n"),
            "curve.csv:1: no column 'm_t' in the header (columns: 'time', 'mass')");
  EXPECT_EQ(error_of("time,m_t\n1,1\n0.5,2\n"),
            "curve.csv:3: column 'time' decreases (0.5 after 1)");
  EXPECT_EQ(error_of("time,m_t\n0,inf\n"),
            "curve.csv:2: column 'm_t': 'inf' is not a finite number");
  EXPECT_EQ(error_of("time,m_t\n"), "curve.csv:1: no data rows after the header");
  EXPECT_EQ(error_of(""), "curve.csv:0: no header line (expected column names)");
  EXPECT_EQ(error_of("time,m_t\n0,\n"), "curve.csv:2: column 'm_t': '' is not a number");
}

TEST(TheoryCurveCsv, ReadsFileAndReportsMissingFile) {
  // a name of its own, so concurrent test runs do not share the file
  const std::string path = ::testing::TempDir() + "sievedem_rate_laws_curve_" +
                           std::to_string(std::random_device{}()) + ".csv";
  {
    std::ofstream out(path);
    out << "time,m_t\n0,10\n1,8\n2,6.5\n";
  }
  const auto c = read_curve_csv(path, "time", "m_t");
  EXPECT_EQ(c.source, path);
  EXPECT_EQ(c.y.size(), 3u);
  std::remove(path.c_str());
  try {
    read_curve_csv(path, "time", "m_t");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), path + ": cannot open curve file");
  }
}

}  // namespace
}  // namespace sievedem::theory
