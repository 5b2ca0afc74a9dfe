// Verification case two_sphere: head-on collision of two spheres under Walton's partially latching
// spring (thesis 2.2.1, eq. 2-2-1), μ = 0, no gravity, both fixed-step schemes, built from scene text
// with parse_scene and run in-process. Writes two_sphere.csv and two_sphere_orders.csv, prints the
// tables, exits 1 when a check fails (2 on a usage error).
//
// Exact answers (continuous time). m* = m1 m2/(m1 + m2), ω1 = √(K1/m*), ω2 = √(K2/m*) = ω1/e:
//   restitution        e = √(K1/K2)
//   force duration     t_c = π/(2ω1) + π/(2ω2) = (π/2)(1 + e)·√(m*/K1)
//   overlap duration   t_c + (1 − e²)/(e·ω1): F2 reaches 0 at α0 = α_max(1 − e²) while the spheres
//                      still overlap; they then separate force-free, at e·u0, until α = 0. So the
//                      "first to last evaluation with α > 0" is not t_c; t_c is the time the force acts.
//   thesis reset       normal_model = "walton_thesis_reset" resets α_max when F2 reaches 0 with α > 0,
//                      so the contact reloads on K1 from α_k and unloads again: a staircase of stairs
//                      at α_k = α_m(1 − e0²)^k, k ≥ 1, each returning ½K1·e0²·α_k² (area under its K2
//                      line). Summed: e² = e0² + (1 − e0²)²/(2 − e0²) in the limit dt → 0.
//
// Measurement. t_start: the incoming free-flight line of the overlap reaches α = 0 (exactly
// (k + φ)·dt by construction; recomputed from the initial state). t_end: the outgoing free-flight
// line (final positions and velocities, long after the force stopped) reaches α = α0 = (1 − K1/K2)·α*,
// α* the largest sampled overlap (the law's α_max): the end of the force, refined within its step.
// It reaches α = 0 at the end of the overlap. e = −u_out/u_in with u the relative normal velocity.
//
// Error theory (why second order, not first). Both schemes are one map here: with u_{k+½} the velocity
// that drifts x_k to x_{k+1}, symplectic Euler's v_{k+1} and velocity Verlet's v_{k+½} both obey
// u_{k+½} = u_{k−½} + dt·F(x_k)/m, x_{k+1} = x_k + dt·u_{k+½} (leapfrog), and u_{−½} = v0 because
// F(x_0) = 0. Positions, forces and the velocities after the contact are therefore identical; the
// schemes differ only in the velocity reported during contact (v_k = u_{k−½} for symplectic Euler,
// (u_{k−½} + u_{k+½})/2 for Verlet). For m*·α̈ = −K(α − c) the leapfrog map conserves exactly
//   I_k = ½m*·u_{k−½}·u_{k+½} + ½K(α_k − c)²,            (free flight: I = ½m*u²)
// and Walton's law is piecewise of that form (free | K1, c = 0 | K2, c = α0 | free), continuous in α.
// So I changes only where the law switches:
//   start, α_{j−1} ≤ 0 < α_j:            ΔI = +½K1·α_j·α_{j−1}                     (≤ 0)
//   turning point, grid of α*:           ΔI = −½K1·α*²·(1 − e²)     (K1α* = K2(α* − α0))
//   end, α_J > α0 ≥ α_{J+1}:             ΔI = −½K2·(α_J − α0)(α_{J+1} − α0)        (≥ 0)
// which gives e_num² exactly from the sampled overlaps ("identity", checked to round-off). With
// θ_s = α_j/(u0 dt), θ_e = (α_J − α0)/(|u_out| dt) and ½K1α*² = I + ½m*|u_{−}u_{+}|,
// |u_{−}u_{+}| = (K1α*/m*)²dt²(¼ − s²), s the offset of the discrete turning time from its grid point:
//   e_num² − e² = (ω1dt)²·B + O(dt³),  B = θ_e(1−θ_e) − e²θ_s(1−θ_s) − (1−e²)(¼ − s²).
// Each kink is a jump in dF/dα only (F itself is continuous), which costs O(dt²) in the impulse of
// that one step — the "(peak force rate)·dt²" of the kink argument, relative to m*u0 that is
// (ω1dt)²: second order, not C/n. (A jump in F itself, as in the thesis reset, gives an O(dt) impulse
// error: first order.) For integer n the contact lasts n(1 − (ω1dt)²/(24e)) steps, so θ_e = θ_s +
// O(δ_n), δ_n = π²(1+e)²/(96 e n), θ_s = 1 − φ, s = ⟨k + φ + n/(1+e)⟩ (signed distance to the nearest
// integer), B = (1 − e²)[φ(1−φ) + s² − ¼] + O(δ_n), and the bound derived here is
//   |Δe| ≤ (ω1dt)²/(2e)·[(1 − e²)/4 + δ_n],   ω1dt = π(1 + e)/(2n)           (e = 1: π⁴/(48n³))
// B vanishes for every φ when n/(1+e) is a half-integer (e = 0.6: n = 20 and 100): there the worst
// case over phases is O(dt³) and says nothing about the leading order, so the order fit skips the n
// whose sampled leading coefficient max_φ|B| is below a third of its bound (1 − e²)/4. The margin
// of 0.2 on the fitted order then covers the remaining spread of that coefficient (a factor ≤ 3
// over the fitted range: ln 3/ln(10000/50) = 0.21 for two end points, less in a least-squares fit
// over 4–6 points) and the O(1/n) relative higher-order terms (≤ 3 % of the error at n = 50).
// Contact duration: leapfrog turns a harmonic quarter period into one short by (ωdt)²/24
// (sin(ω̃dt/2) = ωdt/2); kinks change amplitudes, not these amplitude-independent quarter periods,
// and the late switch at the turning point shifts loading and unloading quarters by opposite
// amounts (same deceleration K1α* = K2(α* − α0) on both sides), so Δt_c/t_c = −(ω1dt)²/(24e) +
// O(dt³), independent of the phase: second order. Energy with e = 1 (μ = 0): after/before equals
// e_num², third order for integer n (θ_e = θ_s), second order for other n (θ_e − θ_s arbitrary);
// during contact E − I is ½K·dt·α_k·u_{k−½} for symplectic Euler (first order, ≤ ω1dt/2 relative) and
// ½K·α_k²(ωdt)²/4 for Verlet (second order, ≤ (ω1dt)²/4), plus the start kink's (ω1dt)²/4.
// Thesis reset, discrete: a reset is seen at the first grid point past a stair's end and the next
// loading acts one evaluation later, losing an impulse of ½ to 3/2 of K1·α_k·dt per stair. With the
// separation speed ≤ e·u0 and α_m = u0/ω1 this bounds the shortfall by
//   e_lim − e_num ≤ (3/2)·ω1dt·(1 − e0²)/e0²       (first order; not reached: late stairs lose less).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "forces/force_field.hpp"
#include "integrate/fixed_step.hpp"
#include "scene/scene.hpp"
#include "run/simulation.hpp"
#include "../output_file.hpp"

