// Replicas of a sweep: each case over N independently poured packings (sweep file `replicas = N`). A
// cell is one combination of the other axes; its replicas' results give a mean, a standard deviation,
// a standard error and a 95 % confidence interval for each headline number, written as DIR/cells.csv
// (index.csv/index.h5 keep one row per replica, with its `seed` and `replica` columns).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "study/case_result.hpp"
#include "study/sweep_spec.hpp"

namespace sievedem::sweep {

// Mean, sample standard deviation (n - 1), standard error sd/√n and the half-width of the two-sided
// 95 % confidence interval of the mean, t(0.975, n - 1)·se (Student's t: the replicas' spread is
// estimated from the replicas themselves). sd, se and ci95 are NaN below 2 values.
struct ReplicaStat {
  int n = 0;
  double mean = 0, sd = 0, se = 0, ci95 = 0;
};
ReplicaStat replica_stat(const std::vector<double>& values);

struct Cell {
  std::vector<std::pair<std::string, AxisValue>> params;  // the non-replica axes
  std::vector<int> cases;                                 // indices into the case list, replica order
  int complete = 0;                                       // replicas whose run completed
  ReplicaStat flow_rate, flow_rate_kg_s, t_half, holdup_end;
};

// The cells of a sweep with replicas, in case order (replicas are the fastest axis); only complete
// replicas enter the statistics. Empty when the sweep has no replicas.
std::vector<Cell> summarize_replicas(const Spec& spec, const std::vector<Case>& cases,
                                     const std::vector<CaseResult>& results);

// DIR/cells.csv: one header row ("name [unit]"), one row per cell. Written whole and renamed.
void write_cells(const std::string& out, const Spec& spec, const std::vector<Cell>& cells);

}  // namespace sievedem::sweep
