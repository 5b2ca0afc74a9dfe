// The SUNDIALS side of CvodeIntegrator (cvode/impl.hpp): the CVODE or ARKODE ERKStep memory, the
// one status check, the callbacks, the right-hand side, the error weights and one step. Only this
// file calls SUNDIALS's integrators; the few functions that differ between the two dispatch on
// erk() (create, restart, harvest, stop time, one step, GetDky, root info).
//
// BDF re-evaluates its difference-quotient Jacobian at least every 5 steps (CVODE's default 51
// let the modified Newton iteration accept wrong solutions near the Coulomb cap).
//
// Error weights (CVodeWFtolerances): w_i = 1/(rtol·m_i + atol·s_i), s_i the natural scale of the
// component and m_i its magnitude, except for positions and velocities, whose sizes are meaningless
// (an arbitrary origin, an arbitrary Galilean frame): there m_i is a scene scale, L for positions
// and V_s for velocities. V_s, the scene speed, is frame-independent: the largest relative speed in
// the state at setup (the spread of the particle velocities, each particle against each plane
// wall), the boundaries' velocity amplitudes and √(g·d_min). Scales: length
// L = min(1e-3 d_min, V_s·√(m*_min/K1_max)) (the overlap scale: the impact overlap of the lightest,
// stiffest pair at the scene speed where that is smaller than 1e-3 d), velocity V = L·√(K1/m*) (the
// impact speed that gives an overlap L), angular velocity V/R_min, force K1·L. So atol is
// dimensionless (a fraction of the natural scales), positions, hence overlaps, are accurate to
// (rtol + atol)·L whatever their distance from the origin, down to their round-off (the position
// weight is 1/((rtol + atol)·L + 16·u·|z_i|), u = DBL_EPSILON, so that no step asks for less than a
// few ulp of the stored coordinate: CVODE's too-much-accuracy test u·‖y‖_WRMS ≤ 1 then holds for
// positions by a factor 16), and velocities to rtol·V_s + atol·V whatever the frame. The stored
// coordinate z_i is, with Adams, the displacement from a local origin ("local origins" below), so
// that round-off is u·|displacement|, not u·|x|: at |x| = 0.05 m, 16·u·|x| = 1.8e-16 m was 1e-11
// of a 4/7 mm head-on's unloading amplitude per step (verification/cvode/head_on_target.cpp).
#include "integrate/cvode/impl.hpp"

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cstdlib>
#include <cstring>

namespace sievedem {

namespace {

constexpr double kLandShare = 0.6;     // land on t_stop when less than this share of a step remains
constexpr long kJacobianEvery = 5;     // BDF: steps between difference-quotient Jacobians

}  // namespace

CvodeIntegrator::Impl::Impl(CvodeSettings s) : set(s) { check(SUNContext_Create(nullptr, &sunctx), "SUNContext_Create"); }

CvodeIntegrator::Impl::~Impl() {
  free_solver();
  if (sunctx) SUNContext_Free(&sunctx);
}

// ---- the one SUNDIALS status check ----
void CvodeIntegrator::Impl::check(int flag, const char* call) {
  if (flag >= 0) return;
  const bool ls = std::strncmp(call, "CVodeSetLinearSolver", 20) == 0 || std::strncmp(call, "CVodeGetNumJac", 14) == 0 ||
                  std::strncmp(call, "CVodeGetNumLin", 14) == 0;
  const std::string name = flag_name(flag, ls);
  std::string msg = fmt::format("{} failed with {} ({}) at t = {:.9g} s, step {}", call, name, flag, t_cur, ctr.steps);
  if (!last_message.empty()) msg += ": " + last_message;
  throw std::runtime_error(msg);
}

std::string CvodeIntegrator::Impl::flag_name(int flag, bool linear_solver) const {
  char* nm = erk() ? ERKStepGetReturnFlagName(flag) : linear_solver ? CVodeGetLinReturnFlagName(flag) : CVodeGetReturnFlagName(flag);
  const std::string name = nm ? nm : "?";
  std::free(nm);
  return name;
}

// ---- the right-hand side: a pure function of (t, z) and the frozen modes ----
void CvodeIntegrator::Impl::rhs(double t, const double* zz, double* zd) const {
  const int n3 = 3 * n;
  std::copy(zz + n3, zz + 2 * n3, zd);          // dx/dt = v
  std::fill(zd + n3, zd + len(), 0.0);
  double* F = zd + n3;
  double* T = zd + 2 * n3;
  const auto& R = parts().radius;
  const bool rot = dyn->rotation();
  for (const Contact& c : contacts) {
    if (set.events && c.branch == NormalBranch::separated) continue;
    const Geometry g = geometry(c, t, zz);
    if (!set.events && g.alpha <= 0.0) continue;
    double N, Ndot;
    normal(c, g, N, Ndot);
    Vec3 f = -N * g.n;
    if (tangential_active(c, N)) {
      const TangentialRate tr = tangential(c, g, N, Ndot, zz);
      store3(zd + 9 * n, c.slot, tr.rate);
      f += tr.force;
      if (rot) {
        const Vec3 tq = g.n.cross(tr.force);
        add3(T, c.i, R[c.i] * tq);
        if (c.kind == ContactEvent::pair) add3(T, c.j, R[c.j] * tq);
      }
    }
    add3(F, c.i, f);
    if (c.kind == ContactEvent::pair) add3(F, c.j, -f);
  }
  const Particles& p = parts();
  const Vec3 grav = model().gravity ? *model().gravity : Vec3::Zero();
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) F[3 * i + k] = F[3 * i + k] * p.inv_mass[i] + grav[k];
    if (rot)
      for (int k = 0; k < 3; ++k) T[3 * i + k] *= p.inv_inertia[i];
  }
}