using sievedem::verification::open_output;

namespace {

using namespace sievedem;

constexpr double kDensity = 1200.0;    // kg/m³
constexpr double kStiffness = 1.55e5;  // K1, N/m
constexpr double kApproachSpeed = 1.0; // relative normal velocity before impact, m/s
constexpr int kWholeSteps = 2;         // k: whole free steps before the contact begins
constexpr double kIdentityTolerance = 1e-9;   // |e − e_identity|: round-off of ~1e4 steps
constexpr double kBoundAllowance = 1.05;      // bounds are leading order: O(1/n) relative terms
constexpr double kOrderMargin = 0.2;
constexpr double kCoefficientFloor = 1.0 / 3.0;  // order fit: skip n with max_φ|B| < ⅓ bound

struct PairGeometry {
  const char* name;
  double d1, d2;  // m
};

struct Study {
  const char* name;        // walton | thesis_reset | elastic_offgrid
  NormalModel model;
  std::vector<double> e;
  std::vector<double> n;   // steps per collision t_c/dt
  bool both_pairs;
};

struct RunResult {
  double e = 0;              // measured restitution
  double t_force = 0;        // s, refined force duration
  double t_overlap = 0;      // s, refined overlap duration
  double e_identity = 0;     // e from the exact leapfrog energy identity (walton model only)
  double energy_contact = 0; // max |E − E0|/E0 during contact (e = 1 only)
  double b_coefficient = 0;  // leading-order B of this phase (from φ, n, e)
  // Round-off allowances: every step rounds each position to ½ulp(x) and each velocity to ½ulp(v),
  // and in free flight these roundings repeat with the same sign (constant increments), so they add.
  double roundoff_e = 0;     // ≤ 2 kicks per step · ulp(v)/u0
  double roundoff_t = 0;     // relative: steps · ulp(x)/(|u_out|·t_c), two particles at ½ulp each
};

double sphere_mass(double d) { return kDensity * M_PI * d * d * d / 6.0; }

std::string number(double x) { return fmt::format("{:.17e}", x); }

// Scene text of one run: sphere 1 on the left moving right, centre of mass at rest at the origin.
std::string scene_text(const PairGeometry& p, double e, NormalModel model, Scheme scheme, double dt,
                       double gap) {
  const double m1 = sphere_mass(p.d1), m2 = sphere_mass(p.d2), M = m1 + m2;
  const double sep = 0.5 * (p.d1 + p.d2) + gap;
  return fmt::format(
      "[[material]]\nname = \"acrylic\"\ndensity = {}\nstiffness = {}\nrestitution = {}\nfriction = 0.0\n"
      "normal_model = \"{}\"\n\n"
      "[[particle]]\ndiameter = {}\nposition = [{}, 0.0, 0.0]\nvelocity = [{}, 0.0, 0.0]\n\n"
      "[[particle]]\ndiameter = {}\nposition = [{}, 0.0, 0.0]\nvelocity = [{}, 0.0, 0.0]\n\n"
      "[integrator]\nkind = \"fixed\"\nscheme = \"{}\"\ndt = {}\n\n[run]\nduration = 1.0\n",
      number(kDensity), number(kStiffness), number(e), to_string(model), number(p.d1),
      number(-sep * m2 / M), number(kApproachSpeed * m2 / M), number(p.d2), number(sep * m1 / M),
      number(-kApproachSpeed * m1 / M), to_string(scheme), number(dt));
}

double overlap(const State& s, const Particles& p) {
  return p.radius[0] + p.radius[1] - (s.pos().col(1) - s.pos().col(0)).norm();
}
// dα/dt: the relative normal velocity, > 0 approaching.
double overlap_rate(const State& s) {
  const Vec3 d = s.pos().col(1) - s.pos().col(0);
  return -(s.vel().col(1) - s.vel().col(0)).dot(d.normalized());
}

// Every state the integrator produces is a point where the force is evaluated (symplectic Euler at
// the start of the next step, Verlet after the drift): recording α after each step samples exactly
// what the contact law saw.
class Recorder : public Observer {
 public:
  Recorder(double k1, bool energy, double e0) : k1_(k1), energy_(energy), e0_(e0) {}
  std::vector<double> alpha;
  double energy_error = 0.0;
  void on_step(const Simulation& sim, const EvaluationStats&) override {
    const Particles& p = sim.dynamics().particles();
    const double a = overlap(sim.state(), p);
    alpha.push_back(a);
    if (energy_ && a > 0) {
      // e = 1: the spring's energy is ½K1α².
      const double E = kinetic_energy(sim.state(), p) + 0.5 * k1_ * a * a;
      energy_error = std::max(energy_error, std::abs(E - e0_) / e0_);
    }
  }

