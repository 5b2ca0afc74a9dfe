#include "integrate/dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sievedem {

namespace {

// Carries histories from an old sorted list into a new sorted list (linear merge by key).
template <class KeyOf>
std::vector<ContactHistory> carry_histories(std::size_t n_new, KeyOf new_key, std::size_t n_old,
                                            const std::vector<uint64_t>& old_keys,
                                            const std::vector<ContactHistory>& old_hist) {
  std::vector<ContactHistory> out(n_new);
  std::size_t o = 0;
  for (std::size_t k = 0; k < n_new; ++k) {
    const uint64_t key = new_key(k);
    while (o < n_old && old_keys[o] < key) ++o;
    if (o < n_old && old_keys[o] == key) out[k] = old_hist[o];
  }
  return out;
}

std::vector<uint64_t> keys_of(const std::vector<IndexPair>& v) {
  std::vector<uint64_t> k(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) k[i] = v[i].key;
  return k;
}

inline Vec3 load3(const double* a, int i) { return Vec3(a[3 * i], a[3 * i + 1], a[3 * i + 2]); }
inline void add3(double* a, int i, const Vec3& v) {
  a[3 * i] += v[0];
  a[3 * i + 1] += v[1];
  a[3 * i + 2] += v[2];
}

}  // namespace

Dynamics::Dynamics(Model model, Particles particles, NeighborSettings neighbors)
    : model_(std::move(model)), particles_(std::move(particles)), settings_(neighbors) {
  if (model_.laws.empty()) model_.build_laws();
  rotation_ = model_.needs_rotation();
  skin_ = settings_.skin > 0 ? settings_.skin : 0.2 * particles_.min_radius();
  if (model_.sieve) {
    bump_centre_ = model_.sieve->centres();
    bump_radius_ = 0.5 * model_.sieve->bump_diameter;
    bump_margin_ = model_.sieve->motion.max_excursion();
  }
  wall_hist_.assign(particles_.size() * model_.walls.size(), ContactHistory{});
}

void Dynamics::build_lists(const State& s) {
  auto fresh = settings_.brute_force ? brute_force_pairs(s, particles_, model_.box, skin_)
                                     : cell_list_pairs(s, particles_, model_.box, skin_);
  pair_hist_ = carry_histories(
      fresh.size(), [&](std::size_t k) { return fresh[k].key; }, pairs_.size(), keys_of(pairs_),
      pair_hist_);
  pairs_ = std::move(fresh);
  if (!bump_centre_.empty()) {
    auto fb = bump_pairs(s, particles_, model_.box, bump_centre_, bump_radius_,
                         skin_ + bump_margin_);
    bump_hist_ = carry_histories(
        fb.size(), [&](std::size_t k) { return fb[k].key; }, bump_pairs_.size(),
        keys_of(bump_pairs_), bump_hist_);
    bump_pairs_ = std::move(fb);
  }
}

void Dynamics::rebuild_neighbors(State& s, double t) {
  const int n = static_cast<int>(s.size());
  for (int i = 0; i < n; ++i) model_.box.wrap(s.pos_ptr() + 3 * i);
  build_lists(s);
  x_at_build_.assign(s.pos_ptr(), s.pos_ptr() + 3 * n);
  last_build_t_ = t;
  ++rebuilds_;
}

void Dynamics::restore_neighbors(const State& s, const std::vector<double>& x_at_build, double t_build) {
  State at_build = s;
  std::copy(x_at_build.begin(), x_at_build.end(), at_build.pos_ptr());
  build_lists(at_build);
  x_at_build_ = x_at_build;
  last_build_t_ = t_build;
}

void Dynamics::set_radii(State& s, const std::vector<double>& radius, double t) {
  particles_.radius = radius;
  rebuild_neighbors(s, t);
}

