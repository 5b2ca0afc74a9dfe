// The flow rate of a sieving run from its hold-up curve: the headline number of a sweep case
// (study/case_result), fitted to the series the run wrote.
#pragma once

#include <limits>
#include <vector>

namespace sievedem::sweep {

struct FlowFit {
  double rate = std::numeric_limits<double>::quiet_NaN();  // −d m_t/dt over the window, 1/s
  double t0 = std::numeric_limits<double>::quiet_NaN();    // window, s
  double t1 = std::numeric_limits<double>::quiet_NaN();
  int samples = 0;
};

// The flow rate of the first, nearly linear region (the thesis's hold-up falling from m_t to m_t/2,
// Figure A3.4d): the least-squares slope (core/least_squares.hpp) of the remaining hold-up m(t)
// (series column mass_holdup_remaining) against t over the samples from the first one (t0) to the
// first sample at which m ≤ m(t0)/2, both included (at least two samples), or over the whole series
// when m never falls that far (then it is the mean sieving rate of a short run); rate = −slope. With
// no drop at all the rate is 0; with fewer than 2 samples it is NaN.
FlowFit linear_region_rate(const std::vector<double>& t, const std::vector<double>& m);

// The same slope over the first half of the run's own drop: up to the first sample at which m has fallen
// by half of m(t0) − m(t_end). Equal to linear_region_rate for a run that empties the sieve; in a short
// run it is dominated by the first moments (the spheres resting in the apertures drop when the mesh
// opens from the pouring aperture to S2).
FlowFit half_drop_rate(const std::vector<double>& t, const std::vector<double>& m);

// First time at which m(t) ≤ fraction·m(t0), interpolated linearly between samples; NaN if never.
double time_to_fraction(const std::vector<double>& t, const std::vector<double>& m, double fraction);

}  // namespace sievedem::sweep
