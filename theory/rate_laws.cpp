// Sieving-rate laws of thesis section 1.2.5 and their fits. Symbols and units: rate_laws.hpp.
#include "theory/rate_laws.hpp"

#include <fmt/format.h>
#include <gsl/gsl_blas.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_matrix.h>
#include <gsl/gsl_multifit_nlinear.h>
#include <gsl/gsl_vector.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <functional>
#include <istream>
#include <memory>
#include <numeric>
#include <stdexcept>

#include "theory/richman_wang.hpp"  // check_gsl, install_gsl_error_handler

namespace sievedem::theory {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

void require_same_size(const std::vector<double>& w0, const std::vector<double>& k) {
  require(
      !w0.empty() && w0.size() == k.size(),
      fmt::format("Standish law needs as many W_i0 as k_i (got {} and {})", w0.size(), k.size()));
}

}  // namespace

double whitby(double t, double a, double b) {
  require(t >= 0, fmt::format("Whitby law: time must be >= 0, got {}", t));
  return a * std::pow(t, b);  // (1-2-1) percentage passing = a t^b
}

double kaye(double t, double w0, double wr, double k) {
  // Solution of (1-2-8) with W(0) = W0. The thesis prints (1-2-8) as dW/dt = +K (W - Wr); the
  // weight on the sieve falls towards Wr, so the sign must be minus (as in its own (1-2-9)).
  return wr + (w0 - wr) * std::exp(-k * t);
}

double kaye_rate(double w, double wr, double k) { return -k * (w - wr); }  // (1-2-8), sign fixed

double standish(double t, const std::vector<double>& w0, const std::vector<double>& k) {
  require_same_size(w0, k);
  // Solutions of (1-2-10), summed as in (1-2-11). The thesis prints (1-2-10) and (1-2-11) without
  // the minus sign of (1-2-9), from which they are derived: dW_i/dt = -k_i W_i.
  double w = 0;
  for (std::size_t i = 0; i < w0.size(); ++i) w += w0[i] * std::exp(-k[i] * t);
  return w;
}

double standish_rate(double t, const std::vector<double>& w0, const std::vector<double>& k) {
  require_same_size(w0, k);
  double rate = 0;  // (1-2-11): dW/dt = -sum k_i W_i(t)
  for (std::size_t i = 0; i < w0.size(); ++i) rate -= k[i] * w0[i] * std::exp(-k[i] * t);
  return rate;
}

RateLaw parse_rate_law(std::string_view name) {
  if (name == "whitby") return RateLaw::whitby;
  if (name == "kaye") return RateLaw::kaye;
  if (name == "standish") return RateLaw::standish;
  throw std::invalid_argument(
      fmt::format("unknown rate law '{}' (expected whitby, kaye or standish)", name));
}

std::string_view rate_law_name(RateLaw law) {
  switch (law) {
    case RateLaw::whitby:
      return "whitby";
    case RateLaw::kaye:
      return "kaye";
    case RateLaw::standish:
      return "standish";
  }
  return "?";
}

const FitParameter& FitResult::parameter(std::string_view name) const {
  for (const auto& p : parameters)
    if (p.name == name) return p;
  throw std::out_of_range(fmt::format("fit has no parameter '{}'", name));
}

// ---- CSV --------------------------------------------------------------------------------------
namespace {

std::string trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  auto blank = [](char c) { return std::isspace(static_cast<unsigned char>(c)) || c == '"'; };
  while (b < e && blank(s[b])) ++b;
  while (e > b && blank(s[e - 1])) --e;
  return std::string(s.substr(b, e - b));
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    out.push_back(trim(std::string_view(line).substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

bool skippable(const std::string& line) {
  const std::string s = trim(line);
  return s.empty() || s[0] == '#';
}

}  // namespace

Curve read_curve_csv(const std::string& path, const std::string& x_column,
                     const std::string& y_column) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(fmt::format("{}: cannot open curve file", path));
  return parse_curve_csv(in, path, x_column, y_column);
}

Curve parse_curve_csv(std::istream& in, const std::string& source, const std::string& x_column,
                      const std::string& y_column) {
  auto fail = [&](std::size_t line, const std::string& what) {
    return std::invalid_argument(fmt::format("{}:{}: {}", source, line, what));
  };
  std::string line;
  std::size_t line_no = 0;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++line_no;
    if (skippable(line)) continue;
    header = split_csv(line);
    break;
  }
  if (header.empty()) throw fail(line_no, "no header line (expected column names)");

  auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) {
      std::string names;
      for (const auto& h : header) names += (names.empty() ? "'" : ", '") + h + "'";
      throw fail(line_no, fmt::format("no column '{}' in the header (columns: {})", name, names));
    }
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t ix = column(x_column);
  const std::size_t iy = column(y_column);

  Curve curve;
  curve.x_name = x_column;
  curve.y_name = y_column;
  curve.source = source;
  auto number = [&](const std::string& field, const std::string& name) {
    const char* begin = field.c_str();
    char* end = nullptr;
    const double v = std::strtod(begin, &end);
    if (field.empty() || end != begin + field.size())
      throw fail(line_no, fmt::format("column '{}': '{}' is not a number", name, field));
    if (!std::isfinite(v))
      throw fail(line_no, fmt::format("column '{}': '{}' is not a finite number", name, field));
    return v;
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (skippable(line)) continue;
    const auto fields = split_csv(line);
    if (fields.size() != header.size())
      throw fail(line_no, fmt::format("expected {} fields as in the header, got {}", header.size(),
                                      fields.size()));
    const double t = number(fields[ix], x_column);
    const double y = number(fields[iy], y_column);
    if (!curve.t.empty() && t < curve.t.back())
      throw fail(line_no,
                 fmt::format("column '{}' decreases ({} after {})", x_column, t, curve.t.back()));
    curve.t.push_back(t);
    curve.y.push_back(y);
  }
  if (curve.t.empty()) throw fail(line_no, "no data rows after the header");
  return curve;
}

