// Save and resume (cvode.hpp, CvodeIntegrator::save/resume): what a checkpoint holds of CVODE so
// that a restarted run continues bit for bit.
//
// CVODE's own history (the Nordsieck array, step size and order) cannot be set from outside, so a
// restart cannot continue CVODE's step sequence. Instead the uninterrupted run also starts CVODE
// afresh at every checkpoint time, from the same save that the checkpoint holds (take_checkpoint,
// procedure/checkpointing.cpp): both runs then go on from the same inputs through the same code.
// The save holds everything the continuation reads besides the State and ForceField (whose
// neighbour list and histories the checkpoint restores): the contact table (by key: mode, α_max,
// τ*, ŝ_ref, masks, root scales, the stored tangential force), the error-weight scales (computed
// from the state at setup, not from the state now), the stall watch, the last step (it sets
// step_size(), which the output times read) and the counters.
//
// Layout (version 1). integer: version, n, capacity, stale, ready, steps_mark, last_event_contact,
// retries, contacts, the 9 IntegratorCounters, the 9 integer CvodeCounters, then per contact:
// key, slot, branch, sliding, masked. real: t, h_last, L, V, Ω, F, t_c,min, V_s, position noise,
// t_mark, t_anchor, retry_cap, wall_seconds, then per contact α_max, τ*, ŝ_ref (3), α_s, v_s, then
// the 3·capacity stored tangential forces.
#include "integrate/cvode/impl.hpp"

#include <algorithm>

