// The candidate contacts of CvodeIntegrator (cvode/impl.hpp): one per neighbour-list pair, bump
// pair and particle × plane wall, with its frozen mode, its slot of the tangential force and its
// scales; built from ForceField's lists and histories, and the histories written back.
#include "integrate/cvode/impl.hpp"

#include <algorithm>
#include <cstring>
#include <unordered_map>

#include "integrate/fixed_step.hpp"  // walton_contact_time

namespace sievedem {

namespace {

constexpr double kOverlapScale = 1e-3;  // L = 1e-3 × the smallest diameter
constexpr int kMinSlots = 8;

// Stable key of a contact across rebuilds and removals: the kind in the two top bits.
inline uint64_t tagged(ContactEvent::Kind kind, uint64_t key) {
  return key | (static_cast<uint64_t>(kind) << 62);
}

}  // namespace

void CvodeIntegrator::Impl::boundaries_at(double t) const {
  if (t == motion_t) return;
  const auto& walls = model().walls;
  wall_point.resize(walls.size());
  wall_velocity.resize(walls.size());
  for (std::size_t w = 0; w < walls.size(); ++w) {
    const bool moving = walls[w].motion.moving();
    wall_point[w] = walls[w].point + (moving ? walls[w].motion.displacement(t) : Vec3::Zero());
    wall_velocity[w] = moving ? walls[w].motion.velocity(t) : Vec3::Zero();
  }
  if (model().sieve) {
    sieve_shift = model().sieve->motion.displacement(t);
    sieve_velocity = model().sieve->motion.velocity(t);
  }
  motion_t = t;
}

// The contact's scales from its normal approach speed w (m/s) when it starts: α_s = w·√(m*/K1)
// (the loading peak of a free impact at speed w), v_s = the relative speed. Floored at 1e-3 of
// the scene speed V_s, so that a grazing start does not make every noise level zero.
void CvodeIntegrator::Impl::start_scales(Contact& c, double w, double speed) const {
  const double floor = 1e-3 * scene_speed;
  c.len_scale = std::max(w, floor) * std::sqrt(c.mstar / c.law->normal.k1);
  c.vel_scale = std::max(speed, floor);
}

// ---- slots ----
int CvodeIntegrator::Impl::take_slot() {
  if (free_slots.empty()) grow_pool();
  const int s = free_slots.back();
  free_slots.pop_back();
  store3(slot_ptr(z.data(), s), 0, Vec3::Zero());
  return s;
}

void CvodeIntegrator::Impl::give_slot(Contact& c) {
  if (c.slot < 0) return;
  store3(slot_ptr(z.data(), c.slot), 0, Vec3::Zero());
  free_slots.push_back(c.slot);
  c.slot = -1;
}

void CvodeIntegrator::Impl::grow_pool() {
  const int old = capacity;
  capacity = std::max(kMinSlots, 2 * capacity);
  z.resize(len(), 0.0);  // slots are last: the particle part is unchanged
  acc.resize(len(), 0.0);
  for (int s = capacity - 1; s >= old; --s) free_slots.push_back(s);
}

// ---- contact lists ----
CvodeIntegrator::Impl::Contact CvodeIntegrator::Impl::make_contact(ContactEvent::Kind kind, int i, int j, uint64_t key, uint8_t image) const {
  const Particles& p = parts();
  const Model& m = model();
  Contact c;
  c.kind = kind;
  c.i = i;
  c.j = j;
  c.key = tagged(kind, key);
  c.image = image;
  double mstar, dmin;
  if (kind == ContactEvent::pair) {
    c.law = &m.law(p.material[i], p.material[j]);
    mstar = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
    dmin = 2 * std::min(p.radius[i], p.radius[j]);
  } else if (kind == ContactEvent::bump) {
    c.law = &m.law(p.material[i], m.sieve->material);
    mstar = p.mass[i];
    dmin = 2 * p.radius[i];  // the flowing sphere's diameter, not the bump's (force_field.cpp)
  } else {
    c.law = &m.law(p.material[i], m.walls[j].material);
    mstar = p.mass[i];
    dmin = 2 * p.radius[i];
  }
  c.contact_time = walton_contact_time(c.law->normal.k1, c.law->normal.k2, mstar);
  c.d_min = dmin;
  c.mstar = mstar;
  start_scales(c, scene_speed, scene_speed);  // until it starts: the scene speed
  return c;
}

// New candidate list from ForceField' lists, keeping the modes of contacts already known (by
// key); unknown ones take ForceField' history (restart) and are classified from the state.
void CvodeIntegrator::Impl::build_contacts(double t, const std::vector<double>& old_slots) {
  std::unordered_map<uint64_t, std::size_t> old_index;
  old_index.reserve(contacts.size());
  for (std::size_t k = 0; k < contacts.size(); ++k) old_index[contacts[k].key] = k;
  std::vector<Contact> old = std::move(contacts);
  contacts.clear();
  const int nw = static_cast<int>(model().walls.size());
  const auto& id = parts().id;
  const auto& pairs = dyn->pairs();
  const auto& bumps = dyn->bumps();
  for (std::size_t k = 0; k < pairs.size(); ++k)
    contacts.push_back(make_contact(ContactEvent::pair, pairs[k].i, pairs[k].j, pairs[k].key, dyn->pair_images()[k]));
  n_pairs = contacts.size();
  for (std::size_t k = 0; k < bumps.size(); ++k)
    contacts.push_back(make_contact(ContactEvent::bump, bumps[k].i, bumps[k].j, bumps[k].key, dyn->bump_images()[k]));
  n_bumps = contacts.size() - n_pairs;
  for (int i = 0; i < n; ++i)
    for (int w = 0; w < nw; ++w)
      contacts.push_back(make_contact(ContactEvent::wall, i, w, pair_key(id[i], w)));

  // Slots: start afresh, carrying the stored forces of known contacts.
  free_slots.clear();
  for (int s = capacity - 1; s >= 0; --s) free_slots.push_back(s);
  std::fill(z.begin() + 9 * n, z.end(), 0.0);
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    Contact& c = contacts[k];
    auto it = old_index.find(c.key);
    if (it != old_index.end()) {
      const Contact& o = old[it->second];
      c.branch = o.branch;
      c.alpha_max = o.alpha_max;
      c.sliding = o.sliding;
      c.t_star = o.t_star;
      c.s_ref = o.s_ref;
      c.len_scale = o.len_scale;
      c.vel_scale = o.vel_scale;
      c.masked = o.masked;
      if (o.slot >= 0) {
        c.slot = take_slot();
        store3(slot_ptr(z.data(), c.slot), 0, Vec3(old_slots[3 * o.slot], old_slots[3 * o.slot + 1], old_slots[3 * o.slot + 2]));
      }
      continue;
    }
    if (c.kind == ContactEvent::pair) classify(c, t, dyn->pair_history()[k]);
    else if (c.kind == ContactEvent::bump) classify(c, t, dyn->bump_history()[k - n_pairs]);
    else classify(c, t, dyn->wall_history()[static_cast<std::size_t>(c.i) * nw + c.j]);
    // A new candidate has fired nothing: mask only what starts within its noise of zero (CVODE
    // cannot see a crossing from zero), until it has moved away.
    if (set.events) {
      double g[kRoots];
      contact_roots(c, t, z.data(), g);
      c.masked = 0;
      for (int r = 0; r < kRoots; ++r)
        if (g[r] <= root_noise(c, r)) c.masked |= 1u << r;
    }
  }
}