 private:
  double k1_;
  bool energy_;
  double e0_;
};

double signed_fraction(double x) { return x - std::round(x); }

// Leading-order coefficient B(φ) for integer-ish n (see the header).
double b_coefficient(double e, double n, double phi) {
  const double s = signed_fraction(kWholeSteps + phi + n / (1.0 + e));
  return (1.0 - e * e) * (phi * (1.0 - phi) + s * s - 0.25);
}

RunResult collide(const PairGeometry& p, double e, NormalModel model, Scheme scheme, double n, double phi) {
  const double m1 = sphere_mass(p.d1), m2 = sphere_mass(p.d2);
  const double mstar = m1 * m2 / (m1 + m2);
  const double k2 = kStiffness / (e * e);
  const double w1 = std::sqrt(kStiffness / mstar);
  const double tc = walton_contact_time(kStiffness, k2, mstar);
  const double dt = tc / n;
  const double gap = kApproachSpeed * (kWholeSteps + phi) * dt;
  // The scene reader refuses steps whose predicted restitution error exceeds 10 % (fixed_step.hpp,
  // this driver's own bound); measuring that error is the point here, so the scene is read at a
  // step it accepts and run at the one under study.
  Scene scene = parse_scene(scene_text(p, e, model, scheme, std::min(dt, tc / 100), gap), "two_sphere");
  scene.integrator.dt = dt;
  scene.integrator.steps_per_collision = scene.integrator.contact_time / dt;
  Simulation sim(scene);
  const Particles& P = sim.dynamics().particles();
  const double mstar_lib = P.mass[0] * P.mass[1] / (P.mass[0] + P.mass[1]);
  const double E0 = kinetic_energy(sim.state(), P);
  const double u0 = overlap_rate(sim.state());
  const double gap0 = -overlap(sim.state(), P);
  Recorder rec(kStiffness, e == 1.0 && model == NormalModel::walton, E0);
  rec.alpha.push_back(-gap0);

  const double t_run = gap0 / u0 + 1.25 * (tc + (1.0 - e * e) / (e * w1)) + 4.0 * dt;
  const long steps = static_cast<long>(std::ceil(t_run / dt));
  sim.run_until(steps * dt, 0.0, &rec);
  const long done = sim.integrator().counters().steps;
  const double tf = done * dt;
  const double af = overlap(sim.state(), P);
  const double uf = overlap_rate(sim.state());
  if (!(af < 0 && uf < 0))
    throw std::runtime_error(fmt::format("{} e={} n={} phi={}: spheres have not separated", p.name, e, n, phi));

  RunResult r;
  r.e = -uf / u0;
  const double astar = *std::max_element(rec.alpha.begin(), rec.alpha.end());
  const double alpha0 = astar * (1.0 - kStiffness / k2);
  const double t_start = gap0 / u0;
  r.t_force = tf + (alpha0 - af) / uf - t_start;
  r.t_overlap = tf - af / uf - t_start;
  r.energy_contact = rec.energy_error;
  r.b_coefficient = b_coefficient(e, n, phi);
  const double xmax = sim.state().pos().cwiseAbs().maxCoeff();
  const double vmax = std::max(u0, sim.state().vel().cwiseAbs().maxCoeff());
  // A gap error δ moves the outgoing line's crossing by δ/|u_out|, and |u_out| = e·u0 < u0.
  r.roundoff_t = done * (std::nextafter(xmax, HUGE_VAL) - xmax) / (std::abs(uf) * tc);
  r.roundoff_e = 2.0 * done * (std::nextafter(vmax, HUGE_VAL) - vmax) / u0;

  if (model == NormalModel::walton) {
    // The exact discrete energy identity from the three switches.
    const auto& a = rec.alpha;
    std::size_t j = 0;
    while (a[j] <= 0) ++j;
    const std::size_t kstar = std::max_element(a.begin(), a.end()) - a.begin();
    std::size_t J = kstar;
    while (a[J + 1] > alpha0) ++J;
    const double sum = kStiffness * a[j] * a[j - 1] - kStiffness * astar * astar * (1.0 - kStiffness / k2) -
                       k2 * (a[J] - alpha0) * (a[J + 1] - alpha0);
    r.e_identity = std::sqrt(1.0 + sum / (mstar_lib * u0 * u0));
  }
  return r;
}

// Least-squares slope of −ln(err) against ln(n): the convergence order.
double fit_order(const std::vector<double>& n, const std::vector<double>& err) {
  const std::size_t m = n.size();
  if (m < 2) return NAN;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const double x = std::log(n[i]), y = std::log(err[i]);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  return -(m * sxy - sx * sy) / (m * sxx - sx * sx);
}

struct Row {
  std::string study, pair, scheme;
  double e, n, dt, tc, e_expected;
  double e_mean, e_err_mean, e_err_worst, e_bound;
  double tc_mean, tc_err_mean, tc_err_worst, tc_theory;
  double overlap_mean, overlap_exact;
  double identity_worst, energy_ratio_worst, energy_contact_worst;
  double b_max;  // max over phases of |B| / its bound (1 − e²)/4 (walton, e < 1)
  double roundoff_e, roundoff_t;  // largest over phases
};

struct Order {
  std::string study, pair, scheme, quantity;
  double e;
  std::string ns;  // the n used
  double order, required;
  bool pass;
};

struct Options {
  std::string out = ".";
  int phases = 10;
  bool long_study = false;
};

Options parse_args(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) o.out = argv[++i];
    else if (a == "--long") o.long_study = true, o.phases = 100;
    else if (a == "--help" || a == "-h") {
      std::printf("usage: verify_two_sphere [--out DIR] [--long]\n"
                  "  --out DIR  write two_sphere.csv and two_sphere_orders.csv into DIR (default .)\n"
                  "  --long     100 phases per n, thesis reset up to n = 1e5 (label long)\n");
      std::exit(0);
    } else {
      std::fprintf(stderr, "verify_two_sphere: unknown argument '%s' (try --help)\n", a.c_str());
      std::exit(2);
    }
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse_args(argc, argv);
  const std::vector<PairGeometry> pairs = {{"equal", 0.01, 0.01}, {"unequal", 0.01, 0.02}};
  const std::vector<double> n_set = {5, 10, 20, 50, 100, 200, 1000, 10000};
  std::vector<double> n_reset = n_set;
  if (opt.long_study) n_reset.push_back(100000);
  std::vector<double> n_offgrid;
  for (double n : n_set) n_offgrid.push_back(n + 0.5);
  const std::vector<Study> studies = {
      {"walton", NormalModel::walton, {0.3, 0.6, 0.9, 1.0}, n_set, true},
      {"thesis_reset", NormalModel::walton_thesis_reset, {0.3, 0.6, 0.9}, n_reset, false},
      {"elastic_offgrid", NormalModel::walton, {1.0}, n_offgrid, false},
  };
  const std::vector<Scheme> schemes = {Scheme::symplectic_euler, Scheme::velocity_verlet};

