#include "integrate/cvode.hpp"

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <fmt/format.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "core/errors.hpp"
#include "forces/contact_geometry.hpp"
#include "integrate/fixed_step.hpp"

namespace sievedem {

namespace {

constexpr int kRoots = 5;             // root functions per candidate contact (g0..g4, cvode.hpp)
constexpr double kOverlapScale = 1e-3; // L = 1e-3 × the smallest diameter
constexpr double kCapFloor = 1.0 / 8;  // a step that may see a contact start is at most t_c/8
constexpr double kCapShare = 0.5;      // ... or half the time to close the gap
constexpr double kLandShare = 0.6;
constexpr double kRebuildShare = 0.8;  // rebuild the neighbour list when 0.8 of skin/2 is used     // land on t_stop when less than this share of a step remains
constexpr int kMinSlots = 8;
constexpr long kJacobianEvery = 5;     // BDF: steps between difference-quotient Jacobians
// Stall guard (cvode.hpp): a fault when more than kStallSteps steps pass without progress, progress
// being an advance of the time by kProgressShare of the shortest contact time t_c or by the time
// since the last contact start (whichever is less). The second term lets through the slowest honest
// case seen: Adams on the stiff Walton–Braun hugging at the start of a gross-sliding contact, whose
// stiffness ∝ 1/μN ∝ 1/(t − t_start), so the step grows like the time since the start and the
// count like its logarithm (2.8e6 steps for one contact at rtol = 1e-9, about 6e4 per doubling of
// t − t_start). A Zeno sequence (steps of 1e-15 s as μN → 0 at the end of a contact) or a pair of
// switches at every step advances neither and reaches the budget in seconds.
constexpr long kStallSteps = 200000;
constexpr double kProgressShare = 1e-2;
constexpr int kMaxRetries = 40;        // penetration: halvings of a step before the contact is started late

// Slip reversal, eq. 2-2-5: T* := T, kept as τ* = T/(μN) within ±1 (walton_braun()).
inline double star_ratio(double t, double mu_n) { return mu_n > 0.0 ? std::clamp(t / mu_n, -1.0, 1.0) : 0.0; }

// Stable key of a contact across rebuilds and removals: the kind in the two top bits.
inline uint64_t tagged(ContactEvent::Kind kind, uint64_t key) {
  return key | (static_cast<uint64_t>(kind) << 62);
}

// Smallest τ > 0 with δ = w τ + a τ²/2 (gap δ > 0 closing at rate w with acceleration a).
double time_to_close(double gap, double w, double a) {
  const double disc = w * w + 2.0 * a * gap;
  if (disc < 0.0) return HUGE_VAL;
  const double denom = w + std::sqrt(disc);
  return denom > 0.0 ? 2.0 * gap / denom : HUGE_VAL;
}

}  // namespace

struct CvodeIntegrator::Impl {
  // A candidate contact and its frozen mode (cvode.hpp).
  struct Contact {
    ContactEvent::Kind kind;
    int i, j;
    uint64_t key;            // tagged key
    uint8_t image = kNoImage;  // the periodic image of a pair or bump (ForceField's, fixed per build)
    const ContactLaw* law;
    double contact_time;     // s, Walton t_c of this pair
    double d_min;            // m, the flowing sphere's diameter, the smaller of a pair's (watchdog)
    NormalBranch branch = NormalBranch::separated;
    double alpha_max = 0.0;  // m (on the loading branch α_max = α)
    bool sliding = false;
    double t_star = 0.0;     // τ* = T*/(μN), 1 (TangentialHistory::t_star)
    Vec3 s_ref = Vec3::Zero();
    int slot = -1;
    // Per-contact scales of its root functions (cvode.hpp): the overlap scale α_s (m) and the
    // normal speed scale v_s (m/s); their noise is (rtol + atol) times these.
    double len_scale = 0, vel_scale = 0;
    double mstar = 0;        // kg, reduced mass
    uint8_t masked = 0;      // bit r: root r masked (it fired and has not yet moved away)
  };
  struct Geometry {
    double alpha, alpha_dot, dist;
    Vec3 n, ndot, vrel;
  };

  CvodeSettings set;
  IntegratorCounters ctr;
  CvodeCounters cc;
  bool logging = false;
  std::vector<CvodeEvent> log;

