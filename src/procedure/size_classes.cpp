#include "procedure/size_classes.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "core/atomic_file.hpp"
#include "io/run_file.hpp"
#include "theory/rate_laws.hpp"

namespace sievedem {

double partition_size(const std::vector<double>& d, const std::vector<double>& t, double level) {
  for (std::size_t j = 0; j + 1 < d.size() && j + 1 < t.size(); ++j)
    if (t[j] >= level && t[j + 1] < level) return d[j] + (d[j + 1] - d[j]) * (t[j] - level) / (t[j] - t[j + 1]);
  return std::numeric_limits<double>::quiet_NaN();
}

CutSize cut_size(const std::vector<double>& d, const std::vector<double>& t) {
  CutSize c;
  c.d25 = partition_size(d, t, 0.75);
  c.d50 = partition_size(d, t, 0.5);
  c.d75 = partition_size(d, t, 0.25);
  c.imperfection = (c.d75 - c.d25) / (2 * c.d50);  // NaN where one is
  return c;
}

std::vector<ClassResult> class_results(const SieveMonitor& mon) {
  const std::size_t n = mon.classes(), w = 2 * n, rows = mon.rows().size();
  std::vector<ClassResult> out(n);
  const auto& e = mon.class_edges();
  const auto& v = mon.class_rows();
  for (std::size_t k = 0; k < n; ++k) {
    ClassResult& r = out[k];
    r.d_min = e[k], r.d_max = e[k + 1];
    r.d_mean = mon.class_diameter0()[k], r.count = mon.class_count0()[k], r.mass = mon.class_mass0()[k];
    r.passed_mass = v[(rows - 1) * w + n + k];
    for (std::size_t j = 0; j < rows; ++j) r.passed_mass_at.push_back(v[j * w + n + k]);
    r.passed_fraction = r.mass > 0 ? r.passed_mass / r.mass : std::numeric_limits<double>::quiet_NaN();
    // A class that was there and passed nothing: W(t) = W0 at every row, fitted exactly by k = 0
    // with zero residuals (standard error 0), not a missing fit. NaN stays for an empty class.
    if (r.mass > 0 && rows >= 2 && !(r.passed_mass > 0)) {
      bool none = true;
      for (double m : r.passed_mass_at) none = none && m == 0;
      if (none) r.rate = 0, r.rate_error = 0;
    }
    if (rows < 4 || !(r.passed_mass > 0)) continue;
    theory::Curve c;
    for (std::size_t j = 0; j < rows; ++j) c.t.push_back(mon.rows()[j].time), c.y.push_back(r.mass - v[j * w + n + k]);
    c.source = fmt::format("size class {}", k + 1);
    try {
      // W(t) = W0 exp(−k t) (theory::fit_standish with one class: Standish's law per size class,
      // 1-2-10). Kaye's residue Wr is not determined on a class still draining linearly.
      const theory::FitResult f = theory::fit_standish(c, 1);
      r.rate = f.parameter("k1").value, r.rate_error = f.parameter("k1").std_error;
    } catch (const std::exception&) {
      // no fit (singular Jacobian, no convergence): NaN, written as such
    }
  }
  return out;
}

CutSize write_size_class_outputs(const std::string& dir, SieveMonitor& mon, double aperture,
                                 const std::vector<double>& times) {
  const std::vector<ClassResult> r = class_results(mon);
  const auto& rows = mon.rows();
  // The output rows nearest to the asked times (the last row when none is asked).
  std::vector<std::size_t> at;
  for (double tc : times) {
    std::size_t best = 0;
    for (std::size_t j = 1; j < rows.size(); ++j)
      if (std::abs(rows[j].time - tc) < std::abs(rows[best].time - tc)) best = j;
    at.push_back(best);
  }
  if (at.empty()) at.push_back(rows.size() - 1);
  auto num = [](double x) { return std::isfinite(x) ? fmt::format("{}", x) : std::string("nan"); };
  std::string classes = "class [1],d_min [m],d_max [m],d_mean [m],count [1],mass [kg]\n";
  std::string partition =
      "time [s],class [1],d_mean [m],d_over_S2 [1],passed_mass [kg],passed_fraction [1],rate_constant [1/s],"
      "rate_constant_std_error [1/s]\n";
  std::vector<std::vector<double>> ct(6), pt(8);
  std::vector<double> d, t;
  for (std::size_t k = 0; k < r.size(); ++k) {
    const ClassResult& c = r[k];
    classes += fmt::format("{},{},{},{},{},{}\n", k + 1, c.d_min, c.d_max, num(c.d_mean), c.count, c.mass);
    const double cv[6] = {double(k + 1), c.d_min, c.d_max, c.d_mean, c.count, c.mass};
    for (int i = 0; i < 6; ++i) ct[i].push_back(cv[i]);
    if (c.count > 0) d.push_back(c.d_mean), t.push_back(c.passed_fraction);  // an empty class has no point
  }
  for (std::size_t j : at)
    for (std::size_t k = 0; k < r.size(); ++k) {
      const ClassResult& c = r[k];
      const double passed = c.passed_mass_at[j], fraction = c.mass > 0 ? passed / c.mass : std::nan("");
      partition += fmt::format("{},{},{},{},{},{},{},{}\n", rows[j].time, k + 1, num(c.d_mean), num(c.d_mean / aperture),
                               passed, num(fraction), num(c.rate), num(c.rate_error));
      const double pv[8] = {rows[j].time, double(k + 1), c.d_mean, c.d_mean / aperture, passed, fraction, c.rate, c.rate_error};
      for (int i = 0; i < 8; ++i) pt[i].push_back(pv[i]);
    }
  write_file_atomically(dir + "/classes.csv", classes);
  write_file_atomically(dir + "/partition.csv", partition);
  mon.write_table("classes", {{"class", "1"}, {"d_min", "m"}, {"d_max", "m"}, {"d_mean", "m"}, {"count", "1"}, {"mass", "kg"}}, ct);
  mon.write_table("partition", {{"time", "s"}, {"class", "1"}, {"d_mean", "m"}, {"d_over_S2", "1"}, {"passed_mass", "kg"},
                                {"passed_fraction", "1"}, {"rate_constant", "1/s"}, {"rate_constant_std_error", "1/s"}}, pt);
  return cut_size(d, t);
}

}  // namespace sievedem
