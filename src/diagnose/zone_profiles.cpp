#include "diagnose/zone_profiles.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace sievedem {

double sphere_slice_volume(double yc, double r, double a, double b) {
  const double u1 = std::max(a, yc - r) - yc, u2 = std::min(b, yc + r) - yc;
  if (u2 <= u1) return 0.0;
  auto prim = [r](double u) { return r * r * u - u * u * u / 3.0; };
  return M_PI * (prim(u2) - prim(u1));
}

ZoneProfiles::ZoneProfiles(double y0, double height, int zones, double area)
    : area_(area), short_(zones), long_(zones) {
  for (int k = 0; k < zones; ++k) {
    lower_.push_back(y0 + k * height);
    upper_.push_back(y0 + (k + 1) * height);
  }
}

int ZoneProfiles::zone_of(double y) const {
  if (lower_.empty() || y < lower_.front() || y >= upper_.back()) return -1;
  const double h = upper_[0] - lower_[0];
  return std::min(zones() - 1, static_cast<int>((y - lower_.front()) / h));
}

namespace {
// sym(a ⊗ b) into t[6] (xx yy zz xy yz xz), scaled by c.
void add_sym(double* t, const Vec3& a, const Vec3& b, double c) {
  t[0] += c * a.x() * b.x();
  t[1] += c * a.y() * b.y();
  t[2] += c * a.z() * b.z();
  t[3] += c * 0.5 * (a.x() * b.y() + a.y() * b.x());
  t[4] += c * 0.5 * (a.y() * b.z() + a.z() * b.y());
  t[5] += c * 0.5 * (a.x() * b.z() + a.z() * b.x());
}
}  // namespace

void ZoneProfiles::add_contact(double y, const Vec3& l, const Vec3& f, std::vector<double>& out) const {
  const int nz = zones();
  if (nz == 0) return;
  if (l.y() == 0.0) {  // horizontal: wholly in the zone holding it
    const int k = zone_of(y);
    if (k >= 0) add_sym(out.data() + 6 * k, l, f, -1.0);
    return;
  }
  const double a = std::min(y, y + l.y()), b = std::max(y, y + l.y()), len = b - a;
  const double h = upper_[0] - lower_[0];
  const int k0 = std::max(0, static_cast<int>(std::floor((a - lower_[0]) / h)));
  const int k1 = std::min(nz - 1, static_cast<int>(std::floor((b - lower_[0]) / h)));
  for (int k = k0; k <= k1; ++k) {
    const double in = std::min(b, upper_[k]) - std::max(a, lower_[k]);
    if (in > 0) add_sym(out.data() + 6 * k, l, f, -in / len);
  }
}

void ZoneProfiles::sample(const State& s, const Particles& p, const std::vector<double>& density,
                          const std::vector<ContactReport>* contacts) {
  const int nz = zones();
  if (nz == 0) return;
  const auto x = s.pos();
  const auto v = s.vel();
  const double h = upper_[0] - lower_[0];
  // Two passes: the zone means first (eq. 3-2-2), then the fluctuations about them (eq. 3-2-1).
  std::vector<double> vol(nz, 0), mass(nz, 0), mx(nz, 0), my(nz, 0), mz(nz, 0);
  auto for_slices = [&](std::size_t i, auto&& f) {
    const double yc = x(1, i), r = p.radius[i];
    const int k0 = std::max(0, static_cast<int>(std::floor((yc - r - lower_[0]) / h)));
    const int k1 = std::min(nz - 1, static_cast<int>(std::floor((yc + r - lower_[0]) / h)));
    for (int k = k0; k <= k1; ++k) {
      const double vk = sphere_slice_volume(yc, r, lower_[k], upper_[k]);
      if (vk > 0) f(k, vk);
    }
  };
  for (std::size_t i = 0; i < s.size(); ++i)
    for_slices(i, [&](int k, double vk) {
      const double m = density[p.material[i]] * vk;
      vol[k] += vk;
      mass[k] += m;
      mx[k] += m * v(0, i);
      my[k] += m * v(1, i);
      mz[k] += m * v(2, i);
    });
  std::vector<double> fl(nz, 0), kin(6 * nz, 0), con(6 * nz, 0);
  for (std::size_t i = 0; i < s.size(); ++i)
    for_slices(i, [&](int k, double vk) {
      if (mass[k] <= 0) return;
      const double m = density[p.material[i]] * vk;
      const Vec3 u(mx[k] / mass[k], my[k] / mass[k], mz[k] / mass[k]);
      const Vec3 c = v.col(i) - u;
      fl[k] += m * c.squaredNorm();
      add_sym(kin.data() + 6 * k, c, c, m);
    });
  if (contacts)
    for (const ContactReport& c : *contacts) add_contact(x(1, c.i), c.branch, c.force, con);
  for (Sums* S : {&short_, &long_}) {
    for (int k = 0; k < nz; ++k) {
      S->volume[k] += vol[k];
      S->mass[k] += mass[k];
      S->mom_x[k] += mx[k];
      S->mom_y[k] += my[k];
      S->mom_z[k] += mz[k];
      S->fluct[k] += fl[k];
    }
    for (int q = 0; q < 6 * nz; ++q) S->kinetic[q] += kin[q], S->contact[q] += con[q];
    ++S->samples;
    if (contacts) ++S->contact_samples;
  }
}

