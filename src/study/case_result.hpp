// What one finished sweep case says: its status and headline numbers, read from the files its run
// left in DIR/cases/<case>/ (summary.json, series.csv, and sweep-exit, the exit code the sweep recorded).
#pragma once

#include <limits>
#include <string>

#include "study/flow_fit.hpp"

namespace sievedem::sweep {

struct CaseResult {
  std::string status = "missing";   // complete | failed | interrupted | missing
  int exit_code = -1;               // of the last attempt, -1 when not known
  double holdup_start = std::numeric_limits<double>::quiet_NaN();
  double holdup_end = std::numeric_limits<double>::quiet_NaN();
  FlowFit flow;                     // on the m_t scale, 1/s (linear_region_rate)
  double flow_half_drop = std::numeric_limits<double>::quiet_NaN();  // half_drop_rate, 1/s
  double flow_kg_s = std::numeric_limits<double>::quiet_NaN();  // the same rate in kg/s
  double t_half = std::numeric_limits<double>::quiet_NaN();     // s, hold-up halved
  double wall_seconds = std::numeric_limits<double>::quiet_NaN();
  double simulated_seconds = std::numeric_limits<double>::quiet_NaN();
  double steps = std::numeric_limits<double>::quiet_NaN();
  double dt = std::numeric_limits<double>::quiet_NaN();
};

// True when dir/summary.json is a JSON object (the run writes it last, atomically) that does not
// report an interrupted run.
bool case_complete(const std::string& dir);
// The status and numbers of the case in dir; "failed" (a recorded exit code) or "missing" (none) when
// it has no summary.json that parses.
CaseResult analyse_case(const std::string& dir);

}  // namespace sievedem::sweep