// ---- local origins (impl.hpp) ----
// Adams and ERK: z's positions are displacements from the positions at setup (or a resume, or a wrap).
// They are not re-based at events: CVODE bounds its first step after each (re-)initialisation by
// (0.1·|y_i| + tol_i)/|ẏ_i| (cvUpperBoundH0), so a zero displacement allows only tol/|v|, a step
// that depends on the frame (re-basing at every event: drift 5 m/s cost 13 % more RHS, the
// head-on of verify_cvode_head_on 372–462 RHS instead of 221–392); a displacement since setup
// bounds it by about 0.1 of the time since setup, whatever the frame. (An origin a millimetre away
// instead, z ∈ [q, 2q): the position weight's 16·u·|z| term then let |Δe| reach 1.4e-11 there.)
// BDF keeps absolute coordinates (xref = 0, its steps as before): its difference-quotient
// Jacobian perturbs y_i by √u·|y_i|, which for a small displacement is below the round-off of
// the contact geometry (gross sliding's impulse error, verification.cvode: 6.3e-7 against
// 3.1e-7, over its bound); a Jacobian with increments at the absolute scale would lift this.
void CvodeIntegrator::Impl::set_origin(int k, double x) {
  xref[k] = set.method != Multistep::bdf ? x : 0.0;
  z[k] = x - xref[k];
}

void CvodeIntegrator::Impl::positions_out(double* s) const {
  for (int k = 0; k < 3 * n; ++k) s[k] = xref[k] + z[k];
}

bool CvodeIntegrator::Impl::positions_differ(const double* s) const {
  for (int k = 0; k < 3 * n; ++k)
    if (s[k] != xref[k] + z[k]) return true;
  return false;
}

// A coordinate changed outside (a periodic wrap) gets a new origin. An unchanged one keeps its
// exact xref + z (copying the rounded sum back would cost u·|x|).
void CvodeIntegrator::Impl::positions_in(const double* s) {
  for (int k = 0; k < 3 * n; ++k)
    if (s[k] != xref[k] + z[k]) set_origin(k, s[k]);
}