// Whether ForceField' lists hold exactly the candidates of `contacts`, in order.
bool CvodeIntegrator::Impl::same_candidates() const {
  const auto& pr = dyn->pairs();
  const auto& bp = dyn->bumps();
  if (pr.size() != n_pairs || bp.size() != n_bumps) return false;
  for (std::size_t k = 0; k < n_pairs; ++k)
    if (tagged(ContactEvent::pair, pr[k].key) != contacts[k].key || pr[k].i != contacts[k].i || pr[k].j != contacts[k].j) return false;
  for (std::size_t k = 0; k < n_bumps; ++k)
    if (tagged(ContactEvent::bump, bp[k].key) != contacts[n_pairs + k].key || bp[k].i != contacts[n_pairs + k].i) return false;
  return true;
}

// Initial mode of a contact from the state and a stored history.
void CvodeIntegrator::Impl::classify(Contact& c, double t, const ContactHistory& h) {
  const Geometry g = geometry(c, t, z.data());
  c.alpha_max = h.touching ? h.alpha_max : 0.0;
  const NormalBranch from = NormalBranch::separated;
  c.branch = decide_branch(c.law->normal, g.alpha, g.alpha_dot, c.alpha_max);
  if (c.branch == NormalBranch::separated) return;
  start_scales(c, std::abs(g.alpha_dot), g.vrel.norm());
  if (c.alpha_max > 0) c.len_scale = std::max(c.len_scale, c.alpha_max);
  if (!h.touching) started.push_back({c.kind, c.i, c.j});
  if (c.law->tangential_model == TangentialModel::walton_braun) {
    c.slot = take_slot();
    const Vec3 f = h.touching ? Vec3(h.tangential.force - h.tangential.force.dot(g.n) * g.n) : Vec3::Zero();
    store3(slot_ptr(z.data(), c.slot), 0, f);
    c.t_star = h.touching ? h.tangential.t_star : 0.0;
    c.s_ref = h.touching ? h.tangential.slip_dir : Vec3::Zero();
    double N, Ndot;
    normal(c, g, N, Ndot);
    c.sliding = set.events && N > 0.0 &&
                decide_sliding(c.law->tangential, N, Ndot, g.n, g.ndot, g.vrel, f, c.t_star, set.rtol);
  }
  note(t, c, -1, from, false);
}

