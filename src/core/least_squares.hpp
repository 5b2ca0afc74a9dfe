// The least-squares slope of a sampled curve: the one straight-line fit of the project (the sweep's
// flow rate, compare's windowed rates, the run's printed flow). Header-only and free of every other
// folder, so that procedure/, study/ and analysis/ can all use it without including each other.
#pragma once

#include <cstddef>
#include <vector>

namespace sievedem {

// Slope b of the line y ≈ a + b t fitted by least squares to the points j = first..last (inclusive):
//   b = Σ (t_j − t̄)(y_j − ȳ) / Σ (t_j − t̄)²,  t̄, ȳ the means over those points.
// Centred sums rather than n Σty − Σt Σy: no cancellation when t is far from 0. All t equal gives
// 0/0 = NaN (no slope).
inline double lsq_slope(const std::vector<double>& t, const std::vector<double>& y, std::size_t first,
                        std::size_t last) {
  const double n = static_cast<double>(last - first + 1);
  double tm = 0, ym = 0;
  for (std::size_t j = first; j <= last; ++j) tm += t[j], ym += y[j];
  tm /= n, ym /= n;
  double sty = 0, stt = 0;
  for (std::size_t j = first; j <= last; ++j) {
    sty += (t[j] - tm) * (y[j] - ym);
    stt += (t[j] - tm) * (t[j] - tm);
  }
  return sty / stt;
}

}  // namespace sievedem
