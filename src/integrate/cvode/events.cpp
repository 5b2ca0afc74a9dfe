// The switches of the piecewise force law as CVODE roots (cvode/impl.hpp).
//
// With events (`[integrator] events = true`) every candidate contact (neighbour-list pair, bump
// pair, particle × plane wall) has a frozen mode and five root functions, each positive while the
// mode holds, reported only when it decreases through zero (CVodeSetRootDirection −1):
//   g0  separated: −α (contact starts);  touching: α (contact ends, history cleared)
//   g1  loading: α̇ (end of loading: α_max := α);  unloading: α_max − α (reloading past α_max)
//   g2  unloading: α − α0 (the unloading force reaches zero);  released: α0 − α (recompression)
//   g3  stick: μN − |F| (gross sliding starts);  slide: m = F̂·(−K_t v_t) − μṄ (sliding ends)
//   g4  v_t·ŝ_ref (the slip reverses: T* := T, thesis eq. 2-2-5); ŝ_ref is the slip direction at
//       the start of the current step (in one dimension: v_t passing through zero)
// The right-hand side is a pure function of (t, z) and the frozen modes. At a root the modes and
// histories change, the stored forces are edited (a new slot starts at zero, a released contact's
// force is zero), the histories are written back into ForceField (same keys), and CVodeReInit
// restarts the method (at order 1).
// Masks and noise (issue 14). Only the root that fired is masked (returns +1: it is at zero after
// its switch and CVODE sees no crossing from zero), until it has moved away by its noise level ε;
// a new candidate masks what starts within ε of zero. Every other root stays armed however small
// it is: the release root g2 starts at e²·α_max, below any sensible ε when e² < rtol. At each step
// end a root found below its threshold is switched there ("late event", counted): −ε, except the
// ends of the normal branches (α < 0 while touching, α < α0 while unloading), whose threshold is 0
// because beyond them the frozen formula is an attractive force — a branch is never continued past
// its end (+ε once the steps have stalled short of it, stuck_at_end()). ε is per contact: (rtol + atol) × the contact's own scale, α_s = w·√(m*/K1) from its
// approach speed w at the start, α_max once loading has ended, v_s its relative speed, K1·α_s for
// forces, floored by what the error weights resolve (tol·L, rtol·V_s + atol·V, tol·K1·L). A stick
// root that reaches the cap where sliding would not go on (m < 0) is masked without a switch (the
// stored force over the cap already acts as μN·F̂; stick → slide → stick at every step stalled).
//
// Without events (`events = false`) CVODE integrates across the kinks: the RHS decides the mode
// from the state — walton_normal(α, α_max) with α_max the history of the last accepted step, and
// stick/slide from the stored force against μN — and changes no history. After each accepted
// step the histories are updated from the state at its end (α_max := walton_normal's, cleared on
// separation; slip reversal from the sign of v_t·ŝ_ref, then CVodeReInit as the RHS jumps; a new
// touching frictional contact gets a slot and CVodeReInit; a released contact's stored force is
// zeroed, μN = 0, also with CVodeReInit). A contact that starts inside a step has
// no tangential force until the end of that step, and a peak of α between two step ends is lost.
#include "integrate/cvode/impl.hpp"

#include <algorithm>

