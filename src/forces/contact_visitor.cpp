// ForceField::touching_contacts: the contacts of a state with their branch vectors and forces, for
// the contact part of the zone stress (diagnose/zone_profiles.hpp). A pass of its own at sampling
// times, outside the force loop: the same geometry (forces/contact_geometry.hpp) and the same law
// as ForceField::evaluate_with's three loops, each contact's history copied and evaluated with
// dt = 0 (the tangential spring does not advance), so the run's histories are not touched.
//   pair   l = x_j − x_i + s          (s the pair's periodic image shift)
//   bump   l = c_b + u(t) − x_i + s   (to the bump's centre, which lies in the floor plane y = floor_y)
//   wall   l = n h                    (to the wall's plane, h the centre's height above it)
// The branch ends on the floor's own level. A bed at rest on the floor: across a plane y, the
// force on the spheres whose centres lie above y is their weight, and it includes every bump or
// wall contact of those spheres; so each such contact must cross every plane from the sphere's
// centre down to the floor level where the zones start. A branch to the bump's surface (above
// floor_y) would miss the planes between it and the bump centre: σ_yy at the floor would be 0.
#include "forces/force_field.hpp"

#include "forces/contact_geometry.hpp"

namespace sievedem {

std::vector<ContactReport> ForceField::touching_contacts(double t, const State& s) const {
  std::vector<ContactReport> out;
  const std::size_t nm = model_.materials.size();
  const auto law_of = [&](int a, int b) -> const ContactLaw& { return model_.laws[a * nm + b]; };
  const double* x = s.pos_ptr();
  const double* v = s.vel_ptr();
  const double* w = s.omega_ptr();
  const double* R = particles_.radius.data();
  const double* mass = particles_.mass.data();
  const int* mat = particles_.material.data();
  const int n = static_cast<int>(s.size());
  if (model_.laws.empty() || static_cast<int>(particles_.radius.size()) != n) return out;

  auto result = [](const ContactLaw& law, const ContactGeometry& g, const ContactHistory& stored) {
    ContactHistory h = stored;  // a copy: the run's history stays as the last evaluation left it
    return evaluate_contact(law, g, h).force;
  };

  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const int i = pairs_[k].i, j = pairs_[k].j;
    const Vec3 d = separation(load3(x, j), load3(x, i), shifts_[pair_image_[k]]);
    const double rsum = R[i] + R[j], dist2 = d.squaredNorm();
    if (dist2 >= rsum * rsum) continue;
    ContactGeometry g;
    const ContactFrame f = sphere_frame(d, dist2, rsum);
    g.n = f.n, g.overlap = f.alpha, g.dt = 0.0;
    g.v = load3(v, i) - load3(v, j);
    if (rotation_) add_rolling(g.v, R[i] * load3(w, i) + R[j] * load3(w, j), g.n);
    g.m_eff = mass[i] * mass[j] / (mass[i] + mass[j]);
    g.r_eff = R[i] * R[j] / rsum;
    out.push_back({ContactEvent::pair, i, j, d, result(law_of(mat[i], mat[j]), g, pair_hist_[k])});
  }

  if (!bump_pairs_.empty()) {
    const Vec3 bu = model_.sieve->motion.displacement(t), bv = model_.sieve->motion.velocity(t);
    const int bm = model_.sieve->material;
    for (std::size_t k = 0; k < bump_pairs_.size(); ++k) {
      const int i = bump_pairs_[k].i, b = bump_pairs_[k].j;
      const Vec3 d = separation(bump_centre_[b] + bu, load3(x, i), shifts_[bump_image_[k]]);
      const double rsum = R[i] + bump_radius_, dist2 = d.squaredNorm();
      if (dist2 >= rsum * rsum) continue;
      ContactGeometry g;
      const ContactFrame f = sphere_frame(d, dist2, rsum);
      g.n = f.n, g.overlap = f.alpha, g.dt = 0.0;
      g.v = load3(v, i) - bv;
      if (rotation_) add_rolling(g.v, R[i], load3(w, i), g.n);
      g.m_eff = mass[i];
      g.r_eff = R[i] * bump_radius_ / rsum;
      out.push_back({ContactEvent::bump, i, b, d, result(law_of(mat[i], bm), g, bump_hist_[k])});
    }
  }

  const int nw = static_cast<int>(model_.walls.size());
  for (int wi = 0; wi < nw; ++wi) {
    const PlaneWall& wall = model_.walls[wi];
    const Vec3 p0 = wall.point + wall.motion.displacement(t), wv = wall.motion.velocity(t);
    for (int i = 0; i < n; ++i) {
      const ContactFrame f = plane_frame(load3(x, i), R[i], p0, wall.normal);
      if (f.alpha <= 0) continue;
      ContactGeometry g;
      g.n = f.n, g.overlap = f.alpha, g.dt = 0.0;
      g.v = load3(v, i) - wv;
      if (rotation_) add_rolling(g.v, R[i], load3(w, i), g.n);
      g.m_eff = mass[i];
      g.r_eff = R[i];
      out.push_back({ContactEvent::wall, i, wi, f.n * f.dist,
                     result(law_of(mat[i], wall.material), g, wall_hist_[static_cast<std::size_t>(i) * nw + wi])});
    }
  }
  return out;
}

}  // namespace sievedem