ZoneProfiles::Averages ZoneProfiles::average(const Sums& s) const {
  const int nz = zones();
  Averages a;
  const double h = nz ? upper_[0] - lower_[0] : 0;
  // Contact stress only where every sample of the interval had the contacts (a partial sum would
  // be a stress too small by the missing samples' share).
  const bool contacts = s.contact_samples == s.samples;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int k = 0; k < nz; ++k) {
    const double n = std::max<long>(1, s.samples);
    const double m = s.mass[k];
    const double V = n * area_ * h;  // zone volume × samples
    a.solid_fraction.push_back(s.volume[k] / V);
    a.velocity_x.push_back(m > 0 ? s.mom_x[k] / m : 0);
    a.velocity_y.push_back(m > 0 ? s.mom_y[k] / m : 0);
    a.velocity_z.push_back(m > 0 ? s.mom_z[k] / m : 0);
    a.granular_temperature.push_back(m > 0 ? s.fluct[k] / (3 * m) : 0);
    double t[6];
    for (int q = 0; q < 6; ++q) {
      a.kinetic_stress[q].push_back(s.kinetic[6 * k + q] / V);
      t[q] = contacts ? (s.kinetic[6 * k + q] + s.contact[6 * k + q]) / V : nan;
      a.stress[q].push_back(t[q]);
    }
    const double pr = (t[0] + t[1] + t[2]) / 3;
    const double dx = t[0] - pr, dy = t[1] - pr, dz = t[2] - pr;
    a.pressure.push_back(pr);
    a.deviatoric_stress.push_back(
        std::sqrt(0.5 * (dx * dx + dy * dy + dz * dz) + t[3] * t[3] + t[4] * t[4] + t[5] * t[5]));
  }
  return a;
}

std::vector<double> ZoneProfiles::pack() const {
  std::vector<double> v;
  for (const Sums* S : {&short_, &long_}) {
    for (const auto* f : {&S->volume, &S->mass, &S->mom_x, &S->mom_y, &S->mom_z, &S->fluct, &S->kinetic, &S->contact})
      v.insert(v.end(), f->begin(), f->end());
    v.push_back(static_cast<double>(S->samples));
    v.push_back(static_cast<double>(S->contact_samples));
  }
  return v;
}

void ZoneProfiles::unpack(const std::vector<double>& v) {
  if (v.size() != packed_size())
    throw std::length_error("zone profile sums: " + std::to_string(v.size()) + " values, but " +
                            std::to_string(zones()) + " zones need " + std::to_string(packed_size()));
  std::size_t o = 0;
  const std::size_t nz = zones();
  for (Sums* S : {&short_, &long_}) {
    for (auto* f : {&S->volume, &S->mass, &S->mom_x, &S->mom_y, &S->mom_z, &S->fluct, &S->kinetic, &S->contact}) {
      const std::size_t len = f->size() == 6 * nz ? 6 * nz : nz;
      f->assign(v.begin() + o, v.begin() + o + len);
      o += len;
    }
    S->samples = static_cast<long>(v[o++]);
    S->contact_samples = static_cast<long>(v[o++]);
  }
}

}  // namespace sievedem