namespace sievedem {

namespace {

// Slip reversal, eq. 2-2-5: T* := T, kept as τ* = T/(μN) within ±1 (walton_braun()).
inline double star_ratio(double t, double mu_n) { return mu_n > 0.0 ? std::clamp(t / mu_n, -1.0, 1.0) : 0.0; }

}  // namespace

// ---- root functions: true values, each positive while its mode holds ----
void CvodeIntegrator::Impl::contact_roots(const Contact& c, double t, const double* zz, double* gk) const {
  const Geometry geo = geometry(c, t, zz);
  gk[1] = gk[2] = gk[3] = gk[4] = 1.0;  // unused in this mode
  if (c.branch == NormalBranch::separated) {
    gk[0] = -geo.alpha;
    return;
  }
  gk[0] = geo.alpha;
  const double a0 = residual_overlap(c.law->normal, c.alpha_max);
  switch (c.branch) {
    case NormalBranch::loading: gk[1] = geo.alpha_dot; break;
    case NormalBranch::unloading: gk[1] = c.alpha_max - geo.alpha; gk[2] = geo.alpha - a0; break;
    case NormalBranch::released: gk[2] = a0 - geo.alpha; break;
    default: break;
  }
  double N, Ndot;
  normal(c, geo, N, Ndot);
  if (!tangential_active(c, N)) return;
  const TangentialRate tr = tangential(c, geo, N, Ndot, zz);
  gk[3] = c.sliding ? tr.slide_margin : c.law->tangential.mu * N - tr.stored_norm;
  if (c.s_ref.squaredNorm() > 0.0) gk[4] = (geo.vrel - geo.vrel.dot(geo.n) * geo.n).dot(c.s_ref);
}

void CvodeIntegrator::Impl::root_values(double t, const double* zz, double* g) const {
  for (std::size_t k = 0; k < contacts.size(); ++k) contact_roots(contacts[k], t, zz, g + kRoots * k);
}

// Noise level of root r of contact c: (rtol + atol) times the contact's own scale of that
// quantity (above). Positions are held to (rtol + atol)·L with L ≤ α_s (scales()), so an
// overlap-type root is known to about tol·α_s; the release root starts at e²·α_max, which is
// below tol·α_s for e² < tol, and must therefore never be masked for being small (only the root
// that fired is masked, switch_contact()).
// The contact's own scales are floored by what the error weights resolve at all (scales()):
// positions to tol·L, velocities to rtol·V_s + atol·V, stored forces to tol·K1·L; below that a
// root's sign is integration noise (at the start of a frictional contact μN is below it, and a
// smaller threshold made stick and slide alternate at every step).
double CvodeIntegrator::Impl::root_noise(const Contact& c, int r) const {
  const double tol = set.rtol + set.atol;
  const double len = std::max(tol * std::max(c.len_scale, length_scale), position_noise);
  const double vel = std::max(tol * c.vel_scale, set.rtol * scene_speed + set.atol * velocity_scale);
  // Stick root μN − |F|: the noise of μN at the overlap scale, floored by the stored force's.
  const double force = tol * std::max(std::max(c.law->tangential.mu, 1e-3) * c.law->normal.k1 * c.len_scale, force_scale);
  switch (r) {
    case 0: return len;
    case 1: return c.branch == NormalBranch::loading ? vel : len;
    case 2: return len;
    case 3: return c.sliding ? force / c.contact_time : force;
    default: return vel;
  }
}

// ---- the true root values at t (masks are per contact, switch_contact()) ----
void CvodeIntegrator::Impl::update_masks(double t, bool) {
  if (!set.events) return;
  const std::size_t nr = kRoots * contacts.size();
  gtrue.resize(nr);
  root_values(t, z.data(), gtrue.data());
}

// ---- switches ----
void CvodeIntegrator::Impl::switch_contact(Contact& c, const bool fired[kRoots], double t, bool late) {
  const Geometry g = geometry(c, t, z.data());
  const NormalBranch b0 = c.branch;
  const WaltonNormalLaw& nl = c.law->normal;
  const bool frictional = c.law->tangential_model == TangentialModel::walton_braun;
  int root = -1;
  if (fired[0]) {
    root = 0;
    if (b0 == NormalBranch::separated) {  // contact starts (loading from α_max = 0)
      c.branch = NormalBranch::loading;
      c.alpha_max = 0.0;
      c.sliding = false;
      c.t_star = 0.0;
      start_scales(c, g.alpha_dot, g.vrel.norm());
      const Vec3 vt = g.vrel - g.vrel.dot(g.n) * g.n;
      c.s_ref = vt.norm() > root_noise(c, 4) ? Vec3(vt.normalized()) : Vec3::Zero();
      if (frictional) c.slot = take_slot();
      started.push_back({c.kind, c.i, c.j});
      t_anchor = t;
    } else {  // contact ends: history cleared
      c.branch = NormalBranch::separated;
      c.alpha_max = 0.0;
      c.sliding = false;
      c.t_star = 0.0;
      c.s_ref = Vec3::Zero();
      give_slot(c);
    }
  } else if (fired[2]) {
    root = 2;
    if (b0 == NormalBranch::unloading) {
      if (nl.model == NormalModel::walton_thesis_reset) {
        c.branch = NormalBranch::loading;  // thesis: α0 reset, the loading line from here
        c.alpha_max = 0.0;
      } else {
        c.branch = NormalBranch::released;  // no normal force: no tangential force either
        if (c.slot >= 0) store3(slot_ptr(z.data(), c.slot), 0, Vec3::Zero());
        c.sliding = false;
      }
    } else if (b0 == NormalBranch::released) {
      c.branch = NormalBranch::unloading;
    }
  } else if (fired[1]) {
    root = 1;
    if (b0 == NormalBranch::loading) {
      c.branch = NormalBranch::unloading;
      c.alpha_max = g.alpha;
      if (g.alpha > 0) c.len_scale = g.alpha;  // the overlap scale is now known: α_max
    } else if (b0 == NormalBranch::unloading) {
      c.branch = NormalBranch::loading;
    }
  }
  const bool touching = c.branch == NormalBranch::loading || c.branch == NormalBranch::unloading;
  if (c.slot >= 0 && touching && !(fired[0] && b0 == NormalBranch::separated) && (fired[3] || fired[4])) {
    double N, Ndot;
    normal(c, g, N, Ndot);
    const TangentialRate tr = tangential(c, g, N, Ndot, z.data());
    double* fs = slot_ptr(z.data(), c.slot);
    if (fired[4]) {
      root = 4;
      // Slip reversal, eq. 2-2-5: T* := T = −F·ŝ in the frame of the new slip direction.
      Vec3 s_new = -(c.s_ref - c.s_ref.dot(g.n) * g.n);
      s_new = s_new.norm() > 0 ? Vec3(s_new.normalized()) : Vec3::Zero();
      c.t_star = star_ratio(-tr.force.dot(s_new), c.law->tangential.mu * N);
      c.s_ref = s_new;
      c.sliding = false;
      store3(fs, 0, tr.force);
    } else {
      root = 3;
      c.sliding = !c.sliding;
      store3(fs, 0, tr.force);  // the force in use: continuous across the switch
    }
  }
  if (root >= 0) {
    // Masks: only the root that fired is masked (it is at zero now, and CVODE sees no crossing
    // from zero), until it has moved away by its noise (step_end_events). A start or an end of
    // the contact changes every function, so it clears the other masks; a normal switch keeps
    // the tangential ones and a tangential switch the normal ones.
    const uint8_t normal_bits = 0x7, tangential_bits = 0x18;
    if (root == 0) c.masked = 0;
    else if (root <= 2) c.masked &= tangential_bits;
    else c.masked &= normal_bits;
    c.masked |= static_cast<uint8_t>(1u << root);
    last_event_contact = static_cast<int>(&c - contacts.data());
    short_steps = 0;  // the per-event budget (step_caps.cpp)
    t_event = t;
    ++ctr.root_events;
    if (late) ++cc.late_events;
    note(t, c, root, b0, late);
  }
}

// Below which value root r of c counts as crossed when CVODE did not report it (a late event):
// −noise in general, but 0 for the ends of the normal branches, α > 0 while touching and
// α > α0 while unloading, since past them the frozen formula is an attractive force: a branch
// is never continued past its end (at the latest it ends at the end of the step).
// A stored force past the cap while sticking acts as μN·F̂ (tangential_rate), i.e. it slides
// already; switching to slide is only needed if sliding would then go on (m ≥ 0). Where m < 0
// the switch would be undone at once (slide → stick), a pair of restarts per step that stalled
// CVODE at the start of a gross-sliding contact (μN ≈ 0, the stored force over the cap by its
// integration error); the force then stays on the cap and leaves it as the stick law says.
bool CvodeIntegrator::Impl::noop_slide(const Contact& c, int r, double t) const {
  if (r != 3 || c.sliding || c.slot < 0) return false;
  const Geometry g = geometry(c, t, z.data());
  double N, Ndot;
  normal(c, g, N, Ndot);
  if (!tangential_active(c, N)) return false;
  return tangential(c, g, N, Ndot, z.data()).slide_margin < 0.0;
}

double CvodeIntegrator::Impl::late_threshold(const Contact& c, int r) const {
  const bool touching = c.branch == NormalBranch::loading || c.branch == NormalBranch::unloading;
  if ((r == 0 && touching) || (r == 2 && c.branch == NormalBranch::unloading)) return stuck_at_end(c) ? root_noise(c, r) : 0.0;
  return -root_noise(c, r);
}

// A branch end the steps cannot reach: the last step was shorter than the contact's minimum step
// (min_step(), step_caps.cpp) while the overlap closes (α̇ < 0). Then the end is switched as soon as
// its root is within its noise, the resolution of the positions: the steps had shrunk so far that a
// step no longer moved the coordinates (issue 14: 1e-17 s steps with α − α0 = 1e-18 m, a few ulps
// of the coordinate, as μN → 0 in slide mode), and the root's last sign change was never seen. The
// force left out, K2·ε at most for the ε/|α̇| the end was away, is round-off against m·u0.
bool CvodeIntegrator::Impl::stuck_at_end(const Contact& c) const {
  if (!(h_last > 0.0 && h_last < min_step(c))) return false;
  return geometry(c, t_cur, z.data()).alpha_dot < 0.0;
}

// Applies the roots that fired, then settles each touched contact: a switch can leave another
// of its functions already below −ε (a chain, e.g. released → separated when e = 1).
void CvodeIntegrator::Impl::apply(double t, const std::vector<int>& fired_index, bool late) {
  std::vector<std::size_t> touched;
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    bool fired[kRoots];
    bool any = false;
    for (int r = 0; r < kRoots; ++r) {
      fired[r] = fired_index[kRoots * k + r] != 0;
      any = any || fired[r];
    }
    if (!any) continue;
    switch_contact(contacts[k], fired, t, late);
    touched.push_back(k);
  }
  std::vector<double> g(kRoots);
  for (std::size_t k : touched) {
    for (int pass = 0; pass < 4; ++pass) {
      contact_roots(contacts[k], t, z.data(), g.data());
      bool fired[kRoots];
      bool any = false;
      for (int r = 0; r < kRoots; ++r) {
        fired[r] = g[r] < late_threshold(contacts[k], r);
        any = any || fired[r];
      }
      if (!any) break;
      switch_contact(contacts[k], fired, t, late);
    }
  }
}