// ---- Fit engine -------------------------------------------------------------------------------
namespace {

// value and gradient (size p) of a model at time t for parameters x
using ModelFn = std::function<double(const double* x, double t, double* grad)>;

struct FitContext {
  const ModelFn* model = nullptr;
  const std::vector<double>* t = nullptr;
  const std::vector<double>* y = nullptr;
  std::size_t p = 0;
  std::exception_ptr error;
};

// A trial point where the model overflows gets a huge finite residual, so the trust-region step is
// rejected (and the radius shrunk) instead of the whole fit failing.
constexpr double kHugeResidual = 1e100;

int fit_f(const gsl_vector* x, void* params, gsl_vector* f) {
  auto* c = static_cast<FitContext*>(params);
  try {
    for (std::size_t i = 0; i < c->t->size(); ++i) {
      const double r = (*c->model)(x->data, (*c->t)[i], nullptr) - (*c->y)[i];
      gsl_vector_set(f, i, std::isfinite(r) ? r : kHugeResidual);
    }
    return GSL_SUCCESS;
  } catch (...) {
    c->error = std::current_exception();
    return GSL_EBADFUNC;
  }
}

int fit_df(const gsl_vector* x, void* params, gsl_matrix* jac) {
  auto* c = static_cast<FitContext*>(params);
  try {
    std::vector<double> grad(c->p);
    for (std::size_t i = 0; i < c->t->size(); ++i) {
      (*c->model)(x->data, (*c->t)[i], grad.data());
      for (std::size_t j = 0; j < c->p; ++j)
        gsl_matrix_set(jac, i, j, std::isfinite(grad[j]) ? grad[j] : 0.0);
    }
    return GSL_SUCCESS;
  } catch (...) {
    c->error = std::current_exception();
    return GSL_EBADFUNC;
  }
}

struct WorkspaceFree {
  void operator()(gsl_multifit_nlinear_workspace* w) const { gsl_multifit_nlinear_free(w); }
};
struct MatrixFree {
  void operator()(gsl_matrix* m) const { gsl_matrix_free(m); }
};

struct ParamSpec {
  std::string name;
  std::string unit;
};

FitResult run_fit(RateLaw law, const std::vector<ParamSpec>& specs, const ModelFn& model,
                  const std::vector<double>& t, const std::vector<double>& y,
                  std::vector<double> x0, const FitOptions& options) {
  const std::size_t n = t.size();
  const std::size_t p = specs.size();
  if (!options.initial.empty()) {
    require(options.initial.size() == p,
            fmt::format("{} fit: {} initial values given, {} parameters", rate_law_name(law),
                        options.initial.size(), p));
    x0 = options.initial;
  }
  require(n > p, fmt::format("{} fit: {} points for {} parameters; need more points than "
                             "parameters for standard errors",
                             rate_law_name(law), n, p));
  for (double v : x0)
    require(std::isfinite(v),
            fmt::format("{} fit: initial value {} is not finite", rate_law_name(law), v));

  install_gsl_error_handler();
  FitContext ctx{&model, &t, &y, p, nullptr};
  gsl_multifit_nlinear_fdf fdf{};
  fdf.f = &fit_f;
  fdf.df = &fit_df;
  fdf.fvv = nullptr;
  fdf.n = n;
  fdf.p = p;
  fdf.params = &ctx;

  gsl_multifit_nlinear_parameters params = gsl_multifit_nlinear_default_parameters();
  std::unique_ptr<gsl_multifit_nlinear_workspace, WorkspaceFree> w(
      gsl_multifit_nlinear_alloc(gsl_multifit_nlinear_trust, &params, n, p));
  if (!w) check_gsl(GSL_ENOMEM, "gsl_multifit_nlinear_alloc");

  gsl_vector_view xv = gsl_vector_view_array(x0.data(), p);
  const int init_status = gsl_multifit_nlinear_init(&xv.vector, &fdf, w.get());
  if (ctx.error) std::rethrow_exception(ctx.error);
  check_gsl(init_status, "gsl_multifit_nlinear_init");

  int info = 0;
  const int status = gsl_multifit_nlinear_driver(options.max_iterations, options.xtol, options.gtol,
                                                 options.ftol, nullptr, nullptr, &info, w.get());
  if (ctx.error) std::rethrow_exception(ctx.error);
  if (status == GSL_EMAXITER)  // the data do not pin the law down: say so, and what to try
    throw std::runtime_error(fmt::format(
        "{} fit did not converge in {} iterations: the {} points do not determine its {} "
        "parameters (a curve that hardly falls, from a short run, often does not: run longer, "
        "until the hold-up falls, or fit another law)",
        rate_law_name(law), options.max_iterations, n, p));
  check_gsl(status, "gsl_multifit_nlinear_driver");

  std::unique_ptr<gsl_matrix, MatrixFree> covar(gsl_matrix_alloc(p, p));
  if (!covar) check_gsl(GSL_ENOMEM, "gsl_matrix_alloc");
  // C = (J^T J)^-1 at the solution; epsrel = 0 keeps every column of J (GSL's own example).
  check_gsl(gsl_multifit_nlinear_covar(gsl_multifit_nlinear_jac(w.get()), 0.0, covar.get()),
            "gsl_multifit_nlinear_covar");

  const gsl_vector* residual = gsl_multifit_nlinear_residual(w.get());
  double rss = 0;
  check_gsl(gsl_blas_ddot(residual, residual, &rss), "gsl_blas_ddot");
  const gsl_vector* x = gsl_multifit_nlinear_position(w.get());

  FitResult out;
  out.law = law;
  out.points = n;
  out.dof = static_cast<int>(n - p);
  out.rss = rss;
  out.residual_std = std::sqrt(rss / out.dof);
  out.iterations = gsl_multifit_nlinear_niter(w.get());
  out.convergence = info == 1   ? "small step"
                    : info == 2 ? "small gradient"
                                : fmt::format("info {}", info);
  const double s2 = rss / out.dof;  // residual variance scales the covariance
  for (std::size_t j = 0; j < p; ++j) {
    const double c = gsl_matrix_get(covar.get(), j, j);
    FitParameter fp{specs[j].name, specs[j].unit, gsl_vector_get(x, j),
                    std::sqrt(std::max(0.0, c) * s2)};
    if (!std::isfinite(fp.value) || !std::isfinite(fp.std_error))
      throw std::runtime_error(fmt::format("{} fit: parameter {} = {} +- {} is not finite",
                                           rate_law_name(law), fp.name, fp.value, fp.std_error));
    out.parameters.push_back(fp);
  }
  return out;
}

void require_curve(const Curve& curve) {
  require(curve.t.size() == curve.y.size(),
          fmt::format("curve {}: {} times but {} values", curve.source, curve.t.size(),
                      curve.y.size()));
  for (std::size_t i = 0; i < curve.t.size(); ++i)
    require(std::isfinite(curve.t[i]) && std::isfinite(curve.y[i]),
            fmt::format("curve {}: point {} is not finite", curve.source, i));
}

// First time after t.front() at which y has fallen (1 - 1/e) of the way from y0 to the floor, as a
// rate guess 1/(t_e - t0); the whole span if it never does.
double decay_rate_guess(const std::vector<double>& t, const std::vector<double>& y, double floor) {
  const double target = floor + (y.front() - floor) / std::exp(1.0);
  for (std::size_t i = 1; i < t.size(); ++i)
    if ((y.front() >= floor) ? (y[i] <= target) : (y[i] >= target))
      if (t[i] > t.front()) return 1.0 / (t[i] - t.front());
  const double span = t.back() - t.front();
  return span > 0 ? 1.0 / span : 1.0;
}

}  // namespace