void CvodeIntegrator::Impl::note(double t, const Contact& c, int root, NormalBranch from, bool late) {
  if (logging) log.push_back({t, {c.kind, c.i, c.j}, root, from, c.branch, c.sliding, late});
}

// ---- (re)building everything from ForceField and the State ----
// The solver from the state at t: the vector, the contact table (old_slots: the previous table's
// tangential springs, by key), a fresh CVODE at order 1 and its masks. setup() computes the scales
// from the state; resume() has restored them first (recompute_scales false).
void CvodeIntegrator::Impl::start_solver(const State& s, double t, const std::vector<double>& old_slots,
                                         bool recompute_scales) {
  n = static_cast<int>(s.size());
  if (dyn->model().needs_rotation()) capacity = std::max(capacity, kMinSlots);  // μ = 0: no slots
  z.assign(len(), 0.0);
  acc.assign(len(), 0.0);
  xref.assign(3 * n, 0.0);  // z's positions: displacements from local origins (solver.cpp)
  for (int k = 0; k < 3 * n; ++k) set_origin(k, s.data()[k]);
  std::copy(s.data().begin() + 3 * n, s.data().begin() + 9 * n, z.begin() + 3 * n);
  t_cur = t;
  if (recompute_scales) scales();  // from the state: the scene speed
  build_contacts(t, old_slots);
  if (capacity > 0 && 2 * (capacity - static_cast<int>(free_slots.size())) > capacity) grow_pool();  // room to grow
  rhs(t, z.data(), acc.data());
  ++ctr.force_evaluations;
  ++cc.pool_resizes;
  create_solver(t);
  update_masks(t, true);
  write_histories(t);
  rebuilds_seen = dyn->rebuilds();
  ready = true;
  stale = false;
}

void CvodeIntegrator::Impl::setup(State& s, double t) {
  for (const ContactLaw& law : dyn->model().laws)
    if (!cvode_supports(law))
      throw std::invalid_argument("CvodeIntegrator: only the Walton normal laws with walton_braun or no tangential law");
  std::vector<double> old_slots;
  if (ready) old_slots.assign(z.begin() + 9 * n, z.end());
  if (dyn->rebuilds() == 0) {
    dyn->rebuild_neighbors(s, t);
    ++ctr.neighbor_rebuilds;
  }
  start_solver(s, t, old_slots, true);
  t_mark = t_anchor = t;
  steps_mark = ctr.steps;
  short_steps = 0;
  t_event = t;
  retries = 0;
  retry_cap = HUGE_VAL;
  last_event_contact = -1;
}