// ---- error weights (above) ----
// The whole weight setup is here and in scales(). Positions and velocities get tolerances
// that do not depend on the Galilean frame: a position's size is meaningless (an arbitrary
// origin) and so is a velocity's (an arbitrary frame: a uniform drift of 5 m/s made rtol·|v_i|
// 37 % costlier and the contact time 14–400× less accurate), so both use scene scales,
// (rtol + atol)·L and rtol·V_s + atol·V. Angular velocities and tangential forces are
// frame-independent and keep the relative term.
//
// The norm is over the integrated components only. CVODE's WRMS norm is √(Σ(e_i·w_i)²/N_y) over
// all N_y = len() components; the components that are constant by construction — the angular
// velocities of a scene without torque (no tangential law: ForceField::rotation() is false) and
// the slots of the pool that hold no contact's force — add no error but counted in N_y, so they
// loosened the test by √(N_y/N_int) and the step sequence depended on the pool's size (it doubles
// as contacts start) and on whether ω is in the state. They get the weight 0, and the integrated
// N_int components w_i·√(N_y/N_int): the norm is then √(Σ_int(e_i·w_i)²/N_int). (A zero weight is
// safe: the dense difference-quotient Jacobian then perturbs such a component by an infinite
// increment, which no force reads, so its column is 0.)
void CvodeIntegrator::Impl::weights(const double* zz, double* w) const {
  const int n3 = 3 * n;
  const bool rot = dyn->rotation();
  // Rebuilt at every call (weights() runs once a step): capacity bytes and one pass over the
  // contacts, less than the 3·capacity weights written below; weights() as a whole is 0.7 % of the
  // samples of a 611-sphere frictional Adams run (perf), so it is not cached across slot changes.
  slot_used.assign(capacity, 0);
  int used = 0;
  for (const Contact& c : contacts)
    if (c.slot >= 0) slot_used[c.slot] = 1, ++used;
  const int integrated = 2 * n3 + (rot ? n3 : 0) + 3 * used;
  const double g = integrated > 0 ? std::sqrt(static_cast<double>(len()) / integrated) : 1.0;
  // (rtol + atol)·L plus the round-off of the stored coordinate, a displacement (above): at
  // rtol = 1e-13 and L = 8e-6 m the first term alone is 8e-19 m, one ulp of a coordinate of 0.006 m.
  const double ax = (set.rtol + set.atol) * length_scale, ru = kPositionRoundoffUlps * DBL_EPSILON;
  const double wv = g / (set.rtol * scene_speed + set.atol * velocity_scale);
  for (int k = 0; k < n3; ++k) w[k] = g / (ax + ru * std::abs(zz[k]));
  for (int k = n3; k < 2 * n3; ++k) w[k] = wv;
  for (int k = 2 * n3; k < 3 * n3; ++k) w[k] = rot ? g / (set.rtol * std::abs(zz[k]) + set.atol * omega_scale) : 0.0;
  for (int k = 3 * n3; k < len(); ++k)
    w[k] = slot_used[(k - 3 * n3) / 3] ? g / (set.rtol * std::abs(zz[k]) + set.atol * force_scale) : 0.0;
}

// ---- callbacks ----
int CvodeIntegrator::Impl::rhs_cb(realtype t, N_Vector yv, N_Vector ydot, void* user) {
  auto* self = static_cast<Impl*>(user);
  try {
    self->rhs(t, N_VGetArrayPointer(yv), N_VGetArrayPointer(ydot));
    const double* d = N_VGetArrayPointer(ydot);
    for (int k = 0; k < self->len(); ++k)
      if (!std::isfinite(d[k])) return 1;  // recoverable: CVODE retries with a smaller step
    return 0;
  } catch (...) {
    self->pending = std::current_exception();
    return -1;
  }
}

int CvodeIntegrator::Impl::root_cb(realtype t, N_Vector yv, realtype* gout, void* user) {
  auto* self = static_cast<Impl*>(user);
  ++self->root_calls;
  try {
    self->root_values(t, N_VGetArrayPointer(yv), gout);
    for (std::size_t k = 0; k < self->contacts.size(); ++k)
      if (const uint8_t m = self->contacts[k].masked)
        for (int r = 0; r < kRoots; ++r)
          if (m & (1u << r)) gout[kRoots * k + r] = 1.0;  // masked (events.cpp)
    return 0;
  } catch (...) {
    self->pending = std::current_exception();
    return -1;
  }
}

int CvodeIntegrator::Impl::ewt_cb(N_Vector yv, N_Vector ewt, void* user) {
  static_cast<Impl*>(user)->weights(N_VGetArrayPointer(yv), N_VGetArrayPointer(ewt));
  return 0;
}

void CvodeIntegrator::Impl::err_cb(int, const char* module, const char* function, char* msg, void* user) {
  static_cast<Impl*>(user)->last_message = fmt::format("{}/{}: {}", module, function, msg);
}

void CvodeIntegrator::Impl::rethrow_pending() {
  if (pending) {
    auto e = pending;
    pending = nullptr;
    std::rethrow_exception(e);
  }
}

