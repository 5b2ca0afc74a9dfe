// What bounds a CVODE step and what stops a run (cvode/impl.hpp).
//
// Step caps (both modes), through CVodeSetStopTime before each step:
//  - no contact may begin and end inside one step (CVODE sees only sign changes, and free flight
//    is a polynomial it integrates exactly in huge steps): for each separated candidate, the time
//    τ to close its gap at the current approach speed and acceleration (from CVodeGetDky); the step
//    ends by t + max(τ/2, t_c/8), t_c that pair's Walton contact time;
//  - the neighbour list must stay valid inside a step: no particle may use more than half of what
//    is left of skin/2 since the last build; the list is rebuilt (ForceField::rebuild_neighbors) once
//    a particle has moved 0.8·skin/2, besides ForceField::maintain_neighbors after every step. A
//    rebuild that changes neither the candidates nor any position (no periodic wrap) does not
//    restart CVODE.
//
// Penetration: a separated candidate found overlapping by more than ε at a step end that it began
// apart was stepped over; the step is redone from its start with a stop time at half its length
// (up to 40 halvings, then the contact starts late). Stalls: more than 2e5 steps without progress
// (1e-2 of the shortest contact time, or the time since the last contact start, whichever is less),
// more than 1e5 steps shorter than 1e-9·√(m*/K1) of one contact since its last switch (the
// per-event budget), and any failed CVode call are a NumericalFault (kind integrator) naming the
// contact, its branch and stick/slide mode, and what to change.
#include "integrate/cvode/impl.hpp"

#include <cvode/cvode.h>

#include <algorithm>

#include "core/errors.hpp"

