// Depth profiles over horizontal y-zones (thesis 2.5 fig. 2.9, 3.2):
//   solid fraction ν(Y) = Σ_i V_i(Y) / V_zone, V_i(Y) the exact volume of sphere i inside zone Y;
//   mean velocity u(Y) = Σ m_i(Y) v_i / Σ m_i(Y), m_i(Y) = ρ_i V_i(Y)            (eq. 3-2-2);
//   granular temperature T(Y) = (1/3) Σ m_i(Y) |v_i − u(Y)|² / Σ m_i(Y)          (eq. 3-2-1);
//   W(Y) = √(T/(σ g))                                                              (eq. 3-2-3);
//   kinetic stress σ_yy^k(Y) = Σ m_i(Y) (v_iy − u_y)² / V_zone.
// Short-term averages accumulate over one output interval; long-term ones over the whole run,
// both as ratios of sums (numerator and weight summed separately, as eq. 3-2-1 does).
#pragma once
#include <cmath>
#include <limits>
#include <vector>

#include "core/state.hpp"

namespace sievedem {

// W = √(T/(σ g)) (eq. 3-2-3): the fluctuation velocity against that of a fall through one diameter.
// g = |gravity| of the scene. Without gravity (g = 0) W has no scale: NaN (written "nan" to CSV and
// NaN to run.h5), so a plot shows a gap rather than a number made up from some other g.
inline double fluctuation_ratio(double granular_temperature, double sigma, double g) {
  return g > 0 ? std::sqrt(granular_temperature / (sigma * g)) : std::numeric_limits<double>::quiet_NaN();
}

// Volume of a sphere (centre yc, radius r) between the planes y = a and y = b (m³).
double sphere_slice_volume(double yc, double r, double a, double b);

class ZoneProfiles {
 public:
  ZoneProfiles() = default;
  ZoneProfiles(double y0, double height, int zones, double area);

  int zones() const { return static_cast<int>(lower_.size()); }
  const std::vector<double>& lower() const { return lower_; }
  const std::vector<double>& upper() const { return upper_; }

  void sample(const State& s, const Particles& p, const std::vector<double>& density);
  int zone_of(double y) const;

  struct Averages {
    std::vector<double> solid_fraction, velocity_x, velocity_y, velocity_z, granular_temperature,
        kinetic_stress_yy;
  };
  Averages short_term() const { return average(short_); }
  Averages long_term() const { return average(long_); }
  void reset_short_term() { short_ = Sums(zones()); }

  // Raw sums, for checkpoints: packed_size() = 2 (7 zones() + 1) values. unpack throws
  // std::length_error for any other size (sums of another zone count).
  std::vector<double> pack() const;
  std::size_t packed_size() const { return 2 * (7 * lower_.size() + 1); }
  void unpack(const std::vector<double>& v);

 private:
  struct Sums {
    explicit Sums(int z = 0) : volume(z, 0), mass(z, 0), mom_x(z, 0), mom_y(z, 0), mom_z(z, 0), fluct(z, 0), fluct_yy(z, 0) {}
    std::vector<double> volume, mass, mom_x, mom_y, mom_z, fluct, fluct_yy;
    long samples = 0;
  };
  Averages average(const Sums& s) const;
  std::vector<double> lower_, upper_;
  double area_ = 0;
  Sums short_, long_;
};

}  // namespace sievedem
