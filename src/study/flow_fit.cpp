#include "study/flow_fit.hpp"

#include <algorithm>

#include "core/least_squares.hpp"

namespace sievedem::sweep {

namespace {

// A drop below this (on the m_t scale, where one sphere is of order 0.03) is rounding, not a sphere
// passing: the rate is then exactly 0 rather than a slope of rounding noise.
constexpr double kNoDrop = 1e-12;

// Least-squares slope of m against t over samples 0..last; rate = −slope.
FlowFit fit_window(const std::vector<double>& t, const std::vector<double>& m, std::size_t last, bool dropped) {
  FlowFit f;
  f.samples = static_cast<int>(last + 1);
  f.t0 = t[0];
  f.t1 = t[last];
  // All t equal gives 0/0 = NaN: no rate.
  f.rate = dropped ? -lsq_slope(t, m, 0, last) : 0.0;
  return f;
}

// Window 0..first sample with m <= target (at least two samples), or the whole series.
std::size_t window_end(const std::vector<double>& m, std::size_t n, double target) {
  for (std::size_t i = 0; i < n; ++i)
    if (m[i] <= target) return std::max<std::size_t>(i, 1);
  return n - 1;
}

}  // namespace

FlowFit linear_region_rate(const std::vector<double>& t, const std::vector<double>& m) {
  const std::size_t n = std::min(t.size(), m.size());
  if (n < 2) return FlowFit{};
  const bool dropped = m.front() - m[n - 1] > kNoDrop;
  return fit_window(t, m, window_end(m, n, 0.5 * m.front()), dropped);
}

FlowFit half_drop_rate(const std::vector<double>& t, const std::vector<double>& m) {
  const std::size_t n = std::min(t.size(), m.size());
  if (n < 2) return FlowFit{};
  const double drop = m.front() - m[n - 1];
  const bool dropped = drop > kNoDrop;
  return fit_window(t, m, dropped ? window_end(m, n, m.front() - 0.5 * drop) : n - 1, dropped);
}

double time_to_fraction(const std::vector<double>& t, const std::vector<double>& m, double fraction) {
  const std::size_t n = std::min(t.size(), m.size());
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  const double target = fraction * m.front();
  if (m.front() <= target) return t.front();
  // Linear between the samples i−1 and i that bracket the target: t = t_{i−1} + Δt (m_{i−1} − target)/(m_{i−1} − m_i).
  for (std::size_t i = 1; i < n; ++i)
    if (m[i] <= target) {
      const double a = m[i - 1], b = m[i];
      return a == b ? t[i] : t[i - 1] + (t[i] - t[i - 1]) * (a - target) / (a - b);
    }
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace sievedem::sweep