namespace sievedem {

namespace {

constexpr double kCapFloor = 1.0 / 8;  // a step that may see a contact start is at most t_c/8
constexpr double kCapShare = 0.5;      // ... or half the time to close the gap
constexpr double kRebuildShare = 0.8;  // rebuild the neighbour list when 0.8 of skin/2 is used
// Stall guard: a fault when more than kStallSteps steps pass without progress, progress
// being an advance of the time by kProgressShare of the shortest contact time t_c or by the time
// since the last contact start (whichever is less). The second term lets through the slowest honest
// case seen: Adams on the stiff Walton–Braun hugging at the start of a gross-sliding contact, whose
// stiffness ∝ 1/μN ∝ 1/(t − t_start), so the step grows like the time since the start and the
// count like its logarithm (2.8e6 steps for one contact at rtol = 1e-9, about 6e4 per doubling of
// t − t_start). A Zeno sequence (steps of 1e-15 s as μN → 0 at the end of a contact) or a pair of
// switches at every step advances neither and reaches the budget in seconds.
constexpr double kProgressShare = 1e-2;
constexpr int kMaxRetries = 40;  // penetration: halvings of a step before the contact is started late

// Smallest τ > 0 with δ = w τ + a τ²/2 (gap δ > 0 closing at rate w with acceleration a).
double time_to_close(double gap, double w, double a) {
  const double disc = w * w + 2.0 * a * gap;
  if (disc < 0.0) return HUGE_VAL;
  const double denom = w + std::sqrt(disc);
  return denom > 0.0 ? 2.0 * gap / denom : HUGE_VAL;
}

}  // namespace

// ---- step caps ----
// No contact may begin and end inside one step: for each separated candidate, the time τ to
// close its gap at the current approach speed and acceleration; a step ends by max(τ/2, t_c/8).
double CvodeIntegrator::Impl::approach_cap(double t) const {
  double cap = HUGE_VAL;
  const double* a = acc.data() + 3 * n;
  for (const Contact& c : contacts) {
    if (set.events && c.branch != NormalBranch::separated) continue;
    const Geometry g = geometry(c, t, z.data());
    const double gap = -g.alpha;
    if (gap <= 0.0) continue;
    Vec3 arel = load3(a, c.i);
    if (c.kind == ContactEvent::pair) arel -= load3(a, c.j);
    else if (c.kind == ContactEvent::bump) arel -= model().sieve->motion.acceleration(t);
    else arel -= model().walls[c.j].motion.acceleration(t);
    const double tau = time_to_close(gap, g.alpha_dot, g.n.dot(arel));
    if (tau < HUGE_VAL) cap = std::min(cap, std::max(kCapShare * tau, kCapFloor * c.contact_time));
  }
  return cap;
}

// The neighbour list stays valid while no particle has moved skin/2 since its build; a fixed
// step checks that after every step, an adaptive one could jump far past it. So a step ends
// before any particle can use up half of its remaining margin, and the list is rebuilt once
// some particle has used up kRebuildShare of skin/2 (neighbour_margin_used).
double CvodeIntegrator::Impl::neighbour_cap() const {
  const std::vector<double>& xb = dyn->positions_at_build();
  if (xb.size() != static_cast<std::size_t>(3 * n)) return 0.0;
  const double half = 0.5 * dyn->skin();
  const double* x = z.data();
  const double* v = z.data() + 3 * n;
  const double* a = acc.data() + 3 * n;
  double cap = HUGE_VAL;
  for (int i = 0; i < n; ++i) {
    const double room = half - (Vec3(ref3(i) - load3(xb.data(), i)) + load3(x, i)).norm();
    if (room <= 0.0) return 0.0;
    cap = std::min(cap, kCapShare * time_to_close(room, load3(v, i).norm(), load3(a, i).norm()));
  }
  return cap;
}

bool CvodeIntegrator::Impl::neighbour_margin_used() const {
  const std::vector<double>& xb = dyn->positions_at_build();
  if (xb.size() != static_cast<std::size_t>(3 * n)) return true;
  const double limit = kRebuildShare * 0.5 * dyn->skin();
  for (int i = 0; i < n; ++i)
    if ((Vec3(ref3(i) - load3(xb.data(), i)) + load3(z.data(), i)).squaredNorm() > limit * limit) return true;
  return false;
}

// ---- faults: what went wrong, where, and what to change ----
std::string CvodeIntegrator::Impl::describe(const Contact& c) const {
  const auto& id = parts().id;
  std::string who = c.kind == ContactEvent::pair   ? fmt::format("particle id {} – particle id {}", id[c.i], id[c.j])
                    : c.kind == ContactEvent::bump ? fmt::format("particle id {} – sieve bump {}", id[c.i], c.j)
                                                   : fmt::format("particle id {} – wall {}", id[c.i], c.j);
  const Geometry g = geometry(c, t_cur, z.data());
  return fmt::format("{} ({}{}, overlap {:.3g} m, α_max {:.3g} m, contact time {:.3g} s)", who, to_string(c.branch),
                     c.slot >= 0 ? (c.sliding ? ", sliding" : ", sticking") : "", g.alpha, c.alpha_max, c.contact_time);
}

// The contact to name: the one that switched last, else the touching one with the shortest t_c.
const CvodeIntegrator::Impl::Contact* CvodeIntegrator::Impl::culprit() const {
  if (last_event_contact >= 0 && last_event_contact < static_cast<int>(contacts.size())) return &contacts[last_event_contact];
  const Contact* best = nullptr;
  for (const Contact& c : contacts)
    if (c.branch != NormalBranch::separated && (!best || c.contact_time < best->contact_time)) best = &c;
  return best;
}

std::vector<int64_t> CvodeIntegrator::Impl::culprit_ids() const {
  const Contact* c = culprit();
  if (!c) return {};
  std::vector<int64_t> ids{parts().id[c->i]};
  if (c->kind == ContactEvent::pair) ids.push_back(parts().id[c->j]);
  return ids;
}

void CvodeIntegrator::Impl::fault(const std::string& what) const {
  const Contact* c = culprit();
  throw NumericalFault(NumericalFault::Kind::integrator,
                       what + (c ? "; contact: " + describe(*c) : std::string("; no contact")), t_cur, ctr.steps,
                       culprit_ids(), nullptr);
}

// Stall guard (kStallSteps): a Zeno sequence of switches or steps shrinking without end.
void CvodeIntegrator::Impl::watch_progress() {
  if (t_cur - t_mark >= std::min(kProgressShare * tc_min, std::max(t_mark - t_anchor, 0.0))) {
    t_mark = t_cur;
    steps_mark = ctr.steps;
    return;
  }
  const long taken = ctr.steps - steps_mark;
  if (taken <= stall_steps) return;
  fault(fmt::format("CVODE stalled: {} steps advanced the time by only {:.3g} s since t = {:.9g} s (mean step {:.3g} s; "
                    "the shortest contact time is {:.3g} s, the last contact start at t = {:.9g} s), {} switches so far; "
                    "the switching law has no solution at this tolerance near this contact: change rtol = {:.3g} (up or "
                    "down by 10×), try method = \"{}\", or use the fixed step (kind = \"fixed\")",
                    taken, t_cur - t_mark, t_mark, (t_cur - t_mark) / taken, tc_min, t_anchor, ctr.root_events, set.rtol,
                    set.method == Multistep::bdf ? "adams" : "bdf"));
}

// Per-event budget (issue 14 item 1): a step shorter than the minimum step h_min of the contact in
// charge (culprit(): the one that switched last, else the touching one with the shortest t_c) is
// counted; more than kEventSteps of them since the last switch are a fault that names the contact
// and its mode. h_min = kMinStepShare·τ, τ = √(m*/K1) the contact's own time scale (t_c =
// (π/2)(1+e)τ). An honest step of a smooth piece is far longer: Adams at order 1 and the tightest
// tolerance the scene allows (100·u) errs by (h/τ)²·α_s per step, so it takes h ≥ τ·√(100·u) ≈
// 1.5e-7·τ; 1e-9·τ is 150× below that and still ~1e6·u·t at the times of these runs. Shorter steps
// come from a root located a hair after a restart (a few per switch), and from steps that no
// longer move the coordinates: at a branch end as μN → 0 (switched there, stuck_at_end(),
// events.cpp), and at the start of a frictional contact under BDF at rtol ≤ 1e-12, whose absolute
// coordinates (no local origins, solver.cpp) resolve 3e-18 m at 2 cm from the origin. The latter
// recovers by itself, after up to 2.5e4 such steps in the extremes grid (fewer than 5e4 everywhere
// in it); the budget is 2× that, and stops a stall that does not recover in half the steps of the
// stall guard above (2e5).
double CvodeIntegrator::Impl::min_step(const Contact& c) const {
  return kMinStepShare * std::sqrt(c.mstar / c.law->normal.k1);
}

void CvodeIntegrator::Impl::watch_event_budget() {
  const Contact* c = culprit();
  if (!c) return;
  const double h_min = min_step(*c);
  if (!(h_last < h_min)) return;
  if (++short_steps <= event_steps) return;
  fault(fmt::format("CVODE stalled at one contact: {} steps shorter than the minimum step h_min = {:.3g} s ({:.0e} of the "
                    "contact's time scale sqrt(m*/K1) = {:.3g} s) since its last switch at t = {:.9g} s (the last step "
                    "{:.3g} s); at this tolerance the steps cannot follow this contact's law: change rtol = {:.3g} "
                    "(up or down by 10×), try method = \"{}\", or use the fixed step (kind = \"fixed\")",
                    short_steps, h_min, kMinStepShare, h_min / kMinStepShare, t_event, h_last, set.rtol,
                    set.method == Multistep::bdf ? "adams" : "bdf"));
}

// A separated candidate overlapping by more than its noise at the end of a step whose start
// had it apart: CVODE stepped over its start root (masked, or inside an interval the root test
// did not resolve). Returns its index, or −1.
int CvodeIntegrator::Impl::penetrated(double t0, double t1) const {
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const Contact& c = contacts[k];
    if (c.branch != NormalBranch::separated) continue;
    if (geometry(c, t1, z.data()).alpha <= root_noise(c, 0)) continue;
    // Apart at the start (strictly: CVODE sees no crossing from an exact zero): redo the step.
    if (geometry(c, t0, z0.data()).alpha < 0.0) return static_cast<int>(k);
  }
  return -1;
}

// Penetration: redo the step from its start, capped at half its length, with the start root
// armed, until the root finder locates the start (after kMaxRetries halvings the contact starts
// late, at this step's end, by step_end_events). Returns whether the step is redone.
bool CvodeIntegrator::Impl::redo_penetrated_step(double t0, double t1) {
  const int k = penetrated(t0, t1);
  if (k < 0 || retries >= kMaxRetries) return false;
  std::copy(z0.begin(), z0.end(), z.begin());
  t_cur = t0;
  retry_cap = 0.5 * (t1 - t0);
  ++retries;
  ++cc.rejected_steps;
  contacts[k].masked &= static_cast<uint8_t>(~1u);
  rhs(t0, z.data(), acc.data());
  restart(t0);
  return true;
}

}  // namespace sievedem
