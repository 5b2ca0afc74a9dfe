// The per-size-class results of a sieving run whose pour has a size distribution (issue 18 item 2),
// written at its end from the monitor's per-class series (procedure/run_outputs.hpp):
//   DIR/classes.csv and run.h5 /classes: each class's bounds, mean diameter, count and mass at the
//     first output;
//   DIR/partition.csv and run.h5 /partition: the partition curve, the fraction of each class's
//     mass passed, T_k = passed_mass_class_k / M_k(0), against x = d_mean,k / S2 at chosen times (the
//     end of the run by default), with the first-order rate constant k of the class
//     (theory::fit_standish with one class on the class's mass not yet passed, W(t) = W0 exp(−k t),
//     thesis eq. 1-2-10) and its standard error (0 and 0 for a class present that passed nothing:
//     W(t) = W0 is fitted exactly by k = 0; NaN for an empty class, or no fit);
//   the cut size d50 (T = 1/2) and the imperfection I = (d75 − d25)/(2 d50) (summary.json), d25 and
//     d75 the sizes passing 75 % and 25 % (retained 25 % and 75 %: d75 > d25 on a falling curve).
#pragma once
#include <limits>
#include <string>
#include <vector>

#include "procedure/run_outputs.hpp"

namespace sievedem {

struct CutSize {
  double d25 = std::numeric_limits<double>::quiet_NaN();  // m, T = 0.75
  double d50 = std::numeric_limits<double>::quiet_NaN();  // m, T = 0.5
  double d75 = std::numeric_limits<double>::quiet_NaN();  // m, T = 0.25
  double imperfection = std::numeric_limits<double>::quiet_NaN();  // (d75 − d25)/(2 d50)
};

// The diameter at which the partition curve T(d) (points d increasing) first falls through `level`:
// linear interpolation in d between the two points about the crossing (T_j >= level > T_{j+1});
// NaN when the curve does not cross it (all above, all below, or fewer than 2 points).
double partition_size(const std::vector<double>& d, const std::vector<double>& passed, double level);
CutSize cut_size(const std::vector<double>& d, const std::vector<double>& passed);

struct ClassResult {
  double d_min, d_max, d_mean, count, mass;  // m, m, m, 1, kg (at the first output)
  double passed_mass, passed_fraction;      // kg, 1 at the end
  std::vector<double> passed_mass_at;        // kg, at each output row
  double rate = std::numeric_limits<double>::quiet_NaN(), rate_error = std::numeric_limits<double>::quiet_NaN();  // 1/s
};

// The classes' results from the monitor's rows (at least one); the rate needs 4 rows and a class
// whose mass changed (else NaN).
std::vector<ClassResult> class_results(const SieveMonitor& mon);

// Writes DIR/classes.csv and DIR/partition.csv (and, through the monitor, run.h5 /classes and
// /partition; before mon.close()); returns the cut size at the end. aperture: S2 (m). The
// partition curve is written at each of `times` (s; [output] partition_times), taken at the output
// row nearest to it, and at the end of the run when `times` is empty.
CutSize write_size_class_outputs(const std::string& dir, SieveMonitor& mon, double aperture,
                                 const std::vector<double>& times = {});

}  // namespace sievedem