  std::vector<Row> rows;
  std::vector<std::string> failures;
  double identity_worst_all = 0, pair_scaling_worst = 0, scheme_difference_worst = 0;

  for (const Study& st : studies)
    for (const PairGeometry& pg : pairs) {
      if (!st.both_pairs && std::string(pg.name) != "equal") continue;
      for (Scheme sch : schemes)
        for (double e : st.e)
          for (double n : st.n) {
            const double m1 = sphere_mass(pg.d1), m2 = sphere_mass(pg.d2), ms = m1 * m2 / (m1 + m2);
            const double tc = walton_contact_time(kStiffness, kStiffness / (e * e), ms);
            const double w1 = std::sqrt(kStiffness / ms);
            const double w1dt = w1 * tc / n;
            Row r{};
            r.study = st.name, r.pair = pg.name, r.scheme = to_string(sch);
            r.e = e, r.n = n, r.dt = tc / n, r.tc = tc;
            r.e_expected = st.model == NormalModel::walton ? e
                                                           : std::sqrt(e * e + std::pow(1 - e * e, 2) / (2 - e * e));
            if (st.model == NormalModel::walton) {
              const double dn = M_PI * M_PI * (1 + e) * (1 + e) / (96 * e * n);
              const bool integer_n = n == std::round(n);
              r.e_bound = integer_n ? w1dt * w1dt / (2 * e) * ((1 - e * e) / 4 + dn)
                                    : w1dt * w1dt / (8 * e);  // any phases: |B| ≤ ¼
            } else {
              r.e_bound = 1.5 * w1dt * (1 - e * e) / (e * e);
            }
            r.tc_theory = st.model == NormalModel::walton ? w1dt * w1dt / (24 * e) : NAN;
            r.overlap_exact = tc + (1 - e * e) / (e * w1);
            double bmax = 0;
            for (int k = 0; k < opt.phases; ++k) {
              const double phi = (k + 0.5) / opt.phases;
              const RunResult rr = collide(pg, e, st.model, sch, n, phi);
              const double de = std::abs(rr.e - r.e_expected);
              const double dtc = std::abs(rr.t_force - tc) / tc;
              r.e_mean += rr.e / opt.phases;
              r.e_err_mean += de / opt.phases;
              r.e_err_worst = std::max(r.e_err_worst, de);
              r.tc_mean += rr.t_force / opt.phases;
              r.tc_err_mean += dtc / opt.phases;
              r.tc_err_worst = std::max(r.tc_err_worst, dtc);
              r.overlap_mean += rr.t_overlap / opt.phases;
              r.energy_ratio_worst = std::max(r.energy_ratio_worst, std::abs(rr.e * rr.e - 1.0));
              r.energy_contact_worst = std::max(r.energy_contact_worst, rr.energy_contact);
              if (st.model == NormalModel::walton)
                r.identity_worst = std::max(r.identity_worst, std::abs(rr.e - rr.e_identity));
              bmax = std::max(bmax, std::abs(rr.b_coefficient));
              r.roundoff_e = std::max(r.roundoff_e, rr.roundoff_e);
              r.roundoff_t = std::max(r.roundoff_t, rr.roundoff_t);
            }
            r.b_max = e < 1 ? bmax / ((1 - e * e) / 4) : NAN;
            if (st.model != NormalModel::walton) {
              // The staircase has no single force end: no contact time for the thesis reset.
              r.identity_worst = r.tc_mean = r.tc_err_mean = r.tc_err_worst = r.overlap_mean = NAN;
            }
            if (e != 1.0) r.energy_contact_worst = NAN, r.energy_ratio_worst = NAN;
            identity_worst_all = std::max(identity_worst_all, std::isnan(r.identity_worst) ? 0.0 : r.identity_worst);
            rows.push_back(r);
          }
    }