// ---- the solver's memory: the one place besides harvest() and the step calls below that tells
// CVODE from ARKODE (both take the same callbacks: ARKRhsFn, ARKRootFn, ARKEwtFn and
// ARKErrHandlerFn have CVODE's signatures) ----
void CvodeIntegrator::Impl::free_solver() {
  if (mem && erk()) ERKStepFree(&mem);
  else if (mem) CVodeFree(&mem);
  if (LS) SUNLinSolFree(LS);
  if (A) SUNMatDestroy(A);
  if (NLS) SUNNonlinSolFree(NLS);
  if (y) N_VDestroy(y);
  if (dky) N_VDestroy(dky);
  mem = nullptr;
  LS = nullptr;
  A = nullptr;
  NLS = nullptr;
  y = dky = nullptr;
  registered_roots = -1;
  raw = Raw{};
}

void CvodeIntegrator::Impl::create_solver(double t) {
  harvest();
  free_solver();
  y = check_ptr(N_VMake_Serial(len(), z.data(), sunctx), "N_VMake_Serial");
  dky = check_ptr(N_VNew_Serial(len(), sunctx), "N_VNew_Serial");
  if (erk()) {
    create_erk(t);
  } else {
    create_cvode(t);
  }
  register_roots();
  // ARKODE's arkRootInit allocates its root memory without setting the root-evaluation count (nge;
  // SUNDIALS 6.4.1: arkInit zeroes it only when the memory already exists), which harvest() then
  // reads (found by UBSan: a garbage count). A ReInit at the same t and z, with every counter still
  // 0, zeroes it and leaves the problem as created.
  if (erk() && set.events) check(ERKStepReInit(mem, rhs_cb, t, y), "ERKStepReInit");
  ++ctr.reinitialisations;
}

// ERKStep with the same error weights, step cap and root functions as CVODE: Dormand–Prince 5(4),
// 7 stages, first same as last (6 RHS a step). The interpolant is ARKODE's default, Hermite of
// degree min(q − 1, 5) = 4 (one RHS per evaluation, for the value at t_n − h/3); the roots are
// located on it and the state at a root is taken from it. Measured on Newton's cradle
// (verification/speed_accuracy, README): at error ≤ 1e-6 Verner 6(5) 8_5_6 took 1.8× the RHS +
// root evaluations, Fehlberg 8(7) 13_7_8 did not get there at rtol ≥ 1e-10 (1.5e-6 at 2.1×); the
// cubic interpolant (no extra RHS) gave 10–25× the error at the same rtol, 14 % more evaluations
// at equal error. (SUNDIALS 6.4.1 also takes every table with c_s = 1 for first-same-as-last and
// reuses its last stage, fixed in 6.7.0: right for Dormand–Prince, wrong for Verner's and
// Fehlberg's, whose last row is not b.)
void CvodeIntegrator::Impl::create_erk(double t) {
  mem = check_ptr(ERKStepCreate(rhs_cb, t, y, sunctx), "ERKStepCreate");
  check(ERKStepSetErrHandlerFn(mem, err_cb, this), "ERKStepSetErrHandlerFn");
  check(ERKStepSetUserData(mem, this), "ERKStepSetUserData");
  check(ERKStepWFtolerances(mem, ewt_cb), "ERKStepWFtolerances");
  check(ERKStepSetTableNum(mem, ARKODE_DORMAND_PRINCE_7_4_5), "ERKStepSetTableNum");
  if (set.max_step > 0) check(ERKStepSetMaxStep(mem, set.max_step), "ERKStepSetMaxStep");
}

