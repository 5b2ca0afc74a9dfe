#include "study/replica_summary.hpp"

#include <fmt/format.h>
#include <gsl/gsl_cdf.h>

#include <cmath>
#include <limits>

#include "io/text_output.hpp"

namespace sievedem::sweep {

ReplicaStat replica_stat(const std::vector<double>& values) {
  ReplicaStat s;
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  double sum = 0;
  for (double x : values) {
    if (!std::isfinite(x)) continue;
    sum += x;
    ++s.n;
  }
  if (s.n == 0) return {0, nan, nan, nan, nan};
  s.mean = sum / s.n;
  if (s.n < 2) {
    s.sd = s.se = s.ci95 = nan;
    return s;
  }
  double ss = 0;  // two-pass: the squares of the deviations, not the difference of two large sums
  for (double x : values)
    if (std::isfinite(x)) ss += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(ss / (s.n - 1));
  s.se = s.sd / std::sqrt(static_cast<double>(s.n));
  s.ci95 = gsl_cdf_tdist_Pinv(0.975, s.n - 1) * s.se;
  return s;
}

std::vector<Cell> summarize_replicas(const Spec& spec, const std::vector<Case>& cases,
                                     const std::vector<CaseResult>& results) {
  std::vector<Cell> cells;
  if (spec.replicas <= 0) return cells;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    if (c.replica == 0) {
      Cell cell;
      for (std::size_t a = 0; a < spec.axes.size(); ++a)
        if (!spec.axes[a].replica) cell.params.push_back(c.params[a]);
      cells.push_back(std::move(cell));
    }
    cells.back().cases.push_back(static_cast<int>(i));
  }
  for (Cell& cell : cells) {
    std::vector<double> q, qkg, th, he;
    for (int i : cell.cases) {
      const CaseResult& r = results[static_cast<std::size_t>(i)];
      if (r.status != "complete") continue;
      ++cell.complete;
      q.push_back(r.flow.rate);
      qkg.push_back(r.flow_kg_s);
      th.push_back(r.t_half);
      he.push_back(r.holdup_end);
    }
    cell.flow_rate = replica_stat(q);
    cell.flow_rate_kg_s = replica_stat(qkg);
    cell.t_half = replica_stat(th);
    cell.holdup_end = replica_stat(he);
  }
  return cells;
}

void write_cells(const std::string& out, const Spec& spec, const std::vector<Cell>& cells) {
  auto num = [](double x) { return std::isfinite(x) ? fmt::format("{}", x) : std::string("nan"); };
  std::string csv;
  for (const Axis& a : spec.axes)
    if (!a.replica) csv += a.name + " [toml],";  // index.csv's convention for axis columns
  csv += "replicas [1],complete [1]";
  const std::pair<const char*, const char*> stats[] = {
      {"flow_rate", "1/s"}, {"flow_rate_kg_s", "kg/s"}, {"t_half", "s"}, {"holdup_end", "1"}};
  for (const auto& [n, u] : stats)
    csv += fmt::format(",{0}_mean [{1}],{0}_sd [{1}],{0}_se [{1}],{0}_ci95 [{1}]", n, u);
  csv += "\n";
  for (const Cell& c : cells) {
    for (const auto& p : c.params) csv += p.second.toml.find_first_of(",\"\n") == std::string::npos
                                              ? p.second.toml + ","
                                              : "\"" + p.second.label + "\",";
    csv += fmt::format("{},{}", c.cases.size(), c.complete);
    for (const ReplicaStat* s : {&c.flow_rate, &c.flow_rate_kg_s, &c.t_half, &c.holdup_end})
      csv += "," + num(s->mean) + "," + num(s->sd) + "," + num(s->se) + "," + num(s->ci95);
    csv += "\n";
  }
  write_file_atomically(out + "/cells.csv", csv);
}

}  // namespace sievedem::sweep
