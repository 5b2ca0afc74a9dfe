#include "scene/size_distribution.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace sievedem {

namespace {

// Untruncated CDFs (number distributions).
double raw_cdf(const SizeDistribution& s, double d) {
  if (d <= 0) return 0.0;
  switch (s.law) {
    case SizeLaw::lognormal:
      return 0.5 * std::erfc(-std::log(d / s.median) / (std::log(s.geometric_sd) * std::sqrt(2.0)));
    case SizeLaw::rosin_rammler: return -std::expm1(-std::pow(d / s.d63, s.spread));
    default: return 0.0;
  }
}

}  // namespace

double size_cdf(const SizeDistribution& s, double d) {
  if (s.law == SizeLaw::single) return d >= s.min ? 1.0 : 0.0;
  if (s.law == SizeLaw::discrete) {
    double f = 0;
    for (std::size_t k = 0; k < s.diameters.size(); ++k)
      if (s.diameters[k] <= d) f += s.number_fractions[k];
    return std::min(1.0, f);
  }
  // F_trunc(d) = (F(d) − F(min)) / (F(max) − F(min)) inside the bounds.
  const double lo = raw_cdf(s, s.min), hi = raw_cdf(s, s.max);
  if (d <= s.min) return 0.0;
  if (d >= s.max) return 1.0;
  return (raw_cdf(s, d) - lo) / (hi - lo);
}

void draw_diameters(const SizeDistribution& s, uint64_t seed, int count, int material, std::vector<double>& diameter,
                    std::vector<int>& mat) {
  diameter.assign(count, 0.0);
  mat.assign(count, material);
  std::mt19937_64 rng(seed ^ kDiameterStream);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> z(0.0, 1.0);
  for (int i = 0; i < count; ++i) {
    if (s.law == SizeLaw::discrete) {
      const double x = u(rng);
      std::size_t k = 0;
      double f = s.number_fractions[0];
      while (k + 1 < s.diameters.size() && !(x < f)) f += s.number_fractions[++k];
      diameter[i] = s.diameters[k];
      mat[i] = s.materials[k];
      continue;
    }
    int tries = 0;
    double d;
    do {
      if (++tries > kMaxRedraws)
        throw std::runtime_error(fmt::format("the {} law drew {} diameters outside [{:g}, {:g}] m in a row",
                                             to_string(s.law), kMaxRedraws, s.min, s.max));
      if (s.law == SizeLaw::lognormal) d = s.median * std::exp(std::log(s.geometric_sd) * z(rng));
      else d = s.d63 * std::pow(-std::log1p(-u(rng)), 1.0 / s.spread);
    } while (!(d >= s.min && d <= s.max));
    diameter[i] = d;
  }
}

int size_class(const std::vector<double>& edges, double d) {
  const std::size_t n = class_count(edges);
  if (n == 0 || !(d >= edges.front()) || d > edges.back()) return -1;
  const std::size_t k = std::upper_bound(edges.begin(), edges.end(), d) - edges.begin();  // first edge > d
  return static_cast<int>(std::min(k - 1, n - 1));
}

std::vector<double> discrete_edges(std::vector<double> d) {
  std::sort(d.begin(), d.end());
  std::vector<double> e;
  if (d.empty()) return e;
  e.push_back(d.front());
  for (std::size_t k = 0; k + 1 < d.size(); ++k) e.push_back(std::sqrt(d[k] * d[k + 1]));
  e.push_back(d.back());
  return e;
}

std::string to_string(SizeLaw law) {
  switch (law) {
    case SizeLaw::single: return "single";
    case SizeLaw::discrete: return "discrete";
    case SizeLaw::lognormal: return "lognormal";
    case SizeLaw::rosin_rammler: return "rosin_rammler";
  }
  return "?";
}

}  // namespace sievedem