// Step-end upkeep with events: re-arm masked functions that moved away, switch those that
// crossed while masked (late events), refresh the slip reference ŝ_ref.
bool CvodeIntegrator::Impl::step_end_events(double t) {
  update_masks(t, false);
  std::vector<int> late(kRoots * contacts.size(), 0);
  bool any_late = false;
  for (std::size_t k = 0; k < gtrue.size(); ++k) {
    Contact& c = contacts[k / kRoots];
    const int r = static_cast<int>(k % kRoots);
    const uint8_t bit = static_cast<uint8_t>(1u << r);
    // Armed: below the threshold with no report means it was already there at the restart.
    if (gtrue[k] < late_threshold(c, r) && !noop_slide(c, r, t)) late[k] = 1, any_late = true;
    else if ((c.masked & bit) && gtrue[k] > root_noise(c, r)) c.masked &= static_cast<uint8_t>(~bit);
  }
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    Contact& c = contacts[k];
    if (c.slot < 0 || !(c.branch == NormalBranch::loading || c.branch == NormalBranch::unloading)) continue;
    if ((c.masked & 0x10) && c.s_ref.squaredNorm() > 0.0) continue;
    const Geometry g = geometry(c, t, z.data());
    const Vec3 vt = g.vrel - g.vrel.dot(g.n) * g.n;
    const double speed = vt.norm();
    if (speed > root_noise(c, 4) && (c.s_ref.squaredNorm() == 0.0 || vt.dot(c.s_ref) > 0.0)) {
      c.s_ref = vt / speed;
      c.masked &= static_cast<uint8_t>(~0x10u);
    }
  }
  if (!any_late) return false;
  apply(t, late, true);
  return true;
}