  // The pair geometry only rescales time (same m*-relative motion), and both schemes are one map.
  for (const Row& a : rows)
    for (const Row& b : rows) {
      if (a.study != b.study || a.e != b.e || a.n != b.n) continue;
      if (a.scheme == b.scheme && a.pair != b.pair)
        pair_scaling_worst = std::max(pair_scaling_worst, std::abs(a.e_mean - b.e_mean));
      if (a.pair == b.pair && a.scheme != b.scheme)
        scheme_difference_worst = std::max(scheme_difference_worst, std::abs(a.e_mean - b.e_mean));
    }

  // Checks on every row.
  for (const Row& r : rows) {
    const std::string where = fmt::format("{} {} {} e={} n={}", r.study, r.pair, r.scheme, r.e, r.n);
    if (r.study != "thesis_reset" && r.identity_worst > kIdentityTolerance)
      failures.push_back(fmt::format("{}: |e − e_identity| = {:.3g} > {:.0e}", where, r.identity_worst,
                                     kIdentityTolerance));
    const bool bound_checked = r.study == "thesis_reset" ? r.n >= 1000 : r.n >= 100;
    const double e_allowed = kBoundAllowance * r.e_bound + r.roundoff_e;
    if (bound_checked && r.e_err_worst > e_allowed)
      failures.push_back(fmt::format("{}: worst |e error| {:.4g} > bound {:.4g}", where, r.e_err_worst, e_allowed));
    const double tc_allowed = kBoundAllowance * r.tc_theory + r.roundoff_t;
    if (r.study != "thesis_reset" && r.n >= 100 && r.tc_err_worst > tc_allowed)
      failures.push_back(fmt::format("{}: worst |t_c error| {:.4g} > (ω1dt)²/(24e) + round-off = {:.4g}", where,
                                     r.tc_err_worst, tc_allowed));
    if (r.study == "walton" && r.e == 1.0 && r.n >= 100) {
      const double w1dt = M_PI * 2 / (2 * r.n);
      const double bound = r.scheme == "symplectic_euler" ? 0.5 * w1dt + 0.25 * w1dt * w1dt : 0.5 * w1dt * w1dt;
      if (r.energy_contact_worst > kBoundAllowance * bound)
        failures.push_back(fmt::format("{}: energy error in contact {:.4g} > {:.4g}", where, r.energy_contact_worst,
                                       kBoundAllowance * bound));
    }
  }
  if (pair_scaling_worst > 1e-9)
    failures.push_back(fmt::format("equal vs unequal pair differ in mean e by {:.3g} (> 1e-9)", pair_scaling_worst));