  // SUNDIALS objects.
  SUNContext sunctx = nullptr;
  void* mem = nullptr;
  N_Vector y = nullptr, dky = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  SUNNonlinearSolver NLS = nullptr;
  int registered_roots = -1;
  std::string last_message;
  std::exception_ptr pending;
  struct Raw {
    long nst = 0, nfe = 0, nfels = 0, nje = 0, nni = 0, netf = 0, ncfn = 0, nge = 0;
  } raw;

  // The problem.
  ForceField* dyn = nullptr;
  int n = 0;         // particles
  int capacity = 0;  // slots
  std::vector<double> z;   // the ODE state; y wraps its storage
  std::vector<double> acc; // dz/dt at the current time (velocity part used by the step cap)
  std::vector<int> free_slots;
  std::vector<Contact> contacts;
  std::size_t n_pairs = 0, n_bumps = 0;
  std::vector<double> gtrue;
  std::vector<int> rootdir, rootsfound;
  double length_scale = 1, velocity_scale = 1, omega_scale = 1, force_scale = 1, tc_min = 1;
  double scene_speed = 1;  // V_s, m/s: frame-independent velocity scale of the scene (scales())
  // m: the round-off of a coordinate, 16·u·max|x_i| (the position weight's own term, cvode.hpp): no
  // overlap root can be located closer than this, however tight the tolerances.
  double position_noise = 0;
  // Stall watch (cvode.hpp): the time and step count at the last mark of progress.
  double t_mark = 0;
  long steps_mark = 0;
  int last_event_contact = -1;
  long stall_steps = kStallSteps;
  double t_anchor = 0;  // the last contact start (or setup)
  // Penetration (a separated candidate found overlapping at a step end): the step is redone from
  // its start z0 with a stop time at half its length, so that the start root is located.
  std::vector<double> z0;
  double retry_cap = HUGE_VAL;
  int retries = 0;
  double t_cur = 0, h_last = 0;
  bool ready = false;
  bool stale = false;  // the problem changed outside (particle removed)
  long rebuilds_seen = -1;
  std::vector<ContactEvent> started;

  explicit Impl(CvodeSettings s) : set(s) { check(SUNContext_Create(nullptr, &sunctx), "SUNContext_Create"); }
  ~Impl() {
    free_solver();
    if (sunctx) SUNContext_Free(&sunctx);
  }

  // ---- the one SUNDIALS status check ----
  void check(int flag, const char* call) {
    if (flag >= 0) return;
    const bool ls = std::strncmp(call, "CVodeSetLinearSolver", 20) == 0 || std::strncmp(call, "CVodeGetNumJac", 14) == 0 ||
                    std::strncmp(call, "CVodeGetNumLin", 14) == 0;
    char* nm = ls ? CVodeGetLinReturnFlagName(flag) : CVodeGetReturnFlagName(flag);
    const std::string name = nm ? nm : "?";
    std::free(nm);
    std::string msg = fmt::format("{} failed with {} ({}) at t = {:.9g} s, step {}", call, name, flag, t_cur, ctr.steps);
    if (!last_message.empty()) msg += ": " + last_message;
    throw std::runtime_error(msg);
  }
  template <class P>
  P check_ptr(P p, const char* call) {
    if (!p) throw std::runtime_error(fmt::format("{} failed (returned NULL)", call));
    return p;
  }

  // ---- sizes and views ----
  int len() const { return 9 * n + 3 * capacity; }
  double* slot_ptr(double* zz, int slot) const { return zz + 9 * n + 3 * slot; }
  const double* slot_ptr(const double* zz, int slot) const { return zz + 9 * n + 3 * slot; }
  const Model& model() const { return dyn->model(); }
  const Particles& parts() const { return dyn->particles(); }