void CvodeIntegrator::Impl::create_cvode(double t) {
  mem = check_ptr(CVodeCreate(set.method == Multistep::bdf ? CV_BDF : CV_ADAMS, sunctx), "CVodeCreate");
  check(CVodeSetErrHandlerFn(mem, err_cb, this), "CVodeSetErrHandlerFn");
  check(CVodeInit(mem, rhs_cb, t, y), "CVodeInit");
  check(CVodeSetUserData(mem, this), "CVodeSetUserData");
  check(CVodeWFtolerances(mem, ewt_cb), "CVodeWFtolerances");
  if (set.max_step > 0) check(CVodeSetMaxStep(mem, set.max_step), "CVodeSetMaxStep");
  if (set.method == Multistep::bdf) {
    A = check_ptr(SUNDenseMatrix(len(), len(), sunctx), "SUNDenseMatrix");
    LS = check_ptr(SUNLinSol_Dense(y, A, sunctx), "SUNLinSol_Dense");
    check(CVodeSetLinearSolver(mem, LS, A), "CVodeSetLinearSolver");
    // K_t changes by orders of magnitude within a few steps near the Coulomb cap; with the
    // default 51 steps between Jacobians the modified Newton iteration was seen to "converge"
    // to a wrong solution (an oblique impact off by 8 % at rtol = 1e-8). 5 keeps it right.
    check(CVodeSetJacEvalFrequency(mem, kJacobianEvery), "CVodeSetJacEvalFrequency");
  } else {
    NLS = check_ptr(SUNNonlinSol_FixedPoint(y, 0, sunctx), "SUNNonlinSol_FixedPoint");
    check(CVodeSetNonlinearSolver(mem, NLS), "CVodeSetNonlinearSolver");
  }
  if (set.events) check(CVodeSetNoInactiveRootWarn(mem), "CVodeSetNoInactiveRootWarn");
}

void CvodeIntegrator::Impl::register_roots() {
  if (!set.events) return;
  const int nr = static_cast<int>(kRoots * contacts.size());
  if (nr != registered_roots) {
    rootdir.assign(nr, -1);  // only decreasing crossings: a function leaving its mode's domain
    rootsfound.assign(nr, 0);
    if (erk()) {
      check(ERKStepRootInit(mem, nr, nr > 0 ? root_cb : nullptr), "ERKStepRootInit");
      if (nr > 0) check(ERKStepSetRootDirection(mem, rootdir.data()), "ERKStepSetRootDirection");
      // Needs the root memory (arkSetNoInactiveRootWarn: ARK_MEM_NULL before ERKStepRootInit).
      if (nr > 0) check(ERKStepSetNoInactiveRootWarn(mem), "ERKStepSetNoInactiveRootWarn");
    } else {
      check(CVodeRootInit(mem, nr, nr > 0 ? root_cb : nullptr), "CVodeRootInit");
      if (nr > 0) check(CVodeSetRootDirection(mem, rootdir.data()), "CVodeSetRootDirection");
    }
    registered_roots = nr;
  }
}

// Re-initialise at t from z (same length), or build new memory when the length changed.
// ERK: ERKStepReset (arkInit with RESET_INIT) keeps the counters and the step size ARKODE had
// chosen for its next step (h0u is not cleared, so no new estimate) and re-evaluates f(t, z) into
// its first stage (arkInitialSetup, ARK_FULLRHS_START): a Dormand–Prince FSAL stage computed
// with the old frozen modes is never reused. Only the root-evaluation count restarts (at 1, in
// arkRootCheck1).
void CvodeIntegrator::Impl::restart(double t) {
  if (!mem || static_cast<int>(N_VGetLength(y)) != len() || N_VGetArrayPointer(y) != z.data()) {
    ++cc.pool_resizes;
    create_solver(t);
  } else if (erk()) {
    harvest();
    check(ERKStepReset(mem, t, y), "ERKStepReset");
    raw.nge = 0;
    register_roots();
    ++ctr.reinitialisations;
  } else {
    harvest();
    check(CVodeReInit(mem, t, y), "CVodeReInit");
    raw = Raw{};
    register_roots();
    ++ctr.reinitialisations;
  }
  update_masks(t, true);
  write_histories(t);
}