bool Dynamics::maintain_neighbors(State& s, double t, double dt) {
  const int n = static_cast<int>(s.size());
  if (x_at_build_.size() != static_cast<std::size_t>(3 * n)) {
    rebuild_neighbors(s, t);
    return true;
  }
  bool rebuild = false;
  if (settings_.rule == NeighborRule::safe) {
    // Two particles approach by at most twice the largest displacement; a bump moves with the
    // mesh, whose whole excursion is already in the bump list's margin.
    const double limit = 0.25 * skin_ * skin_;
    const double* x = s.pos_ptr();
    for (int k = 0; k < 3 * n && !rebuild; k += 3) {
      const double dx = x[k] - x_at_build_[k], dy = x[k + 1] - x_at_build_[k + 1],
                   dz = x[k + 2] - x_at_build_[k + 2];
      rebuild = dx * dx + dy * dy + dz * dz > limit;
    }
  } else {
    // Thesis eq. 2-6-4: dtup = search/(2·vmax), vmax the rms deviatoric speed, at most 200·dt.
    // Not safe: the fastest particle outruns the rms one; kept to measure what it costs.
    const auto v = s.vel();
    double vmax = 0.0;
    if (n > 0) {
      const Vec3 mean = v.rowwise().mean();
      vmax = std::sqrt((v.colwise() - mean).squaredNorm() / n);
    }
    const double dtup = std::min(vmax > 0 ? skin_ / (2.0 * vmax) : HUGE_VAL, 200.0 * dt);
    rebuild = t - last_build_t_ >= dtup * (1.0 - 1e-12);
  }
  if (rebuild) rebuild_neighbors(s, t);
  return rebuild;
}

void Dynamics::evaluate(double t, double t_mid, double dt_inc, const State& s, Forces& out,
                        EvaluationStats* stats) {
  const int n = static_cast<int>(s.size());
  out.force.assign(3 * n, 0.0);
  out.torque.assign(3 * n, 0.0);
  double* F = out.force.data();
  double* T = out.torque.data();
  const double* x = s.pos_ptr();
  const double* v = s.vel_ptr();
  const double* w = s.omega_ptr();
  const auto& R = particles_.radius;
  const auto& mat = particles_.material;
  const PeriodicBox& box = model_.box;
  if (stats) *stats = EvaluationStats{};

  auto note = [&](const ContactResult& r, double alpha, double dmin, ContactEvent ev) {
    if (!stats) return;
    if (r.started) stats->started.push_back(ev);
    if (alpha > 0) {
      ++stats->contacts;
      stats->elastic_energy += r.elastic_energy;
      if (alpha / dmin > stats->max_overlap_ratio) {
        stats->max_overlap_ratio = alpha / dmin;
        stats->max_overlap_particle = ev.i;
      }
    }
  };

  // Sphere–sphere contacts (half list: each pair once, equal and opposite forces).
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const int i = pairs_[k].i, j = pairs_[k].j;
    Vec3 d = load3(x, j) - load3(x, i);
    box.min_image(d);
    const double dist2 = d.squaredNorm();
    const double rsum = R[i] + R[j];
    ContactHistory& h = pair_hist_[k];
    if (dist2 >= rsum * rsum) {
      if (h.touching) h = ContactHistory{};
      continue;
    }
    const double dist = std::sqrt(dist2);
    const Vec3 nrm = d / dist;
    const double alpha = rsum - dist;
    Vec3 vrel = load3(v, i) - load3(v, j);
    if (rotation_) vrel += (R[i] * load3(w, i) + R[j] * load3(w, j)).cross(nrm);
    const ContactResult r = evaluate_contact(model_.law(mat[i], mat[j]), nrm, alpha, vrel * dt_inc, h);
    add3(F, i, r.force);
    add3(F, j, -r.force);
    if (rotation_) {
      const Vec3 tq = nrm.cross(r.tangential);
      add3(T, i, R[i] * tq);
      add3(T, j, R[j] * tq);
    }
    note(r, alpha, 2 * std::min(R[i], R[j]), {ContactEvent::pair, i, j});
  }

  // Sphere–bump contacts (the sieve mesh: fixed spheres moving with the floor).
  if (!bump_pairs_.empty()) {
    const SieveMesh& sv = *model_.sieve;
    const Vec3 u = sv.motion.displacement(t);
    const Vec3 vb = sv.motion.velocity(t_mid);
    for (std::size_t k = 0; k < bump_pairs_.size(); ++k) {
      const int i = bump_pairs_[k].i, b = bump_pairs_[k].j;
      Vec3 d = bump_centre_[b] + u - load3(x, i);
      box.min_image(d);
      const double rsum = R[i] + bump_radius_;
      const double dist2 = d.squaredNorm();
      ContactHistory& h = bump_hist_[k];
      if (dist2 >= rsum * rsum) {
        if (h.touching) h = ContactHistory{};
        continue;
      }
      const double dist = std::sqrt(dist2);
      const Vec3 nrm = d / dist;
      const double alpha = rsum - dist;
      Vec3 vrel = load3(v, i) - vb;
      if (rotation_) vrel += R[i] * load3(w, i).cross(nrm);
      const ContactResult r = evaluate_contact(model_.law(mat[i], sv.material), nrm, alpha, vrel * dt_inc, h);
      add3(F, i, r.force);
      if (rotation_) add3(T, i, R[i] * nrm.cross(r.tangential));
      note(r, alpha, 2 * std::min(R[i], bump_radius_), {ContactEvent::bump, i, b});
    }
  }

  // Sphere–plane contacts.
  const int nw = static_cast<int>(model_.walls.size());
  for (int wi = 0; wi < nw; ++wi) {
    const PlaneWall& wall = model_.walls[wi];
    const Vec3 p0 = wall.point + wall.motion.displacement(t);
    const Vec3 vw = wall.motion.velocity(t_mid);
    const Vec3 nrm = -wall.normal;  // from the particle towards the wall
    for (int i = 0; i < n; ++i) {
      ContactHistory& h = wall_hist_[static_cast<std::size_t>(i) * nw + wi];
      const double alpha = R[i] - (load3(x, i) - p0).dot(wall.normal);
      if (alpha <= 0) {
        if (h.touching) h = ContactHistory{};
        continue;
      }
      Vec3 vrel = load3(v, i) - vw;
      if (rotation_) vrel += R[i] * load3(w, i).cross(nrm);
      const ContactResult r = evaluate_contact(model_.law(mat[i], wall.material), nrm, alpha, vrel * dt_inc, h);
      add3(F, i, r.force);
      if (rotation_) add3(T, i, R[i] * nrm.cross(r.tangential));
      note(r, alpha, 2 * R[i], {ContactEvent::wall, i, wi});
    }
  }

  if (model_.gravity) {
    const Vec3 g = *model_.gravity;
    for (int i = 0; i < n; ++i) add3(F, i, particles_.mass[i] * g);
  }
}