namespace sievedem {

namespace {

constexpr int64_t kSaveVersion = 1;
constexpr std::size_t kIntHead = 9 + 9 + 9, kRealHead = 13, kIntPer = 5, kRealPer = 7;

long* counter_fields(IntegratorCounters& c, int k) {
  long* f[9] = {&c.steps, &c.force_evaluations, &c.neighbor_rebuilds, &c.jacobian_evaluations, &c.linear_solves,
                &c.root_events, &c.reinitialisations, &c.error_test_failures, &c.convergence_failures};
  return f[k];
}
long* counter_fields(CvodeCounters& c, int k) {
  long* f[9] = {&c.rhs_evaluations, &c.jacobian_rhs_evaluations, &c.root_evaluations, &c.nonlinear_iterations,
                &c.late_events, &c.capped_steps, &c.rejected_steps, &c.pool_resizes, &c.history_reinits};
  return f[k];
}

}  // namespace

CvodeIntegrator::Saved CvodeIntegrator::Impl::save() const {
  Saved s;
  auto& I = s.integer;
  auto& R = s.real;
  IntegratorCounters c1 = ctr;
  CvodeCounters c2 = cc;
  I = {kSaveVersion, n, capacity, stale ? 1 : 0, ready ? 1 : 0, steps_mark, last_event_contact, retries,
       static_cast<int64_t>(contacts.size())};
  for (int k = 0; k < 9; ++k) I.push_back(*counter_fields(c1, k));
  for (int k = 0; k < 9; ++k) I.push_back(*counter_fields(c2, k));
  R = {t_cur,  h_last,         length_scale, velocity_scale, omega_scale, force_scale,    tc_min,
       scene_speed, position_noise, t_mark,       t_anchor,       retry_cap,   cc.wall_seconds};
  for (const Contact& c : contacts) {
    I.insert(I.end(), {static_cast<int64_t>(c.key), c.slot, static_cast<int64_t>(c.branch), c.sliding ? 1 : 0,
                       static_cast<int64_t>(c.masked)});
    R.insert(R.end(), {c.alpha_max, c.t_star, c.s_ref.x(), c.s_ref.y(), c.s_ref.z(), c.len_scale, c.vel_scale});
  }
  if (ready) R.insert(R.end(), z.begin() + 9 * n, z.begin() + len());
  return s;
}

// The next advance() after resume(): what setup() does, with the old contact table, the scales and
// the watch taken from the save instead of from the state (setup() recomputes the scales only
// where the save says the problem had changed, as the run itself would have).
void CvodeIntegrator::Impl::apply_resume(State& s, double t) {
  resume_pending = false;
  const Saved sv = std::move(resume_from);
  resume_from = Saved{};
  const auto& I = sv.integer;
  const auto& R = sv.real;
  auto bad = [&](const std::string& what) {
    throw std::runtime_error("CvodeIntegrator: the saved CVODE state does not fit this run: " + what);
  };
  if (I.size() < kIntHead || I[0] != kSaveVersion || R.size() < kRealHead) bad("unknown layout");
  if (I[4] == 0) {  // never stepped: a fresh setup
    setup(s, t);
    return;
  }
  const int n_saved = static_cast<int>(I[1]), cap_saved = static_cast<int>(I[2]);
  const bool stale_saved = I[3] != 0;
  const std::size_t nc = static_cast<std::size_t>(I[8]);
  if (n_saved < 0 || cap_saved < 0 || I.size() != kIntHead + kIntPer * nc ||
      R.size() != kRealHead + kRealPer * nc + 3 * static_cast<std::size_t>(cap_saved))
    bad("array sizes");
  if (R[0] != t) bad(fmt::format("saved at t = {:.17g} s, resumed at t = {:.17g} s", R[0], t));
  if (!stale_saved && n_saved != static_cast<int>(s.size())) bad("particle count");
  free_solver();  // no harvest: the counters come from the save
  for (int k = 0; k < 9; ++k) *counter_fields(ctr, k) = I[9 + k];
  for (int k = 0; k < 9; ++k) *counter_fields(cc, k) = I[18 + k];
  h_last = R[1];
  length_scale = R[2], velocity_scale = R[3], omega_scale = R[4], force_scale = R[5], tc_min = R[6];
  scene_speed = R[7], position_noise = R[8];
  cc.wall_seconds = R[12];
  // The old table, as build_contacts() reads it: by key, with slots into old_slots.
  contacts.clear();
  for (std::size_t k = 0; k < nc; ++k) {
    const int64_t* ik = I.data() + kIntHead + kIntPer * k;
    const double* rk = R.data() + kRealHead + kRealPer * k;
    Contact c{};
    c.key = static_cast<uint64_t>(ik[0]);
    c.slot = static_cast<int>(ik[1]);
    if (c.slot >= cap_saved || ik[2] < 0 || ik[2] > 3) bad("contact record");
    c.branch = static_cast<NormalBranch>(ik[2]);
    c.sliding = ik[3] != 0;
    c.masked = static_cast<uint8_t>(ik[4]);
    c.alpha_max = rk[0], c.t_star = rk[1], c.s_ref = Vec3(rk[2], rk[3], rk[4]), c.len_scale = rk[5], c.vel_scale = rk[6];
    contacts.push_back(c);
  }
  const std::vector<double> old_slots(R.end() - 3 * static_cast<std::size_t>(cap_saved), R.end());
  // setup(), from here on.
  for (const ContactLaw& law : dyn->model().laws)
    if (!cvode_supports(law))
      throw std::invalid_argument("CvodeIntegrator: only the Walton normal laws with walton_braun or no tangential law");
  capacity = cap_saved;
  // A particle left since the last setup (stale_saved): setup() would recompute the scales.
  start_solver(s, t, old_slots, stale_saved);
  if (stale_saved) {
    t_mark = t_anchor = t;
    steps_mark = ctr.steps;
    last_event_contact = -1;
  } else {
    t_mark = R[9], t_anchor = R[10];
    steps_mark = I[5];
    last_event_contact = static_cast<int>(I[6]);
  }
  retries = static_cast<int>(I[7]);
  retry_cap = R[11];
  // The per-event budget starts afresh here, in the run that wrote the save as in the one that read
  // it (it is not saved: it decides only whether to stop, and both paths count alike from here).
  short_steps = 0;
  t_event = t;
}

}  // namespace sievedem