void CvodeIntegrator::Impl::harvest() {
  if (!mem) return;
  Raw r;
  if (erk()) {
    check(ERKStepGetNumSteps(mem, &r.nst), "ERKStepGetNumSteps");
    check(ERKStepGetNumRhsEvals(mem, &r.nfe), "ERKStepGetNumRhsEvals");
    check(ERKStepGetNumErrTestFails(mem, &r.netf), "ERKStepGetNumErrTestFails");
    r.nge = raw.nge + root_calls;  // counted here, not by ARKODE (impl.hpp)
  } else {
    check(CVodeGetNumSteps(mem, &r.nst), "CVodeGetNumSteps");
    check(CVodeGetNumRhsEvals(mem, &r.nfe), "CVodeGetNumRhsEvals");
    check(CVodeGetNumErrTestFails(mem, &r.netf), "CVodeGetNumErrTestFails");
    check(CVodeGetNumNonlinSolvIters(mem, &r.nni), "CVodeGetNumNonlinSolvIters");
    check(CVodeGetNumNonlinSolvConvFails(mem, &r.ncfn), "CVodeGetNumNonlinSolvConvFails");
    if (set.events) check(CVodeGetNumGEvals(mem, &r.nge), "CVodeGetNumGEvals");
    if (set.method == Multistep::bdf) {
      check(CVodeGetNumJacEvals(mem, &r.nje), "CVodeGetNumJacEvals");
      check(CVodeGetNumLinRhsEvals(mem, &r.nfels), "CVodeGetNumLinRhsEvals");
    }
  }
  ctr.steps += r.nst - raw.nst;
  ctr.force_evaluations += (r.nfe - raw.nfe) + (r.nfels - raw.nfels);
  ctr.jacobian_evaluations += r.nje - raw.nje;
  if (set.method == Multistep::bdf) ctr.linear_solves += r.nni - raw.nni;
  ctr.error_test_failures += r.netf - raw.netf;
  ctr.convergence_failures += r.ncfn - raw.ncfn;
  cc.rhs_evaluations += r.nfe - raw.nfe;
  cc.jacobian_rhs_evaluations += r.nfels - raw.nfels;
  cc.root_evaluations += r.nge - raw.nge;
  cc.nonlinear_iterations += r.nni - raw.nni;
  raw = r;
  root_calls = 0;
}

bool CvodeIntegrator::Impl::needs_setup(const State& s, double t) const {
  if (!ready || stale || static_cast<int>(s.size()) != n || dyn->rebuilds() != rebuilds_seen || t != t_cur) return true;
  return positions_differ(s.data().data()) ||
         std::memcmp(s.data().data() + 3 * n, z.data() + 3 * n, sizeof(double) * 6 * n) != 0;
}

// A failed CVode call: a NumericalFault (exit 1) that names the flag, the contact and the remedy.
void CvodeIntegrator::Impl::step_failed(int flag) {
  static_assert(CV_TOO_MUCH_ACC == ARK_TOO_MUCH_ACC && CV_ROOT_RETURN == ARK_ROOT_RETURN, "CVODE and ARKODE flags");
  const std::string name = flag_name(flag, false);
  const char* other = set.method == Multistep::adams ? "bdf" : "adams";
  const std::string remedy =
      flag == CV_TOO_MUCH_ACC
          ? fmt::format("rtol = {:.3g}, atol = {:.3g} ask for more than double precision gives here: raise them", set.rtol, set.atol)
          : fmt::format("the contact law is too stiff or too kinked for rtol = {:.3g}, atol = {:.3g}: tighten them, try method = \"{}\", "
                        "or use the fixed step (kind = \"fixed\")",
                        set.rtol, set.atol, other);
  std::string msg = fmt::format("{} failed with {} ({}) at t = {:.9g} s, step {}", erk() ? "ERKStepEvolve" : "CVode", name, flag,
                                t_cur, ctr.steps);
  if (!last_message.empty()) msg += ": " + last_message;
  fault(msg + "; " + remedy);
}

// ---- the step calls: one step toward a stop time, the interpolant's derivative, the roots ----
// After a root that needed no restart (released → separated, a no-op stick root) the solver's own
// time is the end of the step that found it, past t_cur; a stop time before it is refused
// (ARK_ILL_INPUT, CV_ILL_INPUT). ERK then restarts at t_cur from z, the state at the root: one RHS
// evaluation, nothing lost (no history; the step size is kept). Adams/BDF would lose their
// history, and their caps have not been seen to fall there; they keep the check's refusal.
void CvodeIntegrator::Impl::set_stop_time(double tstop) {
  if (erk()) {
    realtype t_solver = t_cur;
    check(ERKStepGetCurrentTime(mem, &t_solver), "ERKStepGetCurrentTime");
    if (tstop < t_solver) {
      harvest();
      check(ERKStepReset(mem, t_cur, y), "ERKStepReset");
      raw.nge = 0;
    }
    check(ERKStepSetStopTime(mem, tstop), "ERKStepSetStopTime");
  } else {
    check(CVodeSetStopTime(mem, tstop), "CVodeSetStopTime");
  }
}

