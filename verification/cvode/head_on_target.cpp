// Verification case cvode_head_on: the CVODE head-on target of issue 14 (item 5). Writes
// head_on_target.csv (every run) and head_on_floor.csv (the sweep of |x| at a fixed gap), prints
// both, exits 1 when an Adams or erk run far out (|x| = 30 m) exceeds a displacement state's bound (the round-off floor is back),
// with --strict also when an Adams run misses the target (ctest verification.cvode_head_on
// and, label `target`, verification.cvode_head_on_target: not met, see the README), 2 on a usage
// error.
//
// The pair: unequal spheres, d = 4 and 7 mm, ρ = 1200 kg/m³ (as verify_cvode), K1 = 4e4 N/m,
// e = 0.6 (K2 = K1/e²), μ = 0, approaching at u0 = 1 m/s along x. Exact answers (Walton's law, a
// linear spring on each branch, verify_cvode section 1): the rebound ratio e = √(K1/K2) and the
// force duration t_c = (π/2)(1 + e)√(m*/K1) from the start root to the release root.
//   m1 = 4.021e-5 kg, m2 = 2.155e-4 kg, m* = 3.389e-5 kg, √(m*/K1) = 2.911e-5 s,
//   t_c = 7.316e-5 s, loading amplitude A = u0·√(m*/K1) = 2.911e-5 m, unloading amplitude
//   α_max − α0 = e²A = 1.048e-5 m.
// Target: |Δe| ≤ 1e-12 and |Δt_c|/t_c ≤ 1e-12 for every run, with at most 400 RHS evaluations
// (the whole run, approach included; root evaluations are reported beside them). Runs: 8 start
// gaps (2.0e-5 m × (1 + 0.13k), k = 0..7: the approach steps grow geometrically, so the first root
// falls at 8 different phases of the step sequence), the pair's contact point at 0, at 0.0125,
// 0.025 and 0.05 m along each axis and at the corner (0.05, −0.05, 0.05) m of a box of the thesis's
// size, frames drifting at 0, 1 and 5 m/s (along (1, 2, 2)/3, added to both spheres), Adams,
// BDF and ARKODE's explicit Runge–Kutta (erk, Dormand–Prince 5(4), local origins as Adams), at the
// tightest tolerance the scene reader accepts (rtol = atol = 100·u = 2.2e-14).
//
// The round-off floor. A coordinate x is stored to u/2·|x| (u = DBL_EPSILON = 2.2e-16), and every
// step writes the positions anew (the Nordsieck predictor and corrector add to them), so each step
// adds an independent error of about u·|x| to the separation x2 − x1. The contact is a linear
// oscillator on each branch, and a position error δ changes its amplitude by up to δ, relative
// δ/A while loading and δ/(e²A) while unloading: so after N_c steps in contact
//   |Δe| ≈ e·√N_c·u·|x|/(e²A) = √N_c·u·|x|/(e·A),
// for these spheres (e·A = 1.75e-5 m, N_c ≈ 70–110 steps in contact at this rtol, half the run's)
// about 1.2e-10·|x|/m: 1e-12 is reached at |x| ≈ 1 cm, and at |x| = 0.05 m the floor is 6e-12,
// above the target. (The position weight's own round-off term, 16·u·|x|, lets each step err by
// that much, 1.8e-16 m at 0.05 m: the floor is met in practice.) The start and release roots move
// by the position error over the approach speed, u·|x|/u0, relative 1.5e-13 at 0.05 m. So the
// state cannot hold absolute coordinates: CvodeIntegrator (Adams) integrates each coordinate's
// displacement from its value at setup (cvode/impl.hpp, "local origins"), and |x| above becomes
// the displacement, ≤ 5 m/s × (gap/u0 + 1.2 t_c) = 6e-4 m in the fastest frame here: a floor of
// 8e-14. head_on_floor.csv shows where the error meets the floor: the pair at |x| from 0 to 30 m at
// one gap, beside the floor an absolute state would have.
//
// Checks. Exit 1 when an Adams or erk run at |x| = 30 m (8 gaps, no drift) exceeds what a state of
// displacements allows there; an absolute state adds its floor, far above that (the power,
// checked too). A displacement state's error is the integration error, bounded as in
// verify_cvode section 1 with the N_int = 12 integrated components (n = 2, μ = 0: ω and the slot
// pool weighted out; WRMS ≤ 1 gives each |δv_i| ≤ √N_int·tol_v, |δx_i| ≤ √N_int·tol_x, both
// spheres add to the relative motion, errors add over the N steps, the oscillator does not
// amplify them):
//   |Δe|   ≤ B_e = 2N√N_int·(tol_v/u0 + tol_x/(e·A)) + u·|x|/(e·A),
//   |Δt_c| ≤ B_t = 2N√N_int·(tol_x + tol_v·t_c)/(e·u0) + u·|x|/(e·u0) + 2·100u·(t_end + h),
// tol_v = rtol·u0 + atol·V, tol_x = (rtol + atol)·L + 16u·|z| (the weights; L, V the scales,
// |z| ≤ gap + A + |w|·t_end the displacement, w the drift); the u·|x| terms are the force and the root seeing the absolute
// separation xref + z rounded once at each evaluation (not accumulated), the last CVODE's root
// tolerance at both roots. An absolute state adds the random walk of its stored coordinates,
// σ_e = √N_c·u·|x|/(e·A) and σ_t = √N_c·u·|x|/(e·u0) (N_c = N/2 in contact): a run falls
// below B with probability ≈ 2Φ(B/σ) − 1, all 8 with its 8th power; the check requires
// σ ≥ 3B for both (an absolute state passes all 8 with probability < 0.26^8 = 2e-5). At the
// places of the box (|x| ≤ 0.09 m) the floor, 6e-12 at 0.05 m, is below B (≈ 4e-11 here), so the
// box runs test the target (--strict), not the floor.
#include <fmt/format.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "integrate/cvode.hpp"
#include "integrate/fixed_step.hpp"
#include "run/simulation.hpp"
#include "scene/scene.hpp"
#include "../output_file.hpp"