void Dynamics::remove_particle(State& s, std::size_t k) {
  const std::size_t nw = model_.walls.size();
  if (nw > 0) wall_hist_.erase(wall_hist_.begin() + k * nw, wall_hist_.begin() + (k + 1) * nw);
  s.remove(k);
  particles_.remove(k);
  // Indices above k shift down; keys (ids) do not, so a rebuild carries every history over.
  rebuild_neighbors(s, last_build_t_);
}

void Dynamics::restore_histories(const std::vector<uint64_t>& pk, const std::vector<ContactHistory>& ph,
                                 const std::vector<uint64_t>& bk, const std::vector<ContactHistory>& bh,
                                 const std::vector<ContactHistory>& wh) {
  pair_hist_ = carry_histories(
      pairs_.size(), [&](std::size_t k) { return pairs_[k].key; }, pk.size(), pk, ph);
  bump_hist_ = carry_histories(
      bump_pairs_.size(), [&](std::size_t k) { return bump_pairs_[k].key; }, bk.size(), bk, bh);
  if (wh.size() == wall_hist_.size()) wall_hist_ = wh;
}

double kinetic_energy(const State& s, const Particles& p) {
  double e = 0;
  const auto v = s.vel();
  for (std::size_t i = 0; i < s.size(); ++i) e += 0.5 * p.mass[i] * v.col(i).squaredNorm();
  return e;
}

double rotational_energy(const State& s, const Particles& p) {
  double e = 0;
  const auto w = s.omega();
  for (std::size_t i = 0; i < s.size(); ++i) e += 0.5 / p.inv_inertia[i] * w.col(i).squaredNorm();
  return e;
}

}  // namespace sievedem