// ERK keeps its step size across a reset (restart()), and ARKODE gives up on a step after 7 error
// test failures, each cutting h by at most 10× (etamin): a step kept from a smooth stretch can
// then not shrink to what a switch into a stiff mode needs (a sticking start on a sieve bump, the
// Walton–Braun stiffness ∝ 1/μN with N → 0: h = 3e-10 s after 7 failures, bit-for-bit restart
// test). Then once more from the same state with a step ARKODE estimates afresh (arkHin, as
// CVODE does at every re-initialisation); a second failure is the fault.
int CvodeIntegrator::Impl::one_step(double tstop, double tout, realtype& tret) {
  if (!erk()) return CVode(mem, tout, y, &tret, CV_ONE_STEP);
  const int flag = ERKStepEvolve(mem, tout, y, &tret, ARK_ONE_STEP);
  if (flag != ARK_ERR_FAILURE) return flag;
  // A failed step leaves z = y_n at ARKODE's t_n (arkEvolve copies y_n out): t_cur, or the end of
  // the step past a root that needed no restart (set_stop_time).
  realtype t_n = t_cur;
  check(ERKStepGetCurrentTime(mem, &t_n), "ERKStepGetCurrentTime");
  harvest();
  check(ERKStepSetInitStep(mem, 0.0), "ERKStepSetInitStep");
  check(ERKStepReset(mem, t_n, y), "ERKStepReset");
  raw.nge = 0;
  ++ctr.reinitialisations;
  if (tstop < HUGE_VAL) check(ERKStepSetStopTime(mem, tstop), "ERKStepSetStopTime");
  last_message.clear();
  return ERKStepEvolve(mem, tout, y, &tret, ARK_ONE_STEP);
}

void CvodeIntegrator::Impl::derivative_at(double t) {
  if (erk()) check(ERKStepGetDky(mem, t, 1, dky), "ERKStepGetDky");
  else check(CVodeGetDky(mem, t, 1, dky), "CVodeGetDky");
}

void CvodeIntegrator::Impl::root_info() {
  if (erk()) check(ERKStepGetRootInfo(mem, rootsfound.data()), "ERKStepGetRootInfo");
  else check(CVodeGetRootInfo(mem, rootsfound.data()), "CVodeGetRootInfo");
}