// Step-end history update without events (above). Returns true when CVODE must restart.
bool CvodeIntegrator::Impl::step_end_no_events(double t) {
  bool restart_needed = false;
  for (Contact& c : contacts) {
    const Geometry g = geometry(c, t, z.data());
    const NormalBranch b0 = c.branch;
    if (g.alpha <= 0.0) {
      if (c.branch != NormalBranch::separated) {
        c.branch = NormalBranch::separated;
        c.alpha_max = 0.0;
        c.sliding = false;
        c.t_star = 0.0;
        c.s_ref = Vec3::Zero();
        give_slot(c);  // its value is used by no one until a restart re-zeroes it
        note(t, c, 0, b0, false);
      }
      continue;
    }
    if (c.branch == NormalBranch::separated) {
      started.push_back({c.kind, c.i, c.j});
      if (c.law->tangential_model == TangentialModel::walton_braun) {
        c.slot = take_slot();
        restart_needed = true;  // a new slot: CVODE's history of it is not zero
      }
    }
    const double before = c.alpha_max;
    const NormalResult r = walton_normal(c.law->normal, g.alpha, c.alpha_max);
    c.alpha_max = r.alpha_max;
    if (r.alpha_max < before) restart_needed = true;  // the thesis's reset: the force jumps
    c.branch = r.on_loading_line ? NormalBranch::loading : (r.force > 0 ? NormalBranch::unloading : NormalBranch::released);
    if (c.branch != b0) note(t, c, 1, b0, false);
    if (c.slot < 0) continue;
    double* fs = slot_ptr(z.data(), c.slot);
    const Vec3 stored = load3(fs, 0);
    if (r.force <= 0.0) {
      if (stored.squaredNorm() > 0.0) {
        store3(fs, 0, Vec3::Zero());  // Coulomb cap μN = 0
        restart_needed = true;
      }
      continue;
    }
    const Vec3 vt = g.vrel - g.vrel.dot(g.n) * g.n;
    const double speed = vt.norm();
    if (speed == 0.0) continue;
    const Vec3 s_new = vt / speed;
    if (c.s_ref.squaredNorm() > 0.0 && s_new.dot(c.s_ref) < 0.0) {
      double N, Ndot;
      normal(c, g, N, Ndot);
      const TangentialRate tr = tangential(c, g, N, Ndot, z.data());
      c.t_star = star_ratio(-tr.force.dot(s_new), c.law->tangential.mu * N);  // eq. 2-2-5
      store3(fs, 0, tr.force);
      restart_needed = true;
      ++ctr.root_events;
      note(t, c, 4, b0, false);
    }
    c.s_ref = s_new;
  }
  if (restart_needed) ++cc.history_reinits;
  return restart_needed;
}

}  // namespace sievedem
