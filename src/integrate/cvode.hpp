// SUNDIALS CVODE (6.x, SUNContext API) on the same state vector and the same contact laws as the
// fixed-step schemes, with the switches of the piecewise force law as CVODE roots.
//
// ODE state  z = [positions 3N | velocities 3N | angular velocities 3N | tangential forces 3P]:
// the first 9N entries are State::data(), with Adams the positions as displacements from their
// values at setup (a local origin per coordinate, so that round-off is u·|displacement|, not
// u·|x|: cvode/impl.hpp, solver.cpp; State gets their sum); P contact slots (a pool of fixed capacity, grown by
// doubling) hold the tangential force of each touching frictional contact, dF/dt as in
// contact/tangential_walton_braun.hpp. Slots are handed out when a contact starts and returned
// when it ends; a change of slots, of the neighbour list, or of N re-initialises CVODE
// (CVodeReInit, or a new CVODE memory when the pool has to grow). method = erk runs ARKODE's
// explicit Runge–Kutta (ERKStep, Dormand–Prince 5(4)) on the same problem, with ERKStepReset for
// CVodeReInit (cvode/solver.cpp).
//
// The parts (src/integrate/cvode/): solver.cpp (the SUNDIALS objects, callbacks, error weights),
// contacts.cpp (the candidate contacts and their slots), events.cpp (the roots of each contact's
// frozen mode, or the updates without events), step_caps.cpp (what bounds a step, penetration and
// stalls).
//
// The tangential law is used with K_t = K0·max(1 − (T − T*)/(μN − T*), δ)^(1/3), δ = rtol: the cube
// root is not Lipschitz at the Coulomb cap and the force hugs a growing cap there; see
// contact/tangential_walton_braun.hpp for why and for the size of the change (below δ·(μN − T*)).
//
#pragma once
#include <cfloat>
#include <memory>
#include <string>
#include <vector>

#include "contact/contact_law.hpp"
#include "integrate/time_integrator.hpp"

namespace sievedem {

// adams, bdf: CVODE's linear multistep methods; erk: ARKODE's ERKStep, an explicit Runge–Kutta pair
// (one-step: a switch restarts it at no cost beyond its first stage; solver.cpp).
enum class Multistep { adams, bdf, erk };

// The tightest rtol and atol CVODE can deliver: 100·u (the scene reader's lower bound; scene/read_settings.cpp).
constexpr double kCvodeMinTolerance = 100 * DBL_EPSILON;
// The loosest rtol: above it the error test admits a velocity error of a large part of the impact
// speed per step and no contact is resolved (CvodeIntegrator's constructor, the scene reader).
constexpr double kCvodeMaxRtol = 1e-2;
// The loosest rtol for method erk. ERK's 5th-order steps are far longer at a loose tolerance (at
// 1e-2 an oblique pair at 80° took 4 steps in contact, 12 in all, against Adams's 21) and the
// unresolved contact gained energy instead of losing it: E_end/E_0 up to 1.29 at rtol 1e-2, 1.0015
// at 7e-3 (verification/extremes, --full, 3 and 1 of 243 cells), none at 5e-3, 3e-3, 1e-3 or
// below. 1e-3 keeps a factor 7 below the first wrong answer.
constexpr double kErkMaxRtol = 1e-3;
// The position weight's round-off term, in units of u·|x_i| (the error weights, cvode/solver.cpp).
constexpr double kPositionRoundoffUlps = 16;

struct CvodeSettings {
  Multistep method = Multistep::adams;  // adams: fixed-point iteration; bdf: Newton + dense LU; erk: ARKODE
  double rtol = 1e-6;    // at most 1e-2 (a looser one resolves no contact: the constructor refuses it)
  double atol = 1e-9;    // dimensionless, relative to the natural scales (above)
  double max_step = 0;   // s; 0 = none
  bool events = true;
  double nominal_step = 0;  // s, step_size() before the first step (make_integrator: 1e-6 t_c)
};

// Cost and event accounting beyond IntegratorCounters (cumulative over re-initialisations).
struct CvodeCounters {
  long rhs_evaluations = 0;         // CVODE's own calls (also in IntegratorCounters::force_evaluations)
  long jacobian_rhs_evaluations = 0;// difference-quotient Jacobian columns (also there)
  long root_evaluations = 0;        // root-function evaluations (each costs about one RHS)
  long nonlinear_iterations = 0;
  long late_events = 0;             // switches made at a step end (masked or grazing roots)
  long capped_steps = 0;            // steps shortened by the approach cap
  long rejected_steps = 0;          // steps redone because a separated candidate ended up overlapping
  long pool_resizes = 0;            // new CVODE memory for a larger slot pool (or a new N)
  long history_reinits = 0;         // events = false: re-initialisations after a history change
  double wall_seconds = 0;          // inside advance()
};

// One switch, for tests and verification (kept when event logging is on).
struct CvodeEvent {
  double t;
  ContactEvent contact;
  int root;             // 0..4 as above; −1 for the initial classification
  NormalBranch from, to;
  bool sliding;
  bool late;
};

// Whether the integrator has the switching roots of a law: the Walton normal laws with the
// Walton–Braun tangential law or none.
bool cvode_supports(const ContactLaw& law);

class CvodeIntegrator : public TimeIntegrator {
 public:
  explicit CvodeIntegrator(CvodeSettings settings);
  ~CvodeIntegrator() override;
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  // One CVODE step (CV_ONE_STEP) toward t_stop, never beyond it; it takes further steps in the
  // same call only to land on t_stop when less than 0.6 of the last step would remain. A t_stop
  // not after t is no stop: the step is then at most the last step's length.
  void advance(ForceField& dyn, State& s, double& t, double t_stop, EvaluationStats& stats) override;
  const IntegratorCounters& counters() const override;
  std::string name() const override;  // cvode_adams | cvode_bdf | arkode_erk, "_noevents" without events
  // The removal has already happened in ForceField and State; the next advance() rebuilds the
  // CVODE problem (modes and tangential forces are carried by contact key).
  void on_particle_removed(std::size_t k) override;
  void on_particle_added(const Vec3&) override;  // refused: the scene reader refuses a feed with CVODE
  double step_size() const override;  // the last step's length (s); nominal_step before the first

  const CvodeSettings& settings() const;
  const CvodeCounters& cvode_counters() const;
  void log_events(bool on);
  // Stall guard: the most steps allowed while the time advances less than 1e-2 of the shortest
  // contact time (default kStallSteps in cvode/impl.hpp); for tests.
  void stall_budget(long steps);
  // Per-event budget: the most steps shorter than 1e-9·√(m*/K1) of the contact in charge allowed
  // between two switches (default kEventSteps in cvode/impl.hpp, cvode/step_caps.cpp); for tests.
  void event_budget(long steps);
  const std::vector<CvodeEvent>& events() const;

  // Restarts bit for bit (checkpoints, procedure/checkpointing.cpp). save() is everything the
  // continuation depends on beyond the State and ForceField: the candidate table with each
  // contact's frozen mode, α_max, τ*, ŝ_ref, masks, root scales and stored tangential force, the
  // error-weight scales, the counters, the stall watch and the last step. resume() makes the next
  // advance() start CVODE afresh (new memory, order 1) from a save taken at the state's time, the
  // same way in the run that wrote it and in a new process that read it back, so that both
  // continue identically. A save of an integrator that never stepped resumes as a fresh setup.
  struct Saved {
    std::vector<double> real;
    std::vector<int64_t> integer;
  };
  Saved save() const;
  void resume(Saved saved);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sievedem
