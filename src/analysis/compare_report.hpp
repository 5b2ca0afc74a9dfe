// What `sievedem compare` writes of a Comparison (analysis/compare.hpp): the printed report,
// compare.csv and its plot.
#pragma once

#include <string>

#include "analysis/compare.hpp"

namespace sievedem {

// The report printed by `sievedem compare`: parameters, the rate table (every row up to 40 rows,
// else every k-th), the overall ratio and the rate-law fits.
std::string format_comparison(const RunMeasurements& run, const Comparison& c);

// compare.csv: '#' lines with the parameters, a header "name [unit]", one row per output; the
// interval columns of row k describe (t_{k-1}, t_k] and are nan in row 0.
void write_comparison_csv(const std::string& path, const RunMeasurements& run, const Comparison& c);

// Runs scripts/plot_compare.py (Debian python3) on csv_path to draw png_path; false when the
// script is not found or fails (its output goes to log_path).
bool plot_comparison(const std::string& csv_path, const std::string& png_path,
                     const std::string& log_path);

}  // namespace sievedem
