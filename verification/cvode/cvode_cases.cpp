// Verification case cvode: the CVODE integrator (integrate/cvode.hpp) against exact answers and the
// fixed-step limit. Writes head_on.csv, oblique.csv, gross_sliding.csv, rest_drop.csv,
// rest_drop_series.csv (the CSV convention: "name [unit]" headers, one quantity a column), prints the
// tables, exits 1 when a check fails (2 on a usage error).
//
// 1. Head-on two-sphere impacts (μ = 0, equal 0.01/0.01 m and unequal 0.01/0.02 m spheres, e in
//    {0.3, 0.6, 0.9, 1.0}, 1 m/s), Adams, BDF and ERK (ARKODE) with events, rtol = atol from 1e-4 to 1e-10.
//    Exact: e = √(K1/K2), force duration t_c = (π/2)(1+e)√(m*/K1) (start root → release root).
//    Bound. CVODE accepts a step when its local error estimate is ≤ 1 in the weighted RMS norm
//    over the n_y components, so each component's local error is ≤ √n_y·(rtol|y| + atol·s). The
//    contact is a linear oscillator on each branch (an isometry in its energy norm) and the switches
//    are located to round-off, so local errors add without amplification over the N steps taken:
//      |Δe|   ≤ B_e = 2N√n_y·(rtol·u0 + atol·V)/u0                (two spheres: relative velocity)
//      |Δt_c| ≤ B_t = [2N√n_y·((rtol + atol)L + (rtol·u0 + atol·V)·t_c)]/(e·u0) + 2·10⁻¹⁴ s
//    (a position error δα shifts the release root by δα/(e·u0); L and V are the integrator's scales,
//    cvode.hpp; N all steps of the run). Checked: both bounds everywhere, |Δe| < 1e-6 at rtol = 1e-9,
//    and the error at rtol = 1e-9 below the one at 1e-5 (it falls with rtol).
// 2. Oblique impacts with friction (μ = 0.8, ratk = 0.773, e = 0.9): a sphere on a plane at 45°,
//    0.5 m/s, and two equal spheres, one at rest, hit at 0.5 m/s with impact parameter d/2. CVODE
//    (Adams, BDF and ERK, rtol = 1e-9) against velocity Verlet at n = 1e4. With friction the fixed step is
//    first order, error ≈ C/n, so VV(1e4) is off by about |VV(1e4) − VV(5e3)|; allowed: twice that
//    plus CVODE's own error at rtol = 1e-9, 1e-7·v0 (B_e of part 1; the normal rebound of the fixed
//    step is second order, so there the first term alone is too small), per velocity and spin
//    component, spin as R·ω. Gross sliding (sphere on a plane, μ = 0.1,
//    v_t = 1 m/s, v_n = 0.1 m/s): the tangential impulse is μ(1+e)m v_n less what the Walton–Braun
//    stiffness lags behind a growing cap: with K_t = K0(u/μN)^(1/3) the force hugs μN − u,
//    u = μN·(μK1 α̇/(K0 v_s))³ while loading, so the shortfall relative to μ(1+e)m v_n is at most
//    (μK1 v_n/(K0 v_s))³/(4(1+e)), v_s ≥ v_t − 3.5μ(1+e)v_n the slowest slip. Checked: the ratio of
//    the impulse to μ·m·(v_n + v_n') lies in [1 − that − 1e-7, 1 + 1e-7].
// 3. A sphere on a plane under gravity (K1 = 1.55e5, e = 0.9, μ = 0), 0.2 s, both integrators:
//    (i) placed at its static overlap mg/K1 at rest: it stays there (max |α/α_s − 1| ≤ 1e-3 for
//    CVODE at rtol = 3e-10: positions are held to (rtol + atol)·L = 6e-15 m, 1.5e-7 α_s; 1e-9 for the
//    fixed steps: round-off); (ii) dropped from 0.1 mm: after the bounces die out it oscillates on the
//    unloading line, which dissipates nothing below α_max: the peak-to-peak overlap p2 in the last
//    0.05 s (n_osc = 0.05·ω/2π ≈ 139 oscillations, ω = √(K2/m)) equals p1 in the 0.05 s before
//    to within the integration error B, and the overlap stays above zero (no more separation).
//    B (derived, not fitted). An accepted step's local error has WRMS norm ≤ 1 over the N_int
//    integrated components (N_int = 6 here: n = 1, μ = 0, so ω and the slot pool are weighted out),
//    so |δα| ≤ √N_int·tol_x and |δv| ≤ √N_int·tol_v, tol_x = (rtol + atol)L + 16u|y| (the position
//    weight) and tol_v = rtol·V_s + atol·V (V_s = √(g d), L and V the integrator's scales). The
//    motion is conservative, E = ½mv² + V(α), so a step changes E by ≤ m·v_max|δv| + F_max|δα|,
//    relative (harmonic on the unloading branch: F_max = mω²A, E = ½mω²A², A = p/2) by
//    ≤ 2√N_int(tol_x + tol_v/ω)/A; the flow does not amplify it (the energy is exact), so over the
//    N steps from 0.10 to 0.20 s the errors add, and p moves by at most the relative energy change
//    (d ln p / d ln E ≤ 1: ½ on the harmonic branch, 1 on the free-flight one below α0):
//      |p2/p1 − 1| ≤ B = 4N√N_int(tol_x + tol_v/ω)/p1 + Σ ω²h_k²/16,
//    the sum over the four sampled extremes (the overlap at step points): a true extreme lies
//    within h_k/2 of its sample (h_k the longer step beside it) and the curvature is ≤ ω²A, so the
//    sample falls short by ≤ ω²A·h_k²/8. The fixed steps are symplectic: no drift, the energy
//    error (ωh)²/8 relative oscillates; their B is the sampling term plus (ωh)²/8 per window.
//    Power: a law that dissipated on every cycle would lose 1 − e² = 19 % of the energy per
//    oscillation, so p2/p1 ≤ e^n_osc and the change is ≥ 1 − e^n_osc ≈ 1; the check requires
//    B < 1 − e^n_osc. B ∝ rtol·N plus the sampling term, so the rtol is 3e-10: B = 0.25 (Adams,
//    mostly sampling: its long free-flight steps beside the lowest overlap) and 0.09 (BDF, below
//    1 − e = 0.1, one dissipating oscillation in a window); at 1e-8 B is 0.7 and 0.9, and a decay
//    of 20 % would pass. (--drop-normal-model walton_thesis_reset, which reloads from α0 and so
//    dissipates on every cycle that passes it: the change 0.19 against B 0.03–0.05, failed.)
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "integrate/cvode.hpp"
#include "integrate/fixed_step.hpp"
#include "scene/scene.hpp"
#include "run/simulation.hpp"
#include "../output_file.hpp"