  // Boundary positions and velocities at one time, shared by all contacts evaluated at it.
  mutable double motion_t = NAN;
  mutable std::vector<Vec3> wall_point, wall_velocity;
  mutable Vec3 sieve_shift = Vec3::Zero(), sieve_velocity = Vec3::Zero();
  void boundaries_at(double t) const {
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

  // ---- geometry of a contact at (t, z): the force loop's kernel (forces/contact_geometry.hpp) ----
  Geometry geometry(const Contact& c, double t, const double* zz) const {
    boundaries_at(t);
    const double* x = zz;
    const double* v = zz + 3 * n;
    const double* w = zz + 6 * n;
    const auto& R = parts().radius;
    ContactFrame f;
    Vec3 u;  // v_i − v_j of the centres
    if (c.kind == ContactEvent::wall) {
      f = plane_frame(load3(x, c.i), R[c.i], wall_point[c.j], model().walls[c.j].normal);
      u = load3(v, c.i) - wall_velocity[c.j];
    } else if (c.kind == ContactEvent::pair) {
      const Vec3 d = separation(load3(x, c.j), load3(x, c.i), dyn->image_shifts()[c.image]);
      f = sphere_frame(d, d.squaredNorm(), R[c.i] + R[c.j]);
      u = load3(v, c.i) - load3(v, c.j);
    } else {
      const Vec3 d = separation(dyn->bump_centres()[c.j] + sieve_shift, load3(x, c.i), dyn->image_shifts()[c.image]);
      f = sphere_frame(d, d.squaredNorm(), R[c.i] + dyn->bump_radius());
      u = load3(v, c.i) - sieve_velocity;
    }
    Geometry g;
    g.n = f.n;
    g.alpha = f.alpha;
    g.dist = f.dist;
    g.alpha_dot = overlap_rate(f.n, u);
    g.ndot = c.kind == ContactEvent::wall ? Vec3(Vec3::Zero()) : normal_rate(f, g.alpha_dot, u);
    g.vrel = u;
    if (dyn->rotation()) {
      if (c.kind == ContactEvent::pair) add_rolling(g.vrel, R[c.i] * load3(w, c.i) + R[c.j] * load3(w, c.j), f.n);
      else add_rolling(g.vrel, R[c.i], load3(w, c.i), f.n);
    }
    return g;
  }

  // Normal force and its rate: the frozen branch (events) or the mode decided from α (no events).
  void normal(const Contact& c, const Geometry& g, double& N, double& Ndot) const {
    const WaltonNormalLaw& law = c.law->normal;
    if (set.events) {
      N = branch_force(law, c.branch, g.alpha, c.alpha_max);
      Ndot = branch_stiffness(law, c.branch) * g.alpha_dot;
      return;
    }
    if (g.alpha <= 0.0) {
      N = Ndot = 0.0;
      return;
    }
    const NormalResult r = walton_normal(law, g.alpha, c.alpha_max);
    N = r.force;
    Ndot = (r.on_loading_line ? law.k1 : (N > 0.0 ? law.k2 : 0.0)) * g.alpha_dot;
  }

  bool tangential_active(const Contact& c, double N) const {
    if (c.slot < 0) return false;
    if (set.events) return c.branch == NormalBranch::loading || c.branch == NormalBranch::unloading;
    return N > 0.0;
  }

  TangentialRate tangential(const Contact& c, const Geometry& g, double N, double Ndot, const double* zz) const {
    const Vec3 stored = load3(slot_ptr(zz, c.slot), 0);
    const WaltonBraunLaw& law = c.law->tangential;
    const bool sliding =
        set.events ? c.sliding : decide_sliding(law, N, Ndot, g.n, g.ndot, g.vrel, stored, c.t_star, set.rtol);
    return tangential_rate(law, N, Ndot, g.n, g.ndot, g.vrel, stored, c.t_star, sliding, set.rtol);
  }

  // ---- the right-hand side: a pure function of (t, z) and the frozen modes ----
  void rhs(double t, const double* zz, double* zd) const {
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

  // ---- root functions: true values, each positive while its mode holds ----
  void contact_roots(const Contact& c, double t, const double* zz, double* gk) const {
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
  void root_values(double t, const double* zz, double* g) const {
    for (std::size_t k = 0; k < contacts.size(); ++k) contact_roots(contacts[k], t, zz, g + kRoots * k);
  }

  // Noise level of root r of contact c: (rtol + atol) times the contact's own scale of that
  // quantity (cvode.hpp). Positions are held to (rtol + atol)·L with L ≤ α_s (scales()), so an
  // overlap-type root is known to about tol·α_s; the release root starts at e²·α_max, which is
  // below tol·α_s for e² < tol, and must therefore never be masked for being small (only the root
  // that fired is masked, switch_contact()).
  // The contact's own scales are floored by what the error weights resolve at all (scales()):
  // positions to tol·L, velocities to rtol·V_s + atol·V, stored forces to tol·K1·L; below that a
  // root's sign is integration noise (at the start of a frictional contact μN is below it, and a
  // smaller threshold made stick and slide alternate at every step).
  double root_noise(const Contact& c, int r) const {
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
  // The contact's scales from its normal approach speed w (m/s) when it starts: α_s = w·√(m*/K1)
  // (the loading peak of a free impact at speed w), v_s = the relative speed. Floored at 1e-3 of
  // the scene speed V_s, so that a grazing start does not make every noise level zero.
  void start_scales(Contact& c, double w, double speed) const {
    const double floor = 1e-3 * scene_speed;
    c.len_scale = std::max(w, floor) * std::sqrt(c.mstar / c.law->normal.k1);
    c.vel_scale = std::max(speed, floor);
  }

  // ---- error weights (cvode.hpp) ----
  // The whole weight setup is here and in scales(). Positions and velocities get tolerances
  // that do not depend on the Galilean frame: a position's size is meaningless (an arbitrary
  // origin) and so is a velocity's (an arbitrary frame: a uniform drift of 5 m/s made rtol·|v_i|
  // 37 % costlier and the contact time 14–400× less accurate), so both use scene scales,
  // (rtol + atol)·L and rtol·V_s + atol·V. Angular velocities and tangential forces are
  // frame-independent and keep the relative term.
  void weights(const double* zz, double* w) const {
    const int n3 = 3 * n;
    // (rtol + atol)·L plus the round-off of the coordinate itself (cvode.hpp): at rtol = 1e-13 and
    // L = 8e-6 m the first term alone is 8e-19 m, one ulp of a coordinate of 0.006 m.
    const double ax = (set.rtol + set.atol) * length_scale, ru = kPositionRoundoffUlps * DBL_EPSILON;
    const double wv = 1.0 / (set.rtol * scene_speed + set.atol * velocity_scale);
    for (int k = 0; k < n3; ++k) w[k] = 1.0 / (ax + ru * std::abs(zz[k]));
    for (int k = n3; k < 2 * n3; ++k) w[k] = wv;
    for (int k = 2 * n3; k < 3 * n3; ++k) w[k] = 1.0 / (set.rtol * std::abs(zz[k]) + set.atol * omega_scale);
    for (int k = 3 * n3; k < len(); ++k) w[k] = 1.0 / (set.rtol * std::abs(zz[k]) + set.atol * force_scale);
  }

  // ---- callbacks ----
  static int rhs_cb(realtype t, N_Vector yv, N_Vector ydot, void* user) {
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
  static int root_cb(realtype t, N_Vector yv, realtype* gout, void* user) {
    auto* self = static_cast<Impl*>(user);
    try {
      self->root_values(t, N_VGetArrayPointer(yv), gout);
      for (std::size_t k = 0; k < self->contacts.size(); ++k)
        if (const uint8_t m = self->contacts[k].masked)
          for (int r = 0; r < kRoots; ++r)
            if (m & (1u << r)) gout[kRoots * k + r] = 1.0;  // masked (cvode.hpp)
      return 0;
    } catch (...) {
      self->pending = std::current_exception();
      return -1;
    }
  }
  static int ewt_cb(N_Vector yv, N_Vector ewt, void* user) {
    static_cast<Impl*>(user)->weights(N_VGetArrayPointer(yv), N_VGetArrayPointer(ewt));
    return 0;
  }
  static void err_cb(int, const char* module, const char* function, char* msg, void* user) {
    static_cast<Impl*>(user)->last_message = fmt::format("{}/{}: {}", module, function, msg);
  }
  void rethrow_pending() {
    if (pending) {
      auto e = pending;
      pending = nullptr;
      std::rethrow_exception(e);
    }
  }

  // ---- CVODE memory ----
  void free_solver() {
    if (mem) CVodeFree(&mem);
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

  void create_solver(double t) {
    harvest();
    free_solver();
    y = check_ptr(N_VMake_Serial(len(), z.data(), sunctx), "N_VMake_Serial");
    dky = check_ptr(N_VNew_Serial(len(), sunctx), "N_VNew_Serial");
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
    register_roots();
    ++ctr.reinitialisations;
  }

  void register_roots() {
    if (!set.events) return;
    const int nr = static_cast<int>(kRoots * contacts.size());
    if (nr != registered_roots) {
      check(CVodeRootInit(mem, nr, nr > 0 ? root_cb : nullptr), "CVodeRootInit");
      rootdir.assign(nr, -1);  // only decreasing crossings: a function leaving its mode's domain
      rootsfound.assign(nr, 0);
      if (nr > 0) check(CVodeSetRootDirection(mem, rootdir.data()), "CVodeSetRootDirection");
      registered_roots = nr;
    }
  }

  // Re-initialise at t from z (same length), or build new memory when the length changed.
  void restart(double t) {
    if (!mem || static_cast<int>(N_VGetLength(y)) != len() || N_VGetArrayPointer(y) != z.data()) {
      ++cc.pool_resizes;
      create_solver(t);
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

  void harvest() {
    if (!mem) return;
    Raw r;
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
  }

  // ---- slots ----
  int take_slot() {
    if (free_slots.empty()) grow_pool();
    const int s = free_slots.back();
    free_slots.pop_back();
    store3(slot_ptr(z.data(), s), 0, Vec3::Zero());
    return s;
  }
  void give_slot(Contact& c) {
    if (c.slot < 0) return;
    store3(slot_ptr(z.data(), c.slot), 0, Vec3::Zero());
    free_slots.push_back(c.slot);
    c.slot = -1;
  }
  void grow_pool() {
    const int old = capacity;
    capacity = std::max(kMinSlots, 2 * capacity);
    z.resize(len(), 0.0);  // slots are last: the particle part is unchanged
    acc.resize(len(), 0.0);
    for (int s = capacity - 1; s >= old; --s) free_slots.push_back(s);
  }

  // ---- contact lists ----
  Contact make_contact(ContactEvent::Kind kind, int i, int j, uint64_t key, uint8_t image = kNoImage) const {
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
  void build_contacts(double t, const std::vector<double>& old_slots) {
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
  bool same_candidates() const {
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
  void classify(Contact& c, double t, const ContactHistory& h) {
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

  void note(double t, const Contact& c, int root, NormalBranch from, bool late) {
    if (logging) log.push_back({t, {c.kind, c.i, c.j}, root, from, c.branch, c.sliding, late});
  }

  // ---- (re)building everything from ForceField and the State ----
  void setup(State& s, double t) {
    for (const ContactLaw& law : dyn->model().laws)
      if (!cvode_supports(law))
        throw std::invalid_argument("CvodeIntegrator: only the Walton normal laws with walton_braun or no tangential law");
    std::vector<double> old_slots;
    if (ready) old_slots.assign(z.begin() + 9 * n, z.end());
    if (dyn->rebuilds() == 0) {
      dyn->rebuild_neighbors(s, t);
      ++ctr.neighbor_rebuilds;
    }
    n = static_cast<int>(s.size());
    if (dyn->model().needs_rotation()) capacity = std::max(capacity, kMinSlots);  // μ = 0: no slots
    z.assign(len(), 0.0);
    acc.assign(len(), 0.0);
    std::copy(s.data().begin(), s.data().begin() + 9 * n, z.begin());
    t_cur = t;
    scales();  // from the state: the scene speed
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
    t_mark = t_anchor = t;
    steps_mark = ctr.steps;
    retries = 0;
    retry_cap = HUGE_VAL;
    last_event_contact = -1;
  }

  // Scales of the error weights (cvode.hpp). V_s, the scene speed, is frame-independent: the
  // largest relative speed in the initial state (the spread of the particle velocities, and each
  // particle against each plane wall), the boundaries' velocity amplitudes and √(g·d_min); the
  // natural V = L√(K1/m*) when all of these are zero. The overlap scale is
  // L = min(1e-3·d_min, V_s·√(m*_min/K1_max)): the impact overlap α = v√(m*/K1) of the stiffest,
  // lightest pair at the scene speed, where that is below 1e-3 d (a glass sphere of 4 mm at
  // K1 = 1e9 N/m overlaps 2.7e-7 m at 1 m/s, 15× less than 1e-3 d), so that positions and hence
  // overlaps are held to (rtol + atol)·L ≤ (rtol + atol)·α.
  void scales() {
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
    for (int k3 = 0; k3 < 3 * n; ++k3) x_max = std::max(x_max, std::abs(z[k3]));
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

  bool needs_setup(const State& s, double t) const {
    if (!ready || stale || static_cast<int>(s.size()) != n || dyn->rebuilds() != rebuilds_seen || t != t_cur) return true;
    return std::memcmp(s.data().data(), z.data(), sizeof(double) * 9 * n) != 0;
  }

  // ---- the true root values at t (masks are per contact, switch_contact()) ----
  void update_masks(double t, bool) {
    if (!set.events) return;
    const std::size_t nr = kRoots * contacts.size();
    gtrue.resize(nr);
    root_values(t, z.data(), gtrue.data());
  }

  // ---- switches ----
  void switch_contact(Contact& c, const bool fired[kRoots], double t, bool late) {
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
  bool noop_slide(const Contact& c, int r, double t) const {
    if (r != 3 || c.sliding || c.slot < 0) return false;
    const Geometry g = geometry(c, t, z.data());
    double N, Ndot;
    normal(c, g, N, Ndot);
    if (!tangential_active(c, N)) return false;
    return tangential(c, g, N, Ndot, z.data()).slide_margin < 0.0;
  }

  double late_threshold(const Contact& c, int r) const {
    const bool touching = c.branch == NormalBranch::loading || c.branch == NormalBranch::unloading;
    if ((r == 0 && touching) || (r == 2 && c.branch == NormalBranch::unloading)) return 0.0;
    return -root_noise(c, r);
  }

  // Applies the roots that fired, then settles each touched contact: a switch can leave another
  // of its functions already below −ε (a chain, e.g. released → separated when e = 1).
  void apply(double t, const std::vector<int>& fired_index, bool late) {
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
  bool step_end_events(double t) {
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

  // Step-end history update without events (cvode.hpp). Returns true when CVODE must restart.
  bool step_end_no_events(double t) {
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

  // ---- step caps ----
  // No contact may begin and end inside one step: for each separated candidate, the time τ to
  // close its gap at the current approach speed and acceleration; a step ends by max(τ/2, t_c/8).
  double approach_cap(double t) const {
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
  double neighbour_cap() const {
    const std::vector<double>& xb = dyn->positions_at_build();
    if (xb.size() != static_cast<std::size_t>(3 * n)) return 0.0;
    const double half = 0.5 * dyn->skin();
    const double* x = z.data();
    const double* v = z.data() + 3 * n;
    const double* a = acc.data() + 3 * n;
    double cap = HUGE_VAL;
    for (int i = 0; i < n; ++i) {
      const double room = half - (load3(x, i) - load3(xb.data(), i)).norm();
      if (room <= 0.0) return 0.0;
      cap = std::min(cap, kCapShare * time_to_close(room, load3(v, i).norm(), load3(a, i).norm()));
    }
    return cap;
  }
  bool neighbour_margin_used() const {
    const std::vector<double>& xb = dyn->positions_at_build();
    if (xb.size() != static_cast<std::size_t>(3 * n)) return true;
    const double limit = kRebuildShare * 0.5 * dyn->skin();
    for (int i = 0; i < n; ++i)
      if ((load3(z.data(), i) - load3(xb.data(), i)).squaredNorm() > limit * limit) return true;
    return false;
  }

  // ---- histories back into ForceField (same keys), for checkpoints and diagnostics ----
  void write_histories(double t) {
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

  // ---- faults: what went wrong, where, and what to change ----
  std::string describe(const Contact& c) const {
    const auto& id = parts().id;
    std::string who = c.kind == ContactEvent::pair   ? fmt::format("particle id {} – particle id {}", id[c.i], id[c.j])
                      : c.kind == ContactEvent::bump ? fmt::format("particle id {} – sieve bump {}", id[c.i], c.j)
                                                     : fmt::format("particle id {} – wall {}", id[c.i], c.j);
    const Geometry g = geometry(c, t_cur, z.data());
    return fmt::format("{} ({}{}, overlap {:.3g} m, α_max {:.3g} m, contact time {:.3g} s)", who, to_string(c.branch),
                       c.slot >= 0 ? (c.sliding ? ", sliding" : ", sticking") : "", g.alpha, c.alpha_max, c.contact_time);
  }
  // The contact to name: the one that switched last, else the touching one with the shortest t_c.
  const Contact* culprit() const {
    if (last_event_contact >= 0 && last_event_contact < static_cast<int>(contacts.size())) return &contacts[last_event_contact];
    const Contact* best = nullptr;
    for (const Contact& c : contacts)
      if (c.branch != NormalBranch::separated && (!best || c.contact_time < best->contact_time)) best = &c;
    return best;
  }
  std::vector<int64_t> culprit_ids() const {
    const Contact* c = culprit();
    if (!c) return {};
    std::vector<int64_t> ids{parts().id[c->i]};
    if (c->kind == ContactEvent::pair) ids.push_back(parts().id[c->j]);
    return ids;
  }
  [[noreturn]] void fault(const std::string& what) const {
    const Contact* c = culprit();
    throw NumericalFault(NumericalFault::Kind::integrator,
                         what + (c ? "; contact: " + describe(*c) : std::string("; no contact")), t_cur, ctr.steps,
                         culprit_ids(), nullptr);
  }
  // A failed CVode call: a NumericalFault (exit 1) that names the flag, the contact and the remedy.
  [[noreturn]] void step_failed(int flag) {
    char* nm = CVodeGetReturnFlagName(flag);
    const std::string name = nm ? nm : "?";
    std::free(nm);
    const std::string remedy =
        flag == CV_TOO_MUCH_ACC
            ? fmt::format("rtol = {:.3g}, atol = {:.3g} ask for more than double precision gives here: raise them", set.rtol, set.atol)
            : fmt::format("the contact law is too stiff or too kinked for rtol = {:.3g}, atol = {:.3g}: tighten them, try method = \"{}\", "
                          "or use the fixed step (kind = \"fixed\")",
                          set.rtol, set.atol, set.method == Multistep::bdf ? "adams" : "bdf");
    std::string msg = fmt::format("CVode failed with {} ({}) at t = {:.9g} s, step {}", name, flag, t_cur, ctr.steps);
    if (!last_message.empty()) msg += ": " + last_message;
    fault(msg + "; " + remedy);
  }
  // Stall guard (kStallSteps): a Zeno sequence of switches or steps shrinking without end.
  void watch_progress() {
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
  // A separated candidate overlapping by more than its noise at the end of a step whose start
  // had it apart: CVODE stepped over its start root (masked, or inside an interval the root test
  // did not resolve). Returns its index, or −1.
  int penetrated(double t0, double t1) const {
    for (std::size_t k = 0; k < contacts.size(); ++k) {
      const Contact& c = contacts[k];
      if (c.branch != NormalBranch::separated) continue;
      if (geometry(c, t1, z.data()).alpha <= root_noise(c, 0)) continue;
      // Apart at the start (strictly: CVODE sees no crossing from an exact zero): redo the step.
      if (geometry(c, t0, z0.data()).alpha < 0.0) return static_cast<int>(k);
    }
    return -1;
  }

  // ---- one CVODE step ----
  void step_once(State& s, double t_stop) {
    const double t0 = t_cur;
    if (neighbour_margin_used()) {  // e.g. a state changed between calls
      dyn->rebuild_neighbors(s, t0);
      ++ctr.neighbor_rebuilds;
      rebuilds_seen = dyn->rebuilds();
      std::copy(s.data().begin(), s.data().begin() + 9 * n, z.begin());
      std::vector<double> old_slots(z.begin() + 9 * n, z.end());
      build_contacts(t0, old_slots);
      restart(t0);
    }
    const double cap = std::min({approach_cap(t0), neighbour_cap(), retry_cap});
    double tstop = t_stop > t0 ? t_stop : t0 + (h_last > 0 ? h_last : tc_min / 10);
    const bool capped = t0 + cap < tstop;
    if (capped) tstop = t0 + cap;
    if (tstop < HUGE_VAL) check(CVodeSetStopTime(mem, tstop), "CVodeSetStopTime");
    const double tout = tstop < HUGE_VAL ? tstop : t0 + 1.0;
    realtype tret = t0;
    last_message.clear();
    if (set.events) z0 = z;
    const int flag = CVode(mem, tout, y, &tret, CV_ONE_STEP);
    rethrow_pending();
    if (flag < 0) step_failed(flag);
    harvest();
    t_cur = tret;
    h_last = tret - t0;
    if (capped && tret == tstop) ++cc.capped_steps;
    watch_progress();
    if (set.events) {
      // Penetration: redo the step from its start, capped at half its length, with the start
      // root armed, until the root finder locates the start (after kMaxRetries halvings the
      // contact starts late, here, by step_end_events).
      const int k = penetrated(t0, tret);
      if (k >= 0 && retries < kMaxRetries) {
        std::copy(z0.begin(), z0.end(), z.begin());
        t_cur = t0;
        retry_cap = 0.5 * (tret - t0);
        ++retries;
        ++cc.rejected_steps;
        contacts[k].masked &= static_cast<uint8_t>(~1u);
        rhs(t0, z.data(), acc.data());
        restart(t0);
        return;
      }
    }
    retries = 0;
    retry_cap = HUGE_VAL;
    check(CVodeGetDky(mem, tret, 1, dky), "CVodeGetDky");
    std::copy(N_VGetArrayPointer(dky), N_VGetArrayPointer(dky) + len(), acc.begin());
    bool again = false;
    if (flag == CV_ROOT_RETURN) {
      check(CVodeGetRootInfo(mem, rootsfound.data()), "CVodeGetRootInfo");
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
        apply(tret, rootsfound, false);
        again = true;
      } else {
        again = step_end_events(tret);
      }
    } else if (set.events) {
      again = step_end_events(tret);
    } else {
      again = step_end_no_events(tret);
    }
    // Neighbour-list upkeep between steps; a rebuild may wrap positions and changes the list.
    std::copy(z.begin(), z.begin() + 9 * n, s.data().begin());
    bool rebuilt = dyn->maintain_neighbors(s, tret, std::max(h_last, 0.0));
    if (!rebuilt && neighbour_margin_used()) {
      dyn->rebuild_neighbors(s, tret);
      rebuilt = true;
    }
    if (rebuilt) {
      ++ctr.neighbor_rebuilds;
      rebuilds_seen = dyn->rebuilds();
      // The same candidates and no wrapped position: CVODE goes on as it was.
      const bool moved = std::memcmp(s.data().data(), z.data(), sizeof(double) * 9 * n) != 0;
      if (moved || !same_candidates()) {
        std::copy(s.data().begin(), s.data().begin() + 9 * n, z.begin());
        std::vector<double> old_slots(z.begin() + 9 * n, z.end());
        build_contacts(tret, old_slots);
        again = true;
      }
    }
    if (again) restart(tret);
  }

  void advance(ForceField& d, State& s, double& t, double t_stop, EvaluationStats& stats) {
    const auto wall0 = std::chrono::steady_clock::now();
    dyn = &d;
    started.clear();
    if (needs_setup(s, t)) setup(s, t);
    for (;;) {
      step_once(s, t_stop);
      if (!(t_cur < t_stop) || t_stop - t_cur > kLandShare * h_last) break;
    }
    std::copy(z.begin(), z.begin() + 9 * n, s.data().begin());
    t = t_cur;
    fill_stats(stats);
    cc.wall_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  }

  void fill_stats(EvaluationStats& stats) const {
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
};

bool cvode_supports(const ContactLaw& law) {
  return law.walton() &&
         (law.tangential_model == TangentialModel::none || law.tangential_model == TangentialModel::walton_braun);
}

CvodeIntegrator::CvodeIntegrator(CvodeSettings settings) : impl_(std::make_unique<Impl>(settings)) {
  if (!(settings.rtol > 0) || !(settings.atol > 0))
    throw std::invalid_argument("CvodeIntegrator: rtol and atol must be positive");
  // The error test admits a local error of √n_y·(rtol·V_s + atol·V) per velocity component and
  // step (n_y ≥ 18 for two spheres, so ≥ 4·rtol·V_s): at rtol > 1e-2 that is a large part of the
  // impact speed itself, no step of a contact is resolved, and the energy balance is noise (the
  // extremes grid found 1–14 % gained at rtol = 0.1, e = 0.5, exit 0). Refused before any step.
  if (settings.rtol > kCvodeMaxRtol)
    throw std::invalid_argument(fmt::format(
        "CvodeIntegrator: rtol = {:.3g} is too loose to resolve a contact (the error test then allows a velocity error of "
        "more than {:.0f} % of the impact speed per step): use rtol <= {:g}",
        settings.rtol, 100 * 4 * settings.rtol, kCvodeMaxRtol));
}
CvodeIntegrator::~CvodeIntegrator() = default;

void CvodeIntegrator::advance(ForceField& dyn, State& s, double& t, double t_stop, EvaluationStats& stats) {
  impl_->advance(dyn, s, t, t_stop, stats);
}
const IntegratorCounters& CvodeIntegrator::counters() const { return impl_->ctr; }
std::string CvodeIntegrator::name() const {
  std::string s = impl_->set.method == Multistep::bdf ? "cvode_bdf" : "cvode_adams";
  if (!impl_->set.events) s += "_noevents";
  return s;
}
void CvodeIntegrator::on_particle_removed(std::size_t) { impl_->stale = true; }
double CvodeIntegrator::step_size() const { return impl_->h_last > 0 ? impl_->h_last : impl_->set.nominal_step; }
const CvodeSettings& CvodeIntegrator::settings() const { return impl_->set; }
const CvodeCounters& CvodeIntegrator::cvode_counters() const { return impl_->cc; }
void CvodeIntegrator::log_events(bool on) { impl_->logging = on; }
void CvodeIntegrator::stall_budget(long steps) { impl_->stall_steps = steps; }
const std::vector<CvodeEvent>& CvodeIntegrator::events() const { return impl_->log; }

}  // namespace sievedem