// Scales of the error weights (solver.cpp). V_s, the scene speed, is frame-independent: the
// largest relative speed in the initial state (the spread of the particle velocities, and each
// particle against each plane wall), the boundaries' velocity amplitudes and √(g·d_min); the
// natural V = L√(K1/m*) when all of these are zero. The overlap scale is
// L = min(1e-3·d_min, V_s·√(m*_min/K1_max)): the impact overlap α = v√(m*/K1) of the stiffest,
// lightest pair at the scene speed, where that is below 1e-3 d (a glass sphere of 4 mm at
// K1 = 1e9 N/m overlaps 2.7e-7 m at 1 m/s, 15× less than 1e-3 d), so that positions and hence
// overlaps are held to (rtol + atol)·L ≤ (rtol + atol)·α.
void CvodeIntegrator::Impl::scales() {
  const Particles& p = parts();
  const Model& m = model();
  const double rmin = p.min_radius();
  const std::size_t k = std::min_element(p.mass.begin(), p.mass.end()) - p.mass.begin();
  const ContactLaw& law = m.law(p.material[k], p.material[k]);
  const double mstar = 0.5 * p.mass[k];
  double k1_max = 0;
  for (const ContactLaw& l : m.laws) k1_max = std::max(k1_max, l.normal.k1);
  // Scene speed V_s.
  double vs = 0;
  if (n > 0) {
    Vec3 lo = load3(z.data() + 3 * n, 0), hi = lo;
    for (int i = 1; i < n; ++i) {
      lo = lo.cwiseMin(load3(z.data() + 3 * n, i));
      hi = hi.cwiseMax(load3(z.data() + 3 * n, i));
    }
    vs = (hi - lo).norm();
    for (std::size_t w = 0; w < m.walls.size(); ++w) {
      const Vec3 amp(m.walls[w].motion.velocity_amplitude[0], m.walls[w].motion.velocity_amplitude[1],
                     m.walls[w].motion.velocity_amplitude[2]);
      vs = std::max(vs, amp.norm());
      for (int i = 0; i < n; ++i) vs = std::max(vs, (load3(z.data() + 3 * n, i) - m.walls[w].motion.velocity(t_cur)).norm());
    }
    if (m.sieve) {
      const auto& a = m.sieve->motion.velocity_amplitude;
      vs = std::max(vs, std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]));
    }
    if (m.gravity) vs = std::max(vs, std::sqrt(m.gravity->norm() * 2.0 * rmin));
  }
  double x_max = 0;
  for (int k3 = 0; k3 < 3 * n; ++k3) x_max = std::max(x_max, std::abs(xref[k3] + z[k3]));
  position_noise = kPositionRoundoffUlps * DBL_EPSILON * x_max;
  length_scale = kOverlapScale * 2.0 * rmin;
  if (vs > 0 && k1_max > 0) length_scale = std::min(length_scale, vs * std::sqrt(mstar / k1_max));
  velocity_scale = length_scale * std::sqrt(law.normal.k1 / mstar);
  scene_speed = vs > 0 ? vs : velocity_scale;
  omega_scale = velocity_scale / rmin;
  force_scale = law.normal.k1 * length_scale;
  tc_min = HUGE_VAL;
  for (const ContactLaw& l : m.laws) tc_min = std::min(tc_min, walton_contact_time(l.normal.k1, l.normal.k2, mstar));
}

// ---- histories back into ForceField (same keys), for checkpoints and diagnostics ----
void CvodeIntegrator::Impl::write_histories(double t) {
  const int nw = static_cast<int>(model().walls.size());
  std::vector<uint64_t> pk(n_pairs), bk(n_bumps);
  std::vector<ContactHistory> ph(n_pairs), bh(n_bumps), wh(static_cast<std::size_t>(n) * nw);
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const Contact& c = contacts[k];
    ContactHistory h;
    if (c.branch != NormalBranch::separated) {
      const Geometry g = geometry(c, t, z.data());
      h.touching = true;
      h.alpha_max = c.branch == NormalBranch::loading ? std::max(g.alpha, c.alpha_max) : c.alpha_max;
      h.tangential.t_star = c.t_star;
      h.tangential.slip_dir = c.s_ref;
      double N, Ndot;
      normal(c, g, N, Ndot);
      if (tangential_active(c, N)) h.tangential.force = tangential(c, g, N, Ndot, z.data()).force;
    }
    if (k < n_pairs) pk[k] = dyn->pairs()[k].key, ph[k] = h;
    else if (k < n_pairs + n_bumps) bk[k - n_pairs] = dyn->bumps()[k - n_pairs].key, bh[k - n_pairs] = h;
    else wh[static_cast<std::size_t>(c.i) * nw + c.j] = h;
  }
  dyn->restore_histories(pk, ph, bk, bh, wh);
}

}  // namespace sievedem
