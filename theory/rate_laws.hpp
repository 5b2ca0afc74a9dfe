// Empirical sieving-rate laws and their least-squares fits to a measured curve.
//
// Source: Yung (1996) thesis, section 1.2.5, eqs (1-2-1), (1-2-8)..(1-2-11), after Whitby (1959,
// thesis ref. [8]), Kaye (1962, ref. [6]) and Standish (1985, ref. [17]).
//
// Symbols. The laws are fitted to whatever curve the user has, so parameter units follow the
// curve's: [t] is the unit of the time column (s for a simulation's series), [y] that of the value
// column (percent passing, kg, or the dimensionless hold-up m_t).
//   Whitby    P(t) = a t^b  (1-2-1), region 1 of sieving      a [y]/[t]^b, b [-]
//   Kaye      dW/dt = -K (W - Wr)  (1-2-8), region 2            W0 = W(0), Wr [y]; K [1/t]
//             closed form W(t) = Wr + (W0 - Wr) exp(-K t)
//   Standish  dW_i/dt = -k_i W_i, W = sum_i W_i  (1-2-10), (1-2-11), near-mesh classes i = 1..n
//             closed form W(t) = sum_i W_i0 exp(-k_i t)           W_i0 [y]; k_i [1/t]
// Fits: GSL nonlinear least squares (gsl_multifit_nlinear, trust region, Levenberg-Marquardt
// steps) with analytic Jacobians. Standard errors are sqrt(diag(C) * RSS/dof), C = (J^T J)^-1 at
// the solution: the covariance scaled by the residual variance, i.e. unweighted data of unknown
// noise.
#pragma once

#include <cstddef>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

namespace sievedem::theory {

// ---- The laws ---------------------------------------------------------------------------------
double whitby(double t, double a, double b);            // a t^b; t >= 0
double kaye(double t, double w0, double wr, double k);  // Wr + (W0 - Wr) exp(-K t)
double kaye_rate(double w, double wr, double k);        // dW/dt = -K (W - Wr)
double standish(double t, const std::vector<double>& w0, const std::vector<double>& k);
double standish_rate(double t, const std::vector<double>& w0, const std::vector<double>& k);

enum class RateLaw { whitby, kaye, standish };
// "whitby" | "kaye" | "standish"; throws std::invalid_argument otherwise.
RateLaw parse_rate_law(std::string_view name);
std::string_view rate_law_name(RateLaw law);

// ---- Curves -----------------------------------------------------------------------------------
struct Curve {
  std::vector<double> t;  // time column [t]
  std::vector<double> y;  // value column [y]
  std::string x_name = "time";
  std::string y_name = "m_t";
  std::string source;  // file name, for messages
};

// CSV with a header line naming the columns; the two named columns are read, the others ignored.
// Blank lines and lines starting with '#' are skipped; fields are trimmed of blanks and quotes.
// Times must not decrease. Throws std::invalid_argument "<file>:<line>: <what>" on bad input (the
// command's exit 2). The default columns are those of a run's series.csv.
Curve read_curve_csv(const std::string& path, const std::string& x_column = "time [s]",
                     const std::string& y_column = "mass_holdup_remaining [1]");
Curve parse_curve_csv(std::istream& in, const std::string& source, const std::string& x_column,
                      const std::string& y_column);

// ---- Fits -------------------------------------------------------------------------------------
struct FitParameter {
  std::string name;  // "a", "b", "W0", "Wr", "K", "W1", "k1", ...
  std::string unit;  // in terms of the curve's units, e.g. "[y]", "1/[t]"
  double value = 0;
  double std_error = 0;
};

struct FitResult {
  RateLaw law = RateLaw::whitby;
  std::vector<FitParameter> parameters;
  double rss = 0;           // residual sum of squares [y]^2
  int dof = 0;              // points used - parameters
  double residual_std = 0;  // sqrt(rss/dof) [y]
  std::size_t points = 0;   // points used in the fit
  std::size_t iterations = 0;
  std::string convergence;  // "small step" or "small gradient"
  // Throws std::out_of_range for an unknown name.
  const FitParameter& parameter(std::string_view name) const;
};

struct FitOptions {
  std::vector<double> initial;  // starting values in the result's parameter order; empty: guessed
  std::size_t max_iterations = 500;
  double xtol = 1e-12;  // GSL step test
  double gtol = 1e-12;  // GSL gradient test
  double ftol = 0.0;    // GSL cost-change test
};

// Whitby uses only points with t > 0 (at t = 0 the law is 0 whatever a and b > 0) and rejects t <
// 0.
FitResult fit_whitby(const Curve& curve, const FitOptions& options = {});
FitResult fit_kaye(const Curve& curve, const FitOptions& options = {});
// Parameters W1, k1, ..., Wn, kn, returned in order of increasing k.
FitResult fit_standish(const Curve& curve, int size_classes, const FitOptions& options = {});
FitResult fit_rate_law(const Curve& curve, RateLaw law, int size_classes = 1,
                       const FitOptions& options = {});

}  // namespace sievedem::theory