  // Fitted orders.
  std::vector<Order> orders;
  auto add_order = [&](const std::string& study, const std::string& pair, const std::string& scheme, double e,
                       const std::string& quantity, double n_min, double required, auto value, auto usable) {
    std::vector<double> ns, errs;
    std::string used;
    for (const Row& r : rows)
      if (r.study == study && r.pair == pair && r.scheme == scheme && r.e == e && r.n >= n_min && usable(r)) {
        ns.push_back(r.n);
        errs.push_back(value(r));
        used += (used.empty() ? "" : " ") + fmt::format("{}", r.n);
      }
    Order o{study, pair, scheme, quantity, e, used, fit_order(ns, errs), required, false};
    o.pass = std::isnan(required) || o.order >= required;
    if (!o.pass)
      failures.push_back(fmt::format("{} {} {} e={} {}: fitted order {:.3f} < {:.2f} (n = {})", study, pair, scheme, e,
                                     quantity, o.order, required, used));
    orders.push_back(o);
  };
  for (const PairGeometry& pg : pairs)
    for (Scheme sch : schemes)
      for (double e : studies[0].e) {
        const std::string s = to_string(sch);
        // e < 1: second order (skip the n where the leading coefficient cancels); e = 1, integer n: third.
        const double pe = e < 1 ? 2.0 : 3.0;
        add_order("walton", pg.name, s, e, "e_error", 20, pe - kOrderMargin,
                  [](const Row& r) { return r.e_err_worst; },
                  [](const Row& r) { return std::isnan(r.b_max) || r.b_max >= kCoefficientFloor; });
        add_order("walton", pg.name, s, e, "tc_error", 20, 2.0 - kOrderMargin,
                  [](const Row& r) { return r.tc_err_worst; }, [](const Row&) { return true; });
        if (e == 1.0) {
          add_order("walton", pg.name, s, e, "energy_after_before", 20, 3.0 - kOrderMargin,
                    [](const Row& r) { return r.energy_ratio_worst; }, [](const Row&) { return true; });
          add_order("walton", pg.name, s, e, "energy_in_contact", 20,
                    (sch == Scheme::symplectic_euler ? 1.0 : 2.0) - kOrderMargin,
                    [](const Row& r) { return r.energy_contact_worst; }, [](const Row&) { return true; });
        }
      }
  for (Scheme sch : schemes) {
    const std::string s = to_string(sch);
    add_order("elastic_offgrid", "equal", s, 1.0, "e_error", 20, 2.0 - kOrderMargin,
              [](const Row& r) { return r.e_err_worst; }, [](const Row&) { return true; });
    add_order("elastic_offgrid", "equal", s, 1.0, "energy_after_before", 20, 2.0 - kOrderMargin,
              [](const Row& r) { return r.energy_ratio_worst; }, [](const Row&) { return true; });
    for (double e : studies[1].e)
      add_order("thesis_reset", "equal", s, e, "e_error", 1000, 1.0 - kOrderMargin,
                [](const Row& r) { return r.e_err_worst; }, [](const Row&) { return true; });
  }