using sievedem::verification::open_output;

namespace {

using namespace sievedem;

constexpr double kRho = 1200.0, kK1 = 1.55e5, kRatk = 0.773, kG = 9.81;
constexpr double kOverlapScale = 1e-3;  // L = 1e-3 d_min (cvode.hpp)
constexpr double kOwnError = 1e-7;      // CVODE's own error at rtol = 1e-9, relative (B_e of part 1)
double drop_rtol = 3e-10;               // section 3's CVODE rtol = atol (--drop-rtol: exploration)
std::string drop_methods = "adams,bdf";  // section 3's CVODE methods (--drop-methods: exploration)
// Section 3's normal model (--drop-normal-model: walton_thesis_reset dissipates on every cycle that
// passes α0, the law the check must tell apart; it then fails, as it should).
std::string drop_normal_model;

double mass(double d) { return kRho * M_PI * d * d * d / 6.0; }

std::string material(double e, double mu) {
  return fmt::format("[[material]]\nname = \"m\"\ndensity = {}\nstiffness = {}\nrestitution = {}\nfriction = {}\n"
                     "tangential_stiffness_ratio = {}\n\n",
                     kRho, kK1, e, mu, mu > 0 ? kRatk : 0.0);
}
std::string particle(double d, const Vec3& x, const Vec3& v) {
  return fmt::format("[[particle]]\ndiameter = {:.17g}\nposition = [{:.17g}, {:.17g}, {:.17g}]\nvelocity = [{:.17g}, {:.17g}, {:.17g}]\n\n",
                     d, x[0], x[1], x[2], v[0], v[1], v[2]);
}
std::string cvode(const std::string& method, double rtol) {
  return fmt::format("[integrator]\nkind = \"cvode\"\nmethod = \"{}\"\nrtol = {:.3g}\natol = {:.3g}\n", method, rtol, rtol);
}
std::string fixed(const std::string& scheme, double n) {
  return fmt::format("[integrator]\nkind = \"fixed\"\nscheme = \"{}\"\nsteps_per_collision = {}\n", scheme, n);
}
std::string run_table(double duration) { return fmt::format("\n[run]\nduration = {:.17g}\n", duration); }

std::unique_ptr<Simulation> simulate(const std::string& text, double duration, Observer* obs = nullptr, bool log = false) {
  auto sim = std::make_unique<Simulation>(parse_scene(text + run_table(duration), "cvode"));
  if (auto* cv = dynamic_cast<CvodeIntegrator*>(&sim->integrator())) cv->log_events(log);
  sim->run_until(duration, 0.0, obs);
  return sim;
}

std::vector<std::string> failures;
void require(bool ok, const std::string& what) {
  if (!ok) failures.push_back(what);
}

// ---- 1. head-on ----
void head_on(const std::string& dir) {
  struct Pair {
    const char* name;
    double d1, d2;
  };
  std::ofstream csv = open_output(dir + "/head_on.csv");
  csv << "pair [text],e [1],method [text],rtol [1],e_measured [1],e_error [1],e_bound [1],tc_error [s],tc_bound [s],steps [1],"
         "rhs_evaluations [1],root_evaluations [1]\n";
  std::printf("1. head-on: |Δe| and |Δt_c| against their bounds\n%-8s %-4s %-6s %-7s %-11s %-11s %-11s %-11s %s\n", "pair", "e", "method",
              "rtol", "|Δe|", "B_e", "|Δt_c| s", "B_t s", "steps");
  for (const Pair& p : {Pair{"equal", 0.01, 0.01}, Pair{"unequal", 0.01, 0.02}})
    for (double e : {0.3, 0.6, 0.9, 1.0})
      for (const std::string method : {"adams", "bdf", "erk"}) {
        double err_5 = NAN, err_9 = NAN;
        for (double rtol : {1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10}) {
          const double m1 = mass(p.d1), m2 = mass(p.d2), M = m1 + m2, ms = m1 * m2 / M;
          const double sep = 0.5 * (p.d1 + p.d2) + 2e-5;
          const std::string text = material(e, 0) + particle(p.d1, {-sep * m2 / M, 0, 0}, {m2 / M, 0, 0}) +
                                   particle(p.d2, {sep * m1 / M, 0, 0}, {-m1 / M, 0, 0}) + cvode(method, rtol);
          const auto sim = simulate(text, 4e-4, nullptr, true);
          const auto& cv = dynamic_cast<const CvodeIntegrator&>(sim->integrator());
          const double u = sim->state().vel()(0, 1) - sim->state().vel()(0, 0);
          const double tc = walton_contact_time(kK1, kK1 / (e * e), ms);
          double t_start = NAN, t_end = NAN;
          for (const CvodeEvent& ev : cv.events()) {
            if (ev.from == NormalBranch::separated && ev.to == NormalBranch::loading) t_start = ev.t;
            if (ev.to == NormalBranch::released || (ev.to == NormalBranch::separated && std::isnan(t_end))) t_end = ev.t;
          }
          // erk: each switch adds the error of ARKODE's interpolant at the root (degree 4 on
          // 5th-order steps, of the order of a step's local error): one more step each.
          const long N = sim->integrator().counters().steps + (method == "erk" ? sim->integrator().counters().root_events : 0);
          const double ny = 18;  // 9 entries per particle, no tangential slots (μ = 0)
          const double L = kOverlapScale * std::min(p.d1, p.d2);
          const double mlight = std::min(m1, m2);
          const double V = L * std::sqrt(kK1 / (0.5 * mlight));
          const double u0 = 1.0;
          const double be = 2 * N * std::sqrt(ny) * (rtol * u0 + rtol * V) / u0;
          const double bt = 2 * N * std::sqrt(ny) * ((2 * rtol) * L + (rtol * u0 + rtol * V) * tc) / (e * u0) + 2e-14;
          const double de = std::abs(u - e), dt = std::abs((t_end - t_start) - tc);
          csv << fmt::format("{},{},{},{:.1e},{:.15f},{:.6e},{:.6e},{:.6e},{:.6e},{},{},{}\n", p.name, e, method, rtol, u, de, be, dt, bt, N,
                             sim->integrator().counters().force_evaluations, cv.cvode_counters().root_evaluations);
          std::printf("%-8s %-4.1f %-6s %-7.0e %-11.3e %-11.3e %-11.3e %-11.3e %ld\n", p.name, e, method.c_str(), rtol, de, be, dt, bt, N);
          const std::string tag = fmt::format("head-on {} e={} {} rtol={:.0e}", p.name, e, method, rtol);
          require(de <= be, tag + ": |Δe| above its bound");
          require(dt <= bt, tag + ": |Δt_c| above its bound");
          if (rtol == 1e-5) err_5 = de;
          if (rtol == 1e-9) {
            err_9 = de;
            require(de < 1e-6, tag + ": |Δe| not below 1e-6");
          }
        }
        require(err_9 < err_5, fmt::format("head-on {} e={} {}: the error does not fall from rtol 1e-5 to 1e-9", p.name, e, method));
      }
}

// ---- 2. oblique ----
struct Rebound {
  std::vector<double> v;  // velocity and R·ω components of every particle
};
Rebound rebound(const Simulation& sim) {
  Rebound r;
  const auto& s = sim.state();
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (int k = 0; k < 3; ++k) r.v.push_back(s.vel()(k, i));
    for (int k = 0; k < 3; ++k) r.v.push_back(sim.dynamics().particles().radius[i] * s.omega()(k, i));
  }
  return r;
}

