// CvodeIntegrator's state (integrate/cvode.hpp): the SUNDIALS objects, the ODE state z and the
// table of candidate contacts with their frozen modes. The member functions are defined by part:
//   solver.cpp     the SUNDIALS objects, the one status check, create/restart/free, the
//                  callbacks, the right-hand side, error weights, one step and advance()
//   contacts.cpp   the candidate-contact table, slots, build_contacts/classify, scales, setup
//   events.cpp     root functions, masks and noise, switches, step-end events (and without them)
//   step_caps.cpp  the step caps, the penetration retry, the stall guard, the per-event budget and
//                  their faults
// A contact's geometry and forces at (t, z) are defined here, inline.
#pragma once
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nonlinearsolver.h>
#include <fmt/format.h>

#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "forces/contact_geometry.hpp"
#include "integrate/cvode.hpp"

namespace sievedem {

struct CvodeIntegrator::Impl {
  static constexpr int kRoots = 5;  // root functions per candidate contact (g0..g4, events.cpp)
  static constexpr long kStallSteps = 200000;  // the stall guard's budget of steps (step_caps.cpp)
  // The per-event budget (step_caps.cpp): steps shorter than kMinStepShare·√(m*/K1) of the contact
  // in charge, allowed between two switches.
  static constexpr double kMinStepShare = 1e-9;
  static constexpr long kEventSteps = 100000;

  // A candidate contact and its frozen mode (events.cpp).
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
    // Per-contact scales of its root functions (events.cpp): the overlap scale α_s (m) and the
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
  // Root-function calls since the last harvest(), counted in root_cb: ERK's count. SUNDIALS 6.4.1's
  // arkRootInit mallocs the root memory without setting its count (nge), so ERKStepGetNumGEvals can
  // return garbage (UBSan: a signed overflow in harvest()).
  long root_calls = 0;

  // The problem.
  ForceField* dyn = nullptr;
  int n = 0;         // particles
  int capacity = 0;  // slots
  std::vector<double> z;   // the ODE state; y wraps its storage
  // Local origins (issue 14, item 5), Adams and ERK (not BDF): z's first 3N entries are each coordinate's
  // displacement from xref (m), so that the round-off a step adds is u·|displacement|, not u·|x|.
  // xref is set from the state's positions at setup (and at a resume, so that restarts stay bit
  // for bit; a coordinate wrapped by a periodic rebuild gets a new one); solver.cpp says why not at
  // every event, and why not with BDF (xref = 0 there).
  std::vector<double> xref;
  std::vector<double> acc; // dz/dt at the current time (velocity part used by the step cap)
  std::vector<int> free_slots;
  std::vector<Contact> contacts;
  std::size_t n_pairs = 0, n_bumps = 0;
  std::vector<double> gtrue;
  std::vector<int> rootdir, rootsfound;
  mutable std::vector<uint8_t> slot_used;  // weights(): the slots that hold a contact's force
  double length_scale = 1, velocity_scale = 1, omega_scale = 1, force_scale = 1, tc_min = 1;
  double scene_speed = 1;  // V_s, m/s: frame-independent velocity scale of the scene (scales())
  // m: the round-off of a coordinate, 16·u·max|x_i| (the position weight's own term, solver.cpp): no
  // overlap root can be located closer than this, however tight the tolerances.
  double position_noise = 0;
  // Stall watch (step_caps.cpp): the time and step count at the last mark of progress.
  double t_mark = 0;
  long steps_mark = 0;
  int last_event_contact = -1;
  long stall_steps = kStallSteps;
  double t_anchor = 0;  // the last contact start (or setup)
  // Per-event budget (step_caps.cpp): steps below the minimum step since the last switch.
  long short_steps = 0;
  double t_event = 0;  // s, the last switch (or setup)
  long event_steps = kEventSteps;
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
  // A save to resume from at the next advance() (resume(), solver.cpp).
  bool resume_pending = false;
  CvodeIntegrator::Saved resume_from;

  template <class P>
  P check_ptr(P p, const char* call) {
    if (!p) throw std::runtime_error(fmt::format("{} failed (returned NULL)", call));
    return p;
  }

  // ---- local origins (solver.cpp) ----
  Vec3 ref3(int i) const { return load3(xref.data(), i); }
  void positions_out(double* s) const;        // s = xref + z: the absolute positions (m)
  bool positions_differ(const double* s) const;
  void positions_in(const double* s);         // from absolute positions s, keeping what is unchanged
  void set_origin(int k, double x);           // xref[k], z[k] for the absolute coordinate x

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