  // Files.
  const std::string csv = opt.out + "/two_sphere.csv";
  {
    std::ofstream f = open_output(csv);
    if (!f) {
      std::fprintf(stderr, "verify_two_sphere: cannot write %s\n", csv.c_str());
      return 2;
    }
    f << "study [text],pair [text],scheme [text],e_nominal [1],n [1],dt [s],tc_exact [s],e_expected [1],e_mean [1],"
         "e_err_mean [1],e_err_worst [1],e_err_bound [1],tc_mean [s],tc_relerr_mean [1],tc_relerr_worst [1],"
         "tc_relerr_theory [1],overlap_time_mean [s],overlap_time_exact [s],identity_residual_worst [1],"
         "energy_after_before_err_worst [1],energy_in_contact_err_worst [1],leading_coeff_max_over_bound [1],"
         "roundoff_e [1],roundoff_tc_rel [1],phases [1]\n";
    for (const Row& r : rows)
      f << fmt::format("{},{},{},{},{},{:.9e},{:.9e},{:.12f},{:.12f},{:.6e},{:.6e},{:.6e},{:.9e},{:.6e},{:.6e},{:.6e},"
                       "{:.9e},{:.9e},{:.3e},{:.6e},{:.6e},{:.4f},{:.2e},{:.2e},{}\n",
                       r.study, r.pair, r.scheme, r.e, r.n, r.dt, r.tc, r.e_expected, r.e_mean, r.e_err_mean,
                       r.e_err_worst, r.e_bound, r.tc_mean, r.tc_err_mean, r.tc_err_worst, r.tc_theory, r.overlap_mean,
                       r.overlap_exact, r.identity_worst, r.energy_ratio_worst, r.energy_contact_worst, r.b_max,
                       r.roundoff_e, r.roundoff_t, opt.phases);
  }
  {
    std::ofstream f = open_output(opt.out + "/two_sphere_orders.csv");
    // n_used: the n of the fit, space-separated (text); pass: yes or NO.
    f << "study [text],pair [text],scheme [text],e_nominal [1],quantity [text],n_used [text],order [1],required [1],pass [text]\n";
    for (const Order& o : orders)
      f << fmt::format("{},{},{},{},{},{},{:.4f},{:.2f},{}\n", o.study, o.pair, o.scheme, o.e, o.quantity, o.ns, o.order,
                       o.required, o.pass ? "yes" : "NO");
  }