using sievedem::verification::open_output;

namespace {

using namespace sievedem;

constexpr double kRho = 1200.0, kK1 = 4e4, kE = 0.6, kD1 = 0.004, kD2 = 0.007, kU0 = 1.0;
constexpr double kTarget = 1e-12;  // |Δe| and |Δt_c|/t_c (issue 14, item 5)
constexpr long kMaxRhs = 400;      // RHS evaluations per run (issue 14, item 5)
constexpr double kFarPlace = 30.0;  // m: the floor check's |x| (header: where an absolute state's floor is ≥ 3 B)
constexpr double kOverlapScale = 1e-3;  // L = 1e-3 d_min (cvode.hpp)
double kTol = kCvodeMinTolerance;  // the tightest rtol = atol the reader accepts (--tol: exploration)

double mass(double d) { return kRho * M_PI * d * d * d / 6.0; }

struct Result {
  double de, dtc_rel;
  long rhs, roots, steps;
  double be, bt_rel, sigma_e, sigma_t_rel;  // the bounds of a displacement state and an absolute state's floor (header)
};

// One head-on run: the contact point at p, the relative velocity u0 along x, a drift w of both.
Result run(const std::string& method, double gap, const Vec3& p, const Vec3& w, double tol) {
  const double m1 = mass(kD1), m2 = mass(kD2), M = m1 + m2, ms = m1 * m2 / M;
  const double r1 = 0.5 * kD1, r2 = 0.5 * kD2;
  // Sphere 1 left of the contact point, sphere 2 right, the gap split so that the contact point
  // (where the surfaces meet) stays at p in the centre-of-mass frame.
  const Vec3 x1 = p - Vec3(r1 + gap * m2 / M, 0, 0), x2 = p + Vec3(r2 + gap * m1 / M, 0, 0);
  const Vec3 v1 = w + Vec3(kU0 * m2 / M, 0, 0), v2 = w - Vec3(kU0 * m1 / M, 0, 0);
  const double tc = walton_contact_time(kK1, kK1 / (kE * kE), ms);
  const double duration = gap / kU0 + 1.2 * tc;
  std::string text = fmt::format(
      "[[material]]\nname = \"m\"\ndensity = {}\nstiffness = {}\nrestitution = {}\nfriction = 0\n"
      "tangential_stiffness_ratio = 0\n\n",
      kRho, kK1, kE);
  for (const auto& [d, x, v] : {std::tuple{kD1, x1, v1}, std::tuple{kD2, x2, v2}})
    text += fmt::format("[[particle]]\ndiameter = {:.17g}\nposition = [{:.17g}, {:.17g}, {:.17g}]\nvelocity = [{:.17g}, {:.17g}, {:.17g}]\n\n",
                        d, x[0], x[1], x[2], v[0], v[1], v[2]);
  text += fmt::format("[integrator]\nkind = \"cvode\"\nmethod = \"{}\"\nrtol = {:.17g}\natol = {:.17g}\n", method, tol, tol);
  text += fmt::format("\n[run]\nduration = {:.17g}\n", duration);
  Simulation sim(parse_scene(text, "cvode_head_on"));
  auto& cv = dynamic_cast<CvodeIntegrator&>(sim.integrator());
  cv.log_events(true);
  sim.run_until(duration, 0.0, nullptr);
  double t_start = NAN, t_end = NAN;
  for (const CvodeEvent& ev : cv.events()) {
    if (ev.from == NormalBranch::separated && ev.to == NormalBranch::loading) t_start = ev.t;
    if (ev.to == NormalBranch::released && std::isnan(t_end)) t_end = ev.t;
  }
  // Rebound: the relative velocity along x over the approach speed (the drift cancels).
  const double u = sim.state().vel()(0, 1) - sim.state().vel()(0, 0);
  Result r;
  r.de = std::abs(u / kU0 - kE);
  r.dtc_rel = std::abs((t_end - t_start) - tc) / tc;  // NaN (a miss) when a root was not found
  r.rhs = sim.integrator().counters().force_evaluations;
  r.roots = cv.cvode_counters().root_evaluations;
  r.steps = sim.integrator().counters().steps;
  // The bounds (header). L = min(1e-3 d_min, V_s·√(m*/K1)), V = L·√(K1/m*), V_s = u0 (the scene's
  // velocity spread), as CvodeIntegrator's scales.
  const double A = kU0 * std::sqrt(ms / kK1), L = std::min(kOverlapScale * std::min(kD1, kD2), kU0 * std::sqrt(ms / kK1));
  const double V = L * std::sqrt(kK1 / ms), n_int = 12, x_abs = p.norm() + r2 + gap;
  const double tol_v = tol * kU0 + tol * V, tol_x = 2 * tol * L + 16 * DBL_EPSILON * (gap + A + w.norm() * duration);
  const double N = static_cast<double>(r.steps), round_x = DBL_EPSILON * x_abs;
  r.be = 2 * N * std::sqrt(n_int) * (tol_v / kU0 + tol_x / (kE * A)) + round_x / (kE * A);
  r.bt_rel = (2 * N * std::sqrt(n_int) * (tol_x + tol_v * tc) / (kE * kU0) + round_x / (kE * kU0) + 2 * 100 * DBL_EPSILON * 2 * duration) / tc;
  r.sigma_e = std::sqrt(N / 2) * round_x / (kE * A);
  r.sigma_t_rel = std::sqrt(N / 2) * round_x / (kE * kU0) / tc;
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = ".";
  bool strict = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a == "--tol" && i + 1 < argc) kTol = std::atof(argv[++i]);
    else if (a == "--strict") strict = true;
    else if (a == "--help" || a == "-h") {
      std::printf("usage: verify_cvode_head_on [--out DIR] [--strict] [--tol RTOL]\n"
                  "  writes head_on_target.csv and head_on_floor.csv into DIR; exits 1 when the round-off floor of absolute coordinates is back,\n"
                  "  with --strict also when a run misses the issue's target; --tol sets rtol = atol (exploration)\n");
      return 0;
    } else {
      std::fprintf(stderr, "verify_cvode_head_on: unknown argument '%s' (try --help)\n", a.c_str());
      return 2;
    }
  }
  std::filesystem::create_directories(out);
  const double m1 = mass(kD1), m2 = mass(kD2), ms = m1 * m2 / (m1 + m2);
  const double A = kU0 * std::sqrt(ms / kK1);
  std::printf("head-on target: d = %g/%g m, K1 = %g N/m, e = %g, u0 = %g m/s; m* = %.4e kg, A = u0·sqrt(m*/K1) = %.4e m, "
              "e·A = %.4e m, t_c = %.4e s; rtol = atol = %.3g\n",
              kD1, kD2, kK1, kE, kU0, ms, A, kE * A, walton_contact_time(kK1, kK1 / (kE * kE), ms), kTol);
  std::vector<std::string> failures, misses;  // failures: exit 1; misses of the target: exit 1 with --strict

  // ---- the target: every gap, position and frame ----
  std::vector<double> gaps;
  for (int k = 0; k < 8; ++k) gaps.push_back(2.0e-5 * (1 + 0.13 * k));
  std::vector<std::pair<std::string, Vec3>> places = {{"origin", Vec3::Zero()}};
  for (int axis = 0; axis < 3; ++axis)
    for (double s : {0.0125, 0.025, 0.05}) {
      Vec3 p = Vec3::Zero();
      p[axis] = s;
      places.push_back({fmt::format("{}={}", "xyz"[axis], s), p});
    }
  places.push_back({"corner", Vec3(0.05, -0.05, 0.05)});
  const Vec3 dir = Vec3(1, 2, 2) / 3.0;
  std::ofstream csv = open_output(out + "/head_on_target.csv");
  csv << "method [text],place [text],x [m],y [m],z [m],drift [m/s],gap [m],rtol [1],e_error [1],tc_rel_error [1],"
         "rhs_evaluations [1],root_evaluations [1],steps [1],meets_target [text]\n";
  std::printf("\n%-6s %-9s %-6s | worst over 8 gaps: %-10s %-12s %-5s %-5s\n", "method", "place", "drift", "|Δe|", "|Δt_c|/t_c", "RHS",
              "roots");
  long erk_misses = 0;
  for (const std::string method : {"adams", "bdf", "erk"}) {
    double worst_e = 0, worst_t = 0, origin_e = 0, origin_t = 0;
    long worst_rhs = 0, worst_roots = 0;
    for (const auto& [name, p] : places)
      for (double drift : {0.0, 1.0, 5.0}) {
        double we = 0, wt = 0;
        long wr = 0, wg = 0;
        for (double gap : gaps) {
          const Result r = run(method, gap, p, drift * dir, kTol);
          const bool ok = r.de <= kTarget && r.dtc_rel <= kTarget && r.rhs <= kMaxRhs;
          csv << fmt::format("{},{},{},{},{},{},{:.6e},{:.3e},{:.3e},{:.3e},{},{},{},{}\n", method, name, p[0], p[1], p[2], drift, gap, kTol,
                             r.de, r.dtc_rel, r.rhs, r.roots, r.steps, ok ? "yes" : "no");
          // Adams is the target's method; BDF is reported beside it (issue 14, item 5).
          if (method == "erk" && !ok) ++erk_misses;
          if (method == "adams" && !ok)
            misses.push_back(fmt::format("adams {} drift {} m/s gap {:.4e} m: |Δe| = {:.3e}, |Δt_c|/t_c = {:.3e}, {} RHS", name, drift, gap,
                                           r.de, r.dtc_rel, r.rhs));
          we = std::max(we, r.de), wt = std::max(wt, std::isnan(r.dtc_rel) ? HUGE_VAL : r.dtc_rel);
          wr = std::max(wr, r.rhs), wg = std::max(wg, r.roots);
        }
        std::printf("%-6s %-9s %-6.0f | %-10.3e %-12.3e %-5ld %-5ld\n", method.c_str(), name.c_str(), drift, we, wt, wr, wg);
        worst_e = std::max(worst_e, we), worst_t = std::max(worst_t, wt);
        if (name == "origin") origin_e = std::max(origin_e, we), origin_t = std::max(origin_t, wt);
        worst_rhs = std::max(worst_rhs, wr), worst_roots = std::max(worst_roots, wg);
      }
    std::printf("%s worst: |Δe| = %.3e, |Δt_c|/t_c = %.3e, %ld RHS, %ld root evaluations (target %.0e, %ld RHS); "
                "worst in the box / worst at the origin (reported): %.2f (|Δe|), %.2f (|Δt_c|/t_c)\n\n",
                method.c_str(), worst_e, worst_t, worst_rhs, worst_roots, kTarget, kMaxRhs, worst_e / origin_e, worst_t / origin_t);
  }

  // ---- the floor check: |x| = 10 m, 8 gaps, no drift (header) ----
  // BDF keeps absolute coordinates (cvode/solver.cpp, "local origins"): reported, not checked.
  std::printf("floor check at |x| = %g m (8 gaps, no drift): error against the bound B of a state of displacements, and an\n"
              "absolute state's floor sigma (must be >= 3 B: the check's power)\n", kFarPlace);
  for (const std::string method : {"adams", "erk", "bdf"}) {
    double we = 0, wt = 0, be = HUGE_VAL, bt = HUGE_VAL, se = HUGE_VAL, st = HUGE_VAL, over_e = 0, over_t = 0;
    for (double gap : gaps) {
      const Result r = run(method, gap, Vec3(kFarPlace, 0, 0), Vec3::Zero(), kTol);
      csv << fmt::format("{},far,{},0,0,0,{:.6e},{:.3e},{:.3e},{:.3e},{},{},{},{}\n", method, kFarPlace, gap, kTol, r.de, r.dtc_rel, r.rhs,
                         r.roots, r.steps, r.de <= kTarget && r.dtc_rel <= kTarget && r.rhs <= kMaxRhs ? "yes" : "no");
      we = std::max(we, r.de), wt = std::max(wt, std::isnan(r.dtc_rel) ? HUGE_VAL : r.dtc_rel);
      over_e = std::max(over_e, r.de / r.be), over_t = std::max(over_t, std::isnan(r.dtc_rel) ? HUGE_VAL : r.dtc_rel / r.bt_rel);
      be = std::min(be, r.be), bt = std::min(bt, r.bt_rel), se = std::min(se, r.sigma_e / r.be), st = std::min(st, r.sigma_t_rel / r.bt_rel);
    }
    std::printf("  %-6s worst |Δe| = %.3e (worst |Δe|/B_e %.3f, B_e >= %.2e, sigma_e/B_e >= %.1f), worst |Δt_c|/t_c = %.3e "
                "(worst/B_t %.3f, B_t/t_c >= %.2e, sigma_t/B_t >= %.1f)\n",
                method.c_str(), we, over_e, be, se, wt, over_t, bt, st);
    if (method == "bdf") continue;
    if (over_e > 1 || over_t > 1)
      failures.push_back(fmt::format("{}: the error at |x| = {} m exceeds a state of displacements' bound (|Δe|/B_e {:.3f}, "
                                     "|Δt_c|/B_t {:.3f}): the round-off floor of absolute coordinates is back", method, kFarPlace,
                                     over_e, over_t));
    if (se < 3 || st < 3)
      failures.push_back(fmt::format("{}: at |x| = {} m an absolute state's floor is not 3 B (sigma_e/B_e {:.2f}, sigma_t/B_t {:.2f}): "
                                     "the floor check has no power", method, kFarPlace, se, st));
  }
  std::printf("\n");

  // ---- where the error meets the floor: |x| swept at one gap, no drift, Adams ----
  std::ofstream fl = open_output(out + "/head_on_floor.csv");
  fl << "method [text],x [m],drift [m/s],gap [m],e_error [1],tc_rel_error [1],absolute_state_floor [1],rhs_evaluations [1],"
        "root_evaluations [1]\n";
  std::printf("floor sweep (Adams, gap %.3e m, contact point at (x, 0, 0)): |Δe| against sqrt(N_c)·u·|x|/(e·A) of an absolute state\n",
              gaps[3]);
  for (double x : {0.0, 1e-3, 3e-3, 1e-2, 3e-2, 5e-2, 0.1, 0.3, 1.0, 3.0, 30.0}) {
    const Result r = run("adams", gaps[3], Vec3(x, 0, 0), Vec3::Zero(), kTol);
    const double floor = std::sqrt(static_cast<double>(r.steps) / 2) * DBL_EPSILON * x / (kE * A);  // ~half the steps in contact
    fl << fmt::format("adams,{},0,{:.6e},{:.3e},{:.3e},{:.3e},{},{}\n", x, gaps[3], r.de, r.dtc_rel, floor, r.rhs, r.roots);
    std::printf("  |x| = %-6g m  |Δe| = %.3e  |Δt_c|/t_c = %.3e  (absolute-state floor %.1e)  %ld RHS, %ld roots\n", x, r.de, r.dtc_rel,
                floor, r.rhs, r.roots);
  }

  std::printf("\nthe issue's target (Adams, |Δe| and |Δt_c|/t_c <= %.0e, <= %ld RHS): %s\n", kTarget, kMaxRhs,
              misses.empty() ? "met by every run" : fmt::format("NOT met by {} of {} runs", misses.size(), 8 * places.size() * 3).c_str());
  std::printf("the same target with erk: %s\n", erk_misses == 0 ? "met by every run"
                                                               : fmt::format("NOT met by {} of {} runs", erk_misses, 8 * places.size() * 3).c_str());
  if (strict)
    for (const auto& f : misses) std::printf("  %s\n", f.c_str());
  std::printf("\n%s\n", failures.empty() ? "the round-off floor of absolute coordinates: absent (passed)" : "FAILED:");
  for (const auto& f : failures) std::printf("  %s\n", f.c_str());
  return failures.empty() && (!strict || misses.empty()) ? 0 : 1;
}