void oblique(const std::string& dir) {
  constexpr double d = 0.01, e = 0.9, v = 0.5;
  struct Setup {
    const char* name;
    std::string body;  // everything but the integrator
    double duration;
  };
  const std::vector<Setup> setups = {
      {"sphere_wall", material(e, 0.8) + "[[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\n" +
                          particle(d, {0, 0.5 * d + 2e-5, 0}, {v / std::sqrt(2.0), -v / std::sqrt(2.0), 0}),
       4e-4},
      {"sphere_sphere", material(e, 0.8) + particle(d, {-(d * std::sqrt(0.75) + 2e-5), 0, 0}, {v, 0, 0}) +
                            particle(d, {0, 0.5 * d, 0}, {0, 0, 0}),
       4e-4},
  };
  // One quantity a column: the rebound components (velocities and R·ω, m/s) here, the gross-sliding
  // impulse ratio (1) in gross_sliding.csv.
  std::ofstream csv = open_output(dir + "/oblique.csv"), gross = open_output(dir + "/gross_sliding.csv");
  csv << "case [text],integrator [text],component [text],value [m/s],reference [m/s],difference [m/s],tolerance [m/s]\n";
  gross << "integrator [text],impulse_ratio [1],reference [1],difference [1],tolerance [1]\n";
  std::printf("\n2. oblique impacts with friction (μ = 0.8): CVODE rtol = 1e-9 against velocity Verlet n = 1e4\n");
  const char* comp[] = {"vx", "vy", "vz", "Rwx", "Rwy", "Rwz"};
  for (const Setup& s : setups) {
    const auto vv = simulate(s.body + fixed("velocity_verlet", 10000), s.duration);
    const auto vh = simulate(s.body + fixed("velocity_verlet", 5000), s.duration);
    const Rebound r1 = rebound(*vv), r2 = rebound(*vh);
    for (const std::string method : {"adams", "bdf", "erk"}) {
      const auto cv = simulate(s.body + cvode(method, 1e-9), s.duration);
      const Rebound rc = rebound(*cv);
      double worst = 0;
      for (std::size_t k = 0; k < rc.v.size(); ++k) {
        const double tol = 2 * std::abs(r1.v[k] - r2.v[k]) + kOwnError * v;
        const double diff = std::abs(rc.v[k] - r1.v[k]);
        worst = std::max(worst, diff / tol);
        csv << fmt::format("{},cvode_{},p{}.{},{:.12f},{:.12f},{:.3e},{:.3e}\n", s.name, method, k / 6, comp[k % 6], rc.v[k], r1.v[k], diff, tol);
        require(diff <= tol, fmt::format("oblique {} cvode_{} p{}.{}: {:.3e} from VV(1e4), allowed {:.3e}", s.name, method, k / 6,
                                         comp[k % 6], diff, tol));
      }
      std::printf("  %-14s cvode_%-6s largest |CVODE − VV(1e4)| / (2|VV(1e4) − VV(5e3)|) = %.3f   (%ld steps, %ld RHS)\n", s.name,
                  method.c_str(), worst, cv->integrator().counters().steps, cv->integrator().counters().force_evaluations);
    }
  }
  // Gross sliding against the analytic impulse.
  constexpr double mu = 0.1, vt = 1.0, vn = 0.1;
  const std::string body = material(e, mu) + "[[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\n" + particle(d, {0, 0.5 * d + 2e-5, 0}, {vt, -vn, 0});
  const double vs = vt - 3.5 * mu * (1 + e) * vn;
  const double lag = std::pow(mu * kK1 * vn / (kRatk * kK1 * vs), 3) / (4 * (1 + e));
  std::printf("  gross sliding (μ = 0.1, v_t = 1, v_n = 0.1 m/s): J_t / (μ m (v_n + v_n')), allowed [%.7f, %.7f]\n", 1 - lag - 1e-7, 1 + 1e-7);
  for (const std::string integ : {"cvode_adams", "cvode_bdf", "cvode_erk", "velocity_verlet"}) {
    const auto sim = simulate(body + (integ == "velocity_verlet" ? fixed("velocity_verlet", 10000) : cvode(integ.substr(6), 1e-9)), 4e-4);
    const Vec3 vel = sim->state().vel().col(0);
    const double ratio = (vt - vel[0]) / (mu * (vn + vel[1]));
    gross << fmt::format("{},{:.12f},1,{:.3e},{:.3e}\n", integ, ratio, std::abs(ratio - 1), lag + 1e-7);
    std::printf("  %-16s ratio %.9f (spin %.6f rad/s, analytic %.6f)\n", integ.c_str(), ratio, sim->state().omega()(2, 0),
                -2.5 * mu * (vn + vel[1]) / (0.5 * d));
    require(ratio >= 1 - lag - 1e-7 && ratio <= 1 + 1e-7, fmt::format("gross sliding {}: impulse ratio {:.9f}", integ, ratio));
  }
}

