// A pour's size distribution (issue 18 item 1): discrete classes (diameters with number or mass
// fractions, each class its own material) or a continuous law (lognormal, Rosin–Rammler) truncated
// to [min, max], drawn reproducibly from the pour's seed; and the size classes the per-class outputs
// count in.
//
// Draws: the diameters come from their own stream, std::mt19937_64 seeded with
// seed ^ kDiameterStream, so the pour's position stream (seeded with the seed itself) is the same as
// for one diameter. Sphere i takes the i-th draw:
//   discrete: one uniform u in [0, 1), class k = the first with u < F_k (F_k the cumulative number
//     fraction, classes in the order given);
//   lognormal: d = median · exp(ln(geometric_sd) · z), z standard normal (std::normal_distribution);
//   Rosin–Rammler: d = d63 · (−ln(1 − u))^(1/spread), u uniform in [0, 1) (inverse of the CDF
//     F(d) = 1 − exp(−(d/d63)^spread), a number distribution);
//   a continuous draw outside [min, max] is drawn again (truncation, not clamping: the law's shape
//     inside the bounds is kept), at most kMaxRedraws times per sphere.
// The standard library's distributions are specified in output only up to the implementation:
// bit-for-bit reproduction holds for one standard library (libstdc++ here).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace sievedem {

enum class SizeLaw { single, discrete, lognormal, rosin_rammler };

inline constexpr uint64_t kDiameterStream = 0x5eed'd1a3'0000'0001ULL;
inline constexpr int kMaxRedraws = 1000000;
inline constexpr int kDefaultClassBins = 8;  // geometric bins between min and max for a continuous law

struct SizeDistribution {
  SizeLaw law = SizeLaw::single;
  // discrete: the diameters (m), their number fractions (sum 1) and materials (index in Model::materials)
  std::vector<double> diameters, number_fractions;
  std::vector<int> materials;
  // continuous: lognormal median (m) and geometric standard deviation (> 1); Rosin–Rammler d63 (m)
  // and spread n; bounds (m)
  double median = 0, geometric_sd = 0, d63 = 0, spread = 0, min = 0, max = 0;
  // Class edges (m, increasing): for a continuous law the scene's `classes`, or kDefaultClassBins
  // geometric bins between min and max; for discrete classes the geometric means of neighbours,
  // with the smallest and largest diameters as the outer edges.
  std::vector<double> edges;
};

// The law's cumulative number fraction at d (truncated to [min, max]); discrete: the fraction of
// classes with diameter <= d.
double size_cdf(const SizeDistribution& s, double d);

// count diameters (m) by the rule above, and the material of each (the class's; `material` for a
// continuous law). Throws std::runtime_error when a truncated law keeps drawing outside its bounds.
void draw_diameters(const SizeDistribution& s, uint64_t seed, int count, int material, std::vector<double>& diameter,
                    std::vector<int>& mat);

// The class a diameter belongs to: k with edges[k] <= d < edges[k+1] (the last class includes its
// upper edge; a discrete diameter is always in its own class); -1 outside the edges.
int size_class(const std::vector<double>& edges, double d);
inline std::size_t class_count(const std::vector<double>& edges) { return edges.size() < 2 ? 0 : edges.size() - 1; }

// The edges of discrete classes (sorted diameters): geometric means of neighbours, outer edges the
// extreme diameters themselves.
std::vector<double> discrete_edges(std::vector<double> diameters);

std::string to_string(SizeLaw law);

}  // namespace sievedem