  // Readable tables.
  std::printf("two_sphere: head-on Walton collisions, K1 = %.3g N/m, rho = %g kg/m^3, u0 = %g m/s, %d phases per n\n",
              kStiffness, kDensity, kApproachSpeed, opt.phases);
  std::printf("  (mean and worst over phases; t_c error relative; bound = derived leading-order bound)\n\n");
  for (const Study& st : studies) {
    std::printf("%s%s\n", st.name,
                st.model == NormalModel::walton_thesis_reset
                    ? "  (expected: staircase limit e^2 = e0^2 + (1-e0^2)^2/(2-e0^2))"
                    : (std::string(st.name) == "elastic_offgrid" ? "  (e = 1 at n + 1/2: no symmetric cancellation)" : ""));
    std::printf("  %-7s %-16s %4s %8s %12s %10s %10s %10s %10s %10s %10s %9s\n", "pair", "scheme", "e", "n", "e_mean",
                "|de|mean", "|de|worst", "bound", "|dtc|mean", "|dtc|worst", "(w1dt)^2/24e", "Eerr_cont");
    for (const Row& r : rows) {
      if (r.study != st.name) continue;
      std::printf("  %-7s %-16s %4.2g %8g %12.8f %10.3e %10.3e %10.3e %10.3e %10.3e %10.3e %9.2e\n", r.pair.c_str(),
                  r.scheme.c_str(), r.e, r.n, r.e_mean, r.e_err_mean, r.e_err_worst, r.e_bound, r.tc_err_mean,
                  r.tc_err_worst, r.tc_theory, r.energy_contact_worst);
    }
    std::printf("\n");
  }
  std::printf("fitted orders (least squares of ln worst error vs ln n)\n");
  std::printf("  %-16s %-7s %-16s %4s %-20s %7s %8s  %s\n", "study", "pair", "scheme", "e", "quantity", "order",
              "required", "n used");
  for (const Order& o : orders)
    std::printf("  %-16s %-7s %-16s %4.2g %-20s %7.3f %8.2f  %s%s\n", o.study.c_str(), o.pair.c_str(), o.scheme.c_str(),
                o.e, o.quantity.c_str(), o.order, o.required, o.ns.c_str(), o.pass ? "" : "   <-- FAIL");
  std::printf("\nexact discrete identity: worst |e - e_identity| = %.3g (tolerance %.0e)\n", identity_worst_all,
              kIdentityTolerance);
  std::printf("equal vs unequal pair (same n): worst |mean e difference| = %.3g (same m*-scaled motion)\n",
              pair_scaling_worst);
  std::printf("symplectic Euler vs velocity Verlet (same n): worst |mean e difference| = %.3g (one leapfrog map)\n",
              scheme_difference_worst);
  std::printf("wrote %s and %s/two_sphere_orders.csv\n", csv.c_str(), opt.out.c_str());
  if (!failures.empty()) {
    std::printf("\nFAILED (%zu):\n", failures.size());
    for (const auto& f : failures) std::printf("  %s\n", f.c_str());
    return 1;
  }
  std::printf("all checks passed\n");
  return 0;
}
