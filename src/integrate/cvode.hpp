// SUNDIALS CVODE (6.x, SUNContext API) on the same state vector and the same contact laws as the
// fixed-step schemes, with the switches of the piecewise force law as CVODE roots.
//
// ODE state  z = [positions 3N | velocities 3N | angular velocities 3N | tangential forces 3P]:
// the first 9N entries are State::data(); P contact slots (a pool of fixed capacity, grown by
// doubling) hold the tangential force of each touching frictional contact, dF/dt as in
// contact/tangential_walton_braun.hpp. Slots are handed out when a contact starts and returned
// when it ends; a change of slots, of the neighbour list, or of N re-initialises CVODE
// (CVodeReInit, or a new CVODE memory when the pool has to grow).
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
// its end. ε is per contact: (rtol + atol) × the contact's own scale, α_s = w·√(m*/K1) from its
// approach speed w at the start, α_max once loading has ended, v_s its relative speed, K1·α_s for
// forces, floored by what the error weights resolve (tol·L, rtol·V_s + atol·V, tol·K1·L). A stick
// root that reaches the cap where sliding would not go on (m < 0) is masked without a switch (the
// stored force over the cap already acts as μN·F̂; stick → slide → stick at every step stalled).
// Penetration: a separated candidate found overlapping by more than ε at a step end that it began
// apart was stepped over; the step is redone from its start with a stop time at half its length
// (up to 40 halvings, then the contact starts late). Stalls: more than 2e5 steps without progress
// (1e-2 of the shortest contact time, or the time since the last contact start, whichever is less)
// and any failed CVode call are a NumericalFault (kind integrator) naming the contact, its branch
// and stick/slide mode, and what to change.
//
// Without events (`events = false`) CVODE integrates across the kinks: the RHS decides the mode
// from the state — walton_normal(α, α_max) with α_max the history of the last accepted step, and
// stick/slide from the stored force against μN — and changes no history. After each accepted
// step the histories are updated from the state at its end (α_max := walton_normal's, cleared on
// separation; slip reversal from the sign of v_t·ŝ_ref, then CVodeReInit as the RHS jumps; a new
// touching frictional contact gets a slot and CVodeReInit; a released contact's stored force is
// zeroed, μN = 0, also with CVodeReInit). A contact that starts inside a step has
// no tangential force until the end of that step, and a peak of α between two step ends is lost.
//
// The tangential law is used with K_t = K0·max(1 − (T − T*)/(μN − T*), δ)^(1/3), δ = rtol: the cube
// root is not Lipschitz at the Coulomb cap and the force hugs a growing cap there; see
// contact/tangential_walton_braun.hpp for why and for the size of the change (below δ·(μN − T*)).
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
// weight is 1/((rtol + atol)·L + 16·u·|x_i|), u = DBL_EPSILON, so that a scene far from the origin
// never asks for less than a few ulp of its coordinates: CVODE's too-much-accuracy test
// u·‖y‖_WRMS ≤ 1 then holds for positions by a factor 16), and velocities to rtol·V_s + atol·V
// whatever the frame.
#pragma once
#include <cfloat>
#include <memory>
#include <string>
#include <vector>

#include "contact/contact_law.hpp"
#include "integrate/time_integrator.hpp"

namespace sievedem {

enum class Multistep { adams, bdf };

// The tightest rtol and atol CVODE can deliver: 100·u (the scene reader's lower bound; scene/scene.cpp).
constexpr double kCvodeMinTolerance = 100 * DBL_EPSILON;
// The loosest rtol: above it the error test admits a velocity error of a large part of the impact
// speed per step and no contact is resolved (CvodeIntegrator's constructor, the scene reader).
constexpr double kCvodeMaxRtol = 1e-2;
// The position weight's round-off term, in units of u·|x_i| (above).
constexpr double kPositionRoundoffUlps = 16;

struct CvodeSettings {
  Multistep method = Multistep::adams;  // adams: fixed-point iteration; bdf: Newton + dense LU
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
  std::string name() const override;  // cvode_adams | cvode_bdf, "_noevents" without events
  // The removal has already happened in ForceField and State; the next advance() rebuilds the
  // CVODE problem (modes and tangential forces are carried by contact key).
  void on_particle_removed(std::size_t k) override;
  double step_size() const override;  // the last step's length (s); nominal_step before the first

  const CvodeSettings& settings() const;
  const CvodeCounters& cvode_counters() const;
  void log_events(bool on);
  // Stall guard: the most steps allowed while the time advances less than 1e-2 of the shortest
  // contact time (default kStallSteps in cvode.cpp); for tests.
  void stall_budget(long steps);
  const std::vector<CvodeEvent>& events() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sievedem