// ---- 3. at rest and dropped ----
class Overlap : public Observer {
 public:
  explicit Overlap(double every) : every_(every) {}
  std::vector<double> t, a;
  void on_step(const Simulation& sim, const EvaluationStats&) override {
    const double alpha = sim.dynamics().particles().radius[0] - sim.state().pos()(1, 0);
    all_t.push_back(sim.time());
    all_a.push_back(alpha);
    if (sim.time() >= next_) t.push_back(sim.time()), a.push_back(alpha), next_ += every_;
  }
  std::vector<double> all_t, all_a;
  // The steps taken in [t0, t1].
  long steps(double t0, double t1) const {
    long k_n = 0;
    for (std::size_t k = 1; k < all_t.size(); ++k)
      if (all_t[k] >= t0 && all_t[k - 1] <= t1) ++k_n;
    return k_n;
  }
  // The sampled peak-to-peak overlap in [t0, t1], its lowest sample lo, and h2 = h_hi² + h_lo²,
  // h the longer of the two steps beside each extreme sample (the true extreme lies within h/2).
  double range(double t0, double t1, double& lo, double& h2) const {
    double hi = -HUGE_VAL;
    lo = HUGE_VAL;
    std::size_t k_hi = 0, k_lo = 0;
    for (std::size_t k = 0; k < all_t.size(); ++k)
      if (all_t[k] >= t0 && all_t[k] <= t1) {
        if (all_a[k] < lo) lo = all_a[k], k_lo = k;
        if (all_a[k] > hi) hi = all_a[k], k_hi = k;
      }
    const auto beside = [&](std::size_t k) {
      const double before = k > 0 ? all_t[k] - all_t[k - 1] : 0, after = k + 1 < all_t.size() ? all_t[k + 1] - all_t[k] : 0;
      return std::max(before, after);
    };
    h2 = beside(k_hi) * beside(k_hi) + beside(k_lo) * beside(k_lo);
    return hi - lo;
  }
  double range(double t0, double t1, double& lo) const {
    double h2;
    return range(t0, t1, lo, h2);
  }