  // ---- a contact at (t, z), inline: the innermost code of the right-hand side and the roots ----
  // Geometry: the force loop's kernel (forces/contact_geometry.hpp).
  Geometry geometry(const Contact& c, double t, const double* zz) const {
    boundaries_at(t);
    const double* x = zz;
    const double* v = zz + 3 * n;
    const double* w = zz + 6 * n;
    const auto& R = parts().radius;
    ContactFrame f;
    Vec3 u;  // v_i − v_j of the centres
    // x holds displacements from xref (above): the large parts (reference against reference, wall
    // or bump) are subtracted first, the displacements after, so no absolute coordinate is rounded.
    if (c.kind == ContactEvent::wall) {
      f = plane_frame(load3(x, c.i), R[c.i], Vec3(wall_point[c.j] - ref3(c.i)), model().walls[c.j].normal);
      u = load3(v, c.i) - wall_velocity[c.j];
    } else if (c.kind == ContactEvent::pair) {
      const Vec3 d = separation(ref3(c.j), ref3(c.i), dyn->image_shifts()[c.image]) + (load3(x, c.j) - load3(x, c.i));
      f = sphere_frame(d, d.squaredNorm(), R[c.i] + R[c.j]);
      u = load3(v, c.i) - load3(v, c.j);
    } else {
      const Vec3 d = separation(Vec3(dyn->bump_centres()[c.j] + sieve_shift - ref3(c.i)), load3(x, c.i), dyn->image_shifts()[c.image]);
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

  // ---- solver.cpp ----
  explicit Impl(CvodeSettings s);
  ~Impl();
  bool erk() const { return set.method == Multistep::erk; }
  void check(int flag, const char* call);
  std::string flag_name(int flag, bool linear_solver) const;
  void rhs(double t, const double* zz, double* zd) const;
  void weights(const double* zz, double* w) const;
  static int rhs_cb(realtype t, N_Vector yv, N_Vector ydot, void* user);
  static int root_cb(realtype t, N_Vector yv, realtype* gout, void* user);
  static int ewt_cb(N_Vector yv, N_Vector ewt, void* user);
  static void err_cb(int, const char* module, const char* function, char* msg, void* user);
  void rethrow_pending();
  void free_solver();
  void create_solver(double t);
  void create_cvode(double t);
  void create_erk(double t);
  void register_roots();
  void restart(double t);
  void harvest();
  bool needs_setup(const State& s, double t) const;
  [[noreturn]] void step_failed(int flag);
  void set_stop_time(double tstop);
  int one_step(double tstop, double tout, realtype& tret);
  void derivative_at(double t);
  void root_info();
  void step_once(State& s, double t_stop);
  void advance(ForceField& d, State& s, double& t, double t_stop, EvaluationStats& stats);
  void fill_stats(EvaluationStats& stats) const;
  CvodeIntegrator::Saved save() const;
  void apply_resume(State& s, double t);

  // ---- contacts.cpp ----
  void boundaries_at(double t) const;
  void start_scales(Contact& c, double w, double speed) const;
  int take_slot();
  void give_slot(Contact& c);
  void grow_pool();
  Contact make_contact(ContactEvent::Kind kind, int i, int j, uint64_t key, uint8_t image = kNoImage) const;
  void build_contacts(double t, const std::vector<double>& old_slots);
  bool same_candidates() const;
  void classify(Contact& c, double t, const ContactHistory& h);
  void note(double t, const Contact& c, int root, NormalBranch from, bool late);
  void setup(State& s, double t);
  void start_solver(const State& s, double t, const std::vector<double>& old_slots, bool recompute_scales);
  void scales();
  void write_histories(double t);

  // ---- events.cpp ----
  void contact_roots(const Contact& c, double t, const double* zz, double* gk) const;
  void root_values(double t, const double* zz, double* g) const;
  double root_noise(const Contact& c, int r) const;
  void update_masks(double t, bool);
  void switch_contact(Contact& c, const bool fired[kRoots], double t, bool late);
  bool noop_slide(const Contact& c, int r, double t) const;
  double late_threshold(const Contact& c, int r) const;
  bool stuck_at_end(const Contact& c) const;
  void apply(double t, const std::vector<int>& fired_index, bool late);
  bool step_end_events(double t);
  bool step_end_no_events(double t);

  // ---- step_caps.cpp ----
  double approach_cap(double t) const;
  double neighbour_cap() const;
  bool neighbour_margin_used() const;
  std::string describe(const Contact& c) const;
  const Contact* culprit() const;
  std::vector<int64_t> culprit_ids() const;
  [[noreturn]] void fault(const std::string& what) const;
  void watch_progress();
  double min_step(const Contact& c) const;
  void watch_event_budget();
  int penetrated(double t0, double t1) const;
  bool redo_penetrated_step(double t0, double t1);
};

}  // namespace sievedem