FitResult fit_whitby(const Curve& curve, const FitOptions& options) {
  require_curve(curve);
  std::vector<double> t, y;
  for (std::size_t i = 0; i < curve.t.size(); ++i) {
    require(curve.t[i] >= 0,
            fmt::format("Whitby fit: time {} < 0 in {}", curve.t[i], curve.source));
    if (curve.t[i] > 0) {  // t = 0 carries no information about a, b
      t.push_back(curve.t[i]);
      y.push_back(curve.y[i]);
    }
  }
  // Guess from the straight line ln y = ln a + b ln t through the points with y > 0.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  double m = 0;  // number of points in the regression
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (y[i] <= 0) continue;
    const double lx = std::log(t[i]), ly = std::log(y[i]);
    sx += lx, sy += ly, sxx += lx * lx, sxy += lx * ly, m += 1;
  }
  double a0 = 1, b0 = 1;
  const double den = m * sxx - sx * sx;
  if (m >= 2 && den > 0) {
    b0 = (m * sxy - sx * sy) / den;
    a0 = std::exp((sy - b0 * sx) / m);
  }
  const ModelFn model = [](const double* x, double tt, double* grad) {
    const double tb = std::pow(tt, x[1]);
    if (grad) {
      grad[0] = tb;                        // d/da
      grad[1] = x[0] * tb * std::log(tt);  // d/db
    }
    return x[0] * tb;  // (1-2-1)
  };
  return run_fit(RateLaw::whitby, {{"a", "[y]/[t]^b"}, {"b", "1"}}, model, t, y, {a0, b0}, options);
}

FitResult fit_kaye(const Curve& curve, const FitOptions& options) {
  require_curve(curve);
  require(!curve.t.empty(), "Kaye fit: empty curve");
  const double wr0 = curve.y.back();
  const double k0 = decay_rate_guess(curve.t, curve.y, wr0);
  // W(t0) = y0 gives W0 = Wr + (y0 - Wr) exp(K t0).
  const double w00 = wr0 + (curve.y.front() - wr0) * std::exp(k0 * curve.t.front());
  const ModelFn model = [](const double* x, double tt, double* grad) {
    const double e = std::exp(-x[2] * tt);
    if (grad) {
      grad[0] = e;                        // d/dW0
      grad[1] = 1.0 - e;                  // d/dWr
      grad[2] = -(x[0] - x[1]) * tt * e;  // d/dK
    }
    return x[1] + (x[0] - x[1]) * e;  // closed form of (1-2-8)
  };
  return run_fit(RateLaw::kaye, {{"W0", "[y]"}, {"Wr", "[y]"}, {"K", "1/[t]"}}, model, curve.t,
                 curve.y, {w00, wr0, k0}, options);
}

FitResult fit_standish(const Curve& curve, int size_classes, const FitOptions& options) {
  require_curve(curve);
  require(!curve.t.empty(), "Standish fit: empty curve");
  require(size_classes >= 1 && size_classes <= 10,
          fmt::format("Standish fit: size classes must be 1..10, got {}", size_classes));
  const std::size_t n = static_cast<std::size_t>(size_classes);
  const double classes = size_classes;
  // Guess: rates spread by factors of 4 about the curve's 1/e decay rate, equal shares of y0.
  const double k_mid = decay_rate_guess(curve.t, curve.y, 0.0);
  std::vector<double> x0;
  std::vector<ParamSpec> specs;
  for (std::size_t i = 0; i < n; ++i) {
    const double k = k_mid * std::pow(4.0, static_cast<double>(i) - 0.5 * (classes - 1.0));
    x0.push_back(curve.y.front() / classes * std::exp(k * curve.t.front()));
    x0.push_back(k);
    specs.push_back({fmt::format("W{}", i + 1), "[y]"});
    specs.push_back({fmt::format("k{}", i + 1), "1/[t]"});
  }
  const ModelFn model = [n](const double* x, double tt, double* grad) {
    double w = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double e = std::exp(-x[2 * i + 1] * tt);
      if (grad) {
        grad[2 * i] = e;                       // d/dW_i0
        grad[2 * i + 1] = -x[2 * i] * tt * e;  // d/dk_i
      }
      w += x[2 * i] * e;  // (1-2-10) solved, summed as (1-2-11)
    }
    return w;
  };
  FitResult fit = run_fit(RateLaw::standish, specs, model, curve.t, curve.y, x0, options);
  // The classes are interchangeable; order them by rate so results are comparable.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return fit.parameters[2 * a + 1].value < fit.parameters[2 * b + 1].value;
  });
  std::vector<FitParameter> sorted;
  for (std::size_t i = 0; i < n; ++i) {
    FitParameter w = fit.parameters[2 * order[i]];
    FitParameter k = fit.parameters[2 * order[i] + 1];
    w.name = fmt::format("W{}", i + 1);
    k.name = fmt::format("k{}", i + 1);
    sorted.push_back(w);
    sorted.push_back(k);
  }
  fit.parameters = sorted;
  return fit;
}

FitResult fit_rate_law(const Curve& curve, RateLaw law, int size_classes,
                       const FitOptions& options) {
  switch (law) {
    case RateLaw::whitby:
      return fit_whitby(curve, options);
    case RateLaw::kaye:
      return fit_kaye(curve, options);
    case RateLaw::standish:
      return fit_standish(curve, size_classes, options);
  }
  throw std::invalid_argument("unknown rate law");
}

}  // namespace sievedem::theory