 private:
  double every_, next_ = 0;
};

void rest_drop(const std::string& dir) {
  constexpr double d = 0.01, T = 0.2, e = 0.9;
  const double alpha_s = mass(d) * kG / kK1;
  std::ofstream csv = open_output(dir + "/rest_drop.csv"), series = open_output(dir + "/rest_drop_series.csv");
  // One row an integrator, one column a check (max |α/α_s − 1| at rest; the relative change of the
  // peak-to-peak overlap between 0.10–0.15 s and 0.15–0.20 s after the drop; the lowest α/α_s then).
  csv << "integrator [text],rest_deviation [1],rest_allowed [1],drop_amplitude_change [1],drop_change_allowed [1],"
         "drop_lowest_overlap_ratio [1]\n";
  series << "case [text],integrator [text],t [s],overlap [m]\n";
  std::printf("\n3. a sphere on a plane under gravity (α_s = mg/K1 = %.4e m)\n", alpha_s);
  std::vector<std::pair<std::string, std::string>> integrators;
  for (const std::string m : {"adams", "bdf", "erk"})
    if (("," + drop_methods + ",").find("," + m + ",") != std::string::npos) integrators.push_back({"cvode_" + m, cvode(m, drop_rtol)});
  integrators.push_back({"velocity_verlet", fixed("velocity_verlet", 50)});
  integrators.push_back({"symplectic_euler", fixed("symplectic_euler", 50)});
  for (const auto& [name, table] : integrators) {
    double rest_dev = NAN, rest_allowed = NAN, drop_change = NAN, drop_bound = NAN, drop_lowest = NAN;
    for (const std::string which : {"rest", "drop"}) {
      const double y0 = which == "rest" ? 0.5 * d - alpha_s : 0.5 * d + 1e-4;
      const std::string text = "gravity = [0, -9.81, 0]\n\n" + (drop_normal_model.empty() ? material(e, 0)
                                                                          : material(e, 0).insert(std::string("[[material]]\n").size(),
                                                                                                  "normal_model = \"" + drop_normal_model + "\"\n")) +
                               "[[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\n" +
                               particle(d, {0, y0, 0}, {0, 0, 0}) + table;
      Overlap obs(2e-5);
      const auto sim = simulate(text, T, &obs);
      for (std::size_t k = 0; k < obs.t.size(); ++k) series << fmt::format("{},{},{:.7e},{:.9e}\n", which, name, obs.t[k], obs.a[k]);
      const bool fixed_step = name.rfind("cvode", 0) != 0;
      if (which == "rest") {
        double lo;
        const double span = obs.range(0, T, lo);
        const double dev = std::max(std::abs(lo / alpha_s - 1), std::abs((lo + span) / alpha_s - 1));
        const double allowed = fixed_step ? 1e-9 : 1e-3;
        rest_dev = dev, rest_allowed = allowed;
        std::printf("  at rest  %-17s max |α/α_s − 1| = %.3e (allowed %.0e), %ld steps\n", name.c_str(), dev, allowed,
                    sim->integrator().counters().steps);
        require(dev <= allowed, name + ": the resting sphere moved");
      } else {
        double lo1, lo2, h2_1, h2_2;
        const double p1 = obs.range(0.10, 0.15, lo1, h2_1), p2 = obs.range(0.15, 0.20, lo2, h2_2);
        const double change = std::abs(p2 / p1 - 1);
        const long N = obs.steps(0.10, 0.20);
        const double omega = std::sqrt(kK1 / (e * e) / mass(d));  // the unloading branch, K2 = K1/e²
        const double n_osc = 0.05 * omega / (2 * M_PI);
        // The sampled extremes fall short of the true ones by ≤ κh²/8, κ = ω²A = ω²p/2 the largest
        // |α̈| (g < ω²A in free flight): relative to p, ω²h²/16 each.
        const double sampling = omega * omega * (h2_1 + h2_2) / 16;
        // The fixed steps' energy error, (ωh)²/8 a window (h2 = 2h² there: one fixed h).
        double bound = sampling + (fixed_step ? omega * omega * (h2_1 + h2_2) / 16 : 0);
        if (!fixed_step) {
          const double L = std::min(kOverlapScale * d, std::sqrt(kG * d) * std::sqrt(mass(d) / kK1));
          const double V = L * std::sqrt(kK1 / mass(d)), Vs = std::sqrt(kG * d);
          const double tol_x = 2 * drop_rtol * L + 16 * DBL_EPSILON * 0.5 * d, tol_v = drop_rtol * (Vs + V);
          const double n_int = 6;  // positions and velocities of one sphere (μ = 0: no ω, no slots)
          bound += 4 * N * std::sqrt(n_int) * (tol_x + tol_v / omega) / p1;
        }
        drop_change = change, drop_bound = bound, drop_lowest = std::min(lo1, lo2) / alpha_s;
        std::printf("  dropped  %-17s peak-to-peak %.4e → %.4e m (change %.2e, bound B %.2e of which sampling %.2e, %ld steps in 0.1–0.2 s), "
                    "lowest α %.3f α_s, %ld steps\n", name.c_str(), p1, p2, change, bound, sampling, N, std::min(lo1, lo2) / alpha_s,
                    sim->integrator().counters().steps);
        require(change <= bound, fmt::format("{}: the oscillation on the unloading line decays or grows: {:.3e}, bound {:.3e}", name,
                                              change, bound));
        require(bound < 1 - std::pow(e, n_osc), fmt::format("{}: the bound B = {:.3e} cannot tell a law that dissipates on every cycle "
                                                             "(change 1 − e^n_osc = {:.3f}) apart", name, bound, 1 - std::pow(e, n_osc)));
        require(std::min(lo1, lo2) > 0, name + ": the dropped sphere still leaves the plane after 0.1 s");
      }
    }
    csv << fmt::format("{},{:.3e},{:.1e},{:.3e},{:.3e},{:.3e}\n", name, rest_dev, rest_allowed, drop_change, drop_bound, drop_lowest);
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = ".";
  std::string sections = "123";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a == "--sections" && i + 1 < argc) sections = argv[++i];
    else if (a == "--drop-rtol" && i + 1 < argc) drop_rtol = std::atof(argv[++i]);
    else if (a == "--drop-methods" && i + 1 < argc) drop_methods = argv[++i];
    else if (a == "--drop-normal-model" && i + 1 < argc) drop_normal_model = argv[++i];
    else if (a == "--help" || a == "-h") {
      std::printf("usage: verify_cvode [--out DIR] [--sections 123] [--drop-rtol R] [--drop-methods adams,bdf,erk] [--drop-normal-model M]\n"
                  "  writes head_on.csv, oblique.csv, gross_sliding.csv, rest_drop.csv, rest_drop_series.csv into DIR;\n"
                  "  --sections runs only those sections, --drop-rtol, --drop-methods and --drop-normal-model set section 3's runs (exploration)\n");
      return 0;
    } else {
      std::fprintf(stderr, "verify_cvode: unknown argument '%s' (try --help)\n", a.c_str());
      return 2;
    }
  }
  if (sections.find('1') != std::string::npos) head_on(out);
  if (sections.find('2') != std::string::npos) oblique(out);
  if (sections.find('3') != std::string::npos) rest_drop(out);
  std::printf("\n%s\n", failures.empty() ? "all checks passed" : "FAILED:");
  for (const auto& f : failures) std::printf("  %s\n", f.c_str());
  return failures.empty() ? 0 : 1;
}
