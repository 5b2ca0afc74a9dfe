// What `sievedem compare` writes of a Comparison (analysis/compare.hpp): the printed report,
// compare.csv and its plot.
#pragma once

#include <string>

#include "analysis/compare.hpp"

namespace sievedem {

// The report printed by `sievedem compare`: parameters, the rate table (every row up to 40 rows,
// else every k-th), the overall ratio and the rate-law fits.
std::string format_comparison(const RunMeasurements& run, const Comparison& c);

// compare.csv: one header row "name [unit]", one row per output, no comment lines; the interval
// columns of row k describe (t_{k-1}, t_k] and are nan in row 0. The parameters (run file, σ, ρ_p, A,
// pitch, S2, d, g, r, Δ, open factor, t*/t, N·B·N, zone, window, ratio, mean of ratios) go to the JSON
// beside it, comparison_json_path(path) (compare.json), keys "name [unit]" where they have a unit.
void write_comparison_csv(const std::string& path, const RunMeasurements& run, const Comparison& c);
std::string comparison_json_path(const std::string& csv_path);

// Runs scripts/plot_compare.py (Debian python3) on csv_path to draw png_path; false when the
// script is not found or fails (its output goes to log_path).
bool plot_comparison(const std::string& csv_path, const std::string& png_path,
                     const std::string& log_path);

}  // namespace sievedem