// ---- one step ----
void CvodeIntegrator::Impl::step_once(State& s, double t_stop) {
  const double t0 = t_cur;
  if (neighbour_margin_used()) {  // e.g. a state changed between calls
    dyn->rebuild_neighbors(s, t0);
    ++ctr.neighbor_rebuilds;
    rebuilds_seen = dyn->rebuilds();
    positions_in(s.data().data());
    std::copy(s.data().begin() + 3 * n, s.data().begin() + 9 * n, z.begin() + 3 * n);
    std::vector<double> old_slots(z.begin() + 9 * n, z.end());
    build_contacts(t0, old_slots);
    restart(t0);
  }
  const double cap = std::min({approach_cap(t0), neighbour_cap(), retry_cap});
  double tstop = t_stop > t0 ? t_stop : t0 + (h_last > 0 ? h_last : tc_min / 10);
  const bool capped = t0 + cap < tstop;
  if (capped) tstop = t0 + cap;
  if (tstop < HUGE_VAL) set_stop_time(tstop);
  const double tout = tstop < HUGE_VAL ? tstop : t0 + 1.0;
  realtype tret = t0;
  last_message.clear();
  if (set.events) z0 = z;
  const int flag = one_step(tstop, tout, tret);
  rethrow_pending();
  if (flag < 0) step_failed(flag);
  harvest();
  t_cur = tret;
  h_last = tret - t0;
  if (capped && tret == tstop) ++cc.capped_steps;
  watch_progress();
  watch_event_budget();
  if (set.events && redo_penetrated_step(t0, tret)) return;  // a contact start stepped over
  retries = 0;
  retry_cap = HUGE_VAL;
  derivative_at(tret);
  std::copy(N_VGetArrayPointer(dky), N_VGetArrayPointer(dky) + len(), acc.begin());
  bool again = false;
  if (flag == CV_ROOT_RETURN) {
    root_info();
    // A stick root that found the stored force at the cap where sliding would not go on
    // (noop_slide) changes nothing: it is masked and CVODE goes on without a restart.
    bool real = false;
    for (std::size_t k = 0; k < rootsfound.size(); ++k) {
      if (!rootsfound[k]) continue;
      Contact& c = contacts[k / kRoots];
      const int r = static_cast<int>(k % kRoots);
      if (noop_slide(c, r, tret)) {
        rootsfound[k] = 0;
        c.masked |= static_cast<uint8_t>(1u << r);
      } else {
        real = true;
      }
    }
    if (real) {
      // A switch from released to separated of a contact without a stored force leaves the
      // right-hand side the same function (no force on either side), so CVODE's history stays
      // valid, also over the part of the step past the root that CVODE has already taken: no
      // restart (issue 14 item 4; on the cradle 8 % fewer RHS + root evaluations at equal error).
      bool same_rhs = true;
      std::vector<std::size_t> fired_contacts;
      for (std::size_t k = 0; k < rootsfound.size(); ++k) {
        if (!rootsfound[k]) continue;
        const Contact& c = contacts[k / kRoots];
        if (c.branch != NormalBranch::released || c.slot >= 0) same_rhs = false;
        fired_contacts.push_back(k / kRoots);
      }
      apply(tret, rootsfound, false);
      for (std::size_t k : fired_contacts)
        if (contacts[k].branch != NormalBranch::separated || contacts[k].slot >= 0) same_rhs = false;
      if (same_rhs) {
        update_masks(tret, true);  // what restart() does besides CVodeReInit
        write_histories(tret);
      }
      again = !same_rhs;
    } else {
      again = step_end_events(tret);
    }
  } else if (set.events) {
    again = step_end_events(tret);
  } else {
    again = step_end_no_events(tret);
  }
  // Neighbour-list upkeep between steps; a rebuild may wrap positions and changes the list.
  positions_out(s.data().data());
  std::copy(z.begin() + 3 * n, z.begin() + 9 * n, s.data().begin() + 3 * n);
  bool rebuilt = dyn->maintain_neighbors(s, tret, std::max(h_last, 0.0));
  if (!rebuilt && neighbour_margin_used()) {
    dyn->rebuild_neighbors(s, tret);
    rebuilt = true;
  }
  if (rebuilt) {
    ++ctr.neighbor_rebuilds;
    rebuilds_seen = dyn->rebuilds();
    // The same candidates and no wrapped position: CVODE goes on as it was.
    const bool moved = positions_differ(s.data().data()) ||
                       std::memcmp(s.data().data() + 3 * n, z.data() + 3 * n, sizeof(double) * 6 * n) != 0;
    if (moved || !same_candidates()) {
      positions_in(s.data().data());
      std::copy(s.data().begin() + 3 * n, s.data().begin() + 9 * n, z.begin() + 3 * n);
      std::vector<double> old_slots(z.begin() + 9 * n, z.end());
      build_contacts(tret, old_slots);
      again = true;
    }
  }
  if (again) restart(tret);
}

void CvodeIntegrator::Impl::advance(ForceField& d, State& s, double& t, double t_stop, EvaluationStats& stats) {
  const auto wall0 = std::chrono::steady_clock::now();
  dyn = &d;
  started.clear();
  if (resume_pending) apply_resume(s, t);  // resume.cpp
  else if (needs_setup(s, t)) setup(s, t);
  for (;;) {
    step_once(s, t_stop);
    if (!(t_cur < t_stop) || t_stop - t_cur > kLandShare * h_last) break;
  }
  positions_out(s.data().data());
  std::copy(z.begin() + 3 * n, z.begin() + 9 * n, s.data().begin() + 3 * n);
  t = t_cur;
  fill_stats(stats);
  cc.wall_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
}

void CvodeIntegrator::Impl::fill_stats(EvaluationStats& stats) const {
  stats = EvaluationStats{};
  stats.started = started;
  for (const Contact& c : contacts) {
    const Geometry g = geometry(c, t_cur, z.data());
    if (g.alpha <= 0.0) continue;
    ++stats.contacts;
    double N, Ndot;
    normal(c, g, N, Ndot);
    if (N > 0.0) stats.elastic_energy += 0.5 * N * N / c.law->normal.k2;
    if (tangential_active(c, N) && c.law->tangential.k0 > 0.0)
      stats.elastic_energy += 0.5 * tangential(c, g, N, Ndot, z.data()).force.squaredNorm() / c.law->tangential.k0;
    stats.overlap[c.kind].add(g.alpha / c.d_min, c.i, c.j);
    if (g.alpha / c.d_min > stats.max_overlap_ratio) {
      stats.max_overlap_ratio = g.alpha / c.d_min;
      stats.max_overlap_particle = c.i;
    }
  }
}

}  // namespace sievedem
