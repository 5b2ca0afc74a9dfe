// Depth profiles over horizontal y-zones (thesis 2.5 fig. 2.9, 3.2):
//   solid fraction ν(Y) = Σ_i V_i(Y) / V_zone, V_i(Y) the exact volume of sphere i inside zone Y;
//   mean velocity u(Y) = Σ m_i(Y) v_i / Σ m_i(Y), m_i(Y) = ρ_i V_i(Y)            (eq. 3-2-2);
//   granular temperature T(Y) = (1/3) Σ m_i(Y) |v_i − u(Y)|² / Σ m_i(Y)          (eq. 3-2-1);
//   W(Y) = √(T/(σ g))                                                              (eq. 3-2-3);
//   stress tensor (thesis Diagnos2; compressive positive, so a bed at rest has σ_yy > 0):
//     σ(Y) = (1/V_zone) [ Σ_i m_i(Y) (v_i − u(Y)) ⊗ (v_i − u(Y))  −  Σ_c φ_c(Y) sym(l_c ⊗ f_c) ]
//   the kinetic part, then the contact part over the touching contacts c: f_c the contact force on
//   sphere i, l_c the branch vector from i's centre (to the partner's centre, the bump's centre or
//   the wall's plane: ForceField::touching_contacts), sym(a ⊗ b) = (a ⊗ b + b ⊗ a)/2, and φ_c(Y)
//   the share of l_c in zone Y: the fraction of its y-extent [y_i, y_i + l_y] inside the zone (a
//   segment with l_y = 0 goes wholly to the zone holding it; a part outside all zones is dropped).
//   Zone-averaged this is the momentum flux: for a static bed −Σ_c φ_c l_cy f_cy = ∫_zone F(y) dy,
//   F(y) the vertical force passed across the plane y, so σ_yy(Y) = the mean over the zone of the
//   weight per area of the spheres whose centres lie above y (exact in equilibrium);
//   pressure p = tr σ / 3; deviatoric stress τ = √(s:s / 2), s = σ − p·1 (√J₂).
// Short-term averages accumulate over one output interval; long-term ones over the whole run,
// both as ratios of sums (numerator and weight summed separately, as eq. 3-2-1 does).
#pragma once
#include <cmath>
#include <limits>
#include <vector>

#include "core/state.hpp"
#include "forces/force_field.hpp"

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

  // contacts: the state's touching contacts for the contact part of the stress; nullptr where the
  // integrator cannot give them (then the contact and total stresses of the interval are NaN).
  void sample(const State& s, const Particles& p, const std::vector<double>& density,
              const std::vector<ContactReport>* contacts = nullptr);
  int zone_of(double y) const;
  // Adds −φ_c(Y) sym(l ⊗ f) of one contact from a sphere centre at height y (per zone, 6 components
  // xx yy zz xy yz xz each, N m) to out (6 zones() values). For tests and sample().
  void add_contact(double y, const Vec3& branch, const Vec3& force, std::vector<double>& out) const;

  // Tensor components in the order xx, yy, zz, xy, yz, xz.
  static constexpr const char* kComponents[6] = {"xx", "yy", "zz", "xy", "yz", "xz"};
  struct Averages {
    std::vector<double> solid_fraction, velocity_x, velocity_y, velocity_z, granular_temperature;
    std::vector<double> kinetic_stress[6];  // Pa
    std::vector<double> stress[6];          // Pa, kinetic + contact (NaN where contacts were missing)
    std::vector<double> pressure, deviatoric_stress;  // Pa
  };
  Averages short_term() const { return average(short_); }
  Averages long_term() const { return average(long_); }
  void reset_short_term() { short_ = Sums(zones()); }

  // Raw sums, for checkpoints: packed_size() = 2 (18 zones() + 2) values. unpack throws
  // std::length_error for any other size (sums of another zone count).
  std::vector<double> pack() const;
  std::size_t packed_size() const { return 2 * (18 * lower_.size() + 2); }
  void unpack(const std::vector<double>& v);

 private:
  struct Sums {
    explicit Sums(int z = 0)
        : volume(z, 0), mass(z, 0), mom_x(z, 0), mom_y(z, 0), mom_z(z, 0), fluct(z, 0), kinetic(6 * z, 0),
          contact(6 * z, 0) {}
    std::vector<double> volume, mass, mom_x, mom_y, mom_z, fluct;
    std::vector<double> kinetic, contact;  // 6 per zone (kg m²/s², N m): Σ m c⊗c, −Σ φ sym(l⊗f)
    long samples = 0;
    long contact_samples = 0;  // samples that had the contacts
  };
  Averages average(const Sums& s) const;
  std::vector<double> lower_, upper_;
  double area_ = 0;
  Sums short_, long_;
};

}  // namespace sievedem
