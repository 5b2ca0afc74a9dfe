// Study speed_accuracy: error against cost for the fixed-step schemes (symplectic Euler, velocity
// Verlet; n = t_c/dt steps per collision) and CVODE (Adams with fixed-point iteration, BDF with
// Newton and dense LU; with and without switching events) and ARKODE's explicit Runge–Kutta
// (arkode_erk, with events; rtol swept, atol = rtol) on four cases:
//   a  head_on   two equal spheres, e = 0.9, μ = 0, 1 m/s: error |e − √(K1/K2)|
//   b  oblique   a sphere hits a plane at 45°, 0.5 m/s, μ = 0.8 (partial slip, a slip reversal):
//                error max(|Δv|, R|Δω|)/v0 of the rebound against the reference
//   c  cradle    a chain of 10 spheres with gaps of 1e-4 d, struck at one end at 0.5 m/s, μ = 0:
//                error max_i |Δv_i|/v0 after 1.2 ms (pulse through the chain and back)
//   d  bed       50 spheres (two layers, periodic 0.0525 m × 0.0525 m cell) on a plane vibrating at
//                vy = 0.3 cos(2π·50 t) m/s, μ = 0.5, gravity, 0.05 s (0.01 s in the reduced sweep),
//                R replicas (initial jitter from seed 7 + replica; R = 5, 3 reduced): what users
//                measure, two observables time-averaged over the second half of the run, sampled
//                every 0.25 ms: the bed height h = mean y of the spheres (case d_bed_height, error
//                |Δh|/d) and the granular temperature T = mean over spheres of |v − v̄|²/3
//                (d_bed_temperature, error |ΔT|/T_ref). Δ is the mean over the replicas of the
//                paired difference (same replica, setting − reference), with its Student-t 95 %
//                interval (R − 1 degrees of freedom); a setting whose interval covers 0 is as
//                accurate as the reference can tell. The bed is chaotic: its trajectory diverges
//                from any reference within the run, its statistics need not.
// The reference of b and c is CVODE Adams with events at rtol = 1e-11, checked against BDF at the
// same rtol (printed). For d CVODE at a tight rtol is out of reach (hours: the bed has a switch
// somewhere at almost every instant), so its reference is velocity Verlet at n = 4000 (500 in
// the reduced sweep), on the same replicas, checked against n/2 (printed). Fixed steps: the worst
// case over `phases` contact phases (the first contact starts a fraction φ into a step; for d one
// run per replica). Cost: RHS evaluations
// (CVODE: its own, the difference-quotient Jacobian's, and the root-function evaluations, each a
// pass over the contacts like one RHS), wall seconds and CPU seconds (the process's CPU clock,
// CLOCK_PROCESS_CPUTIME_ID: what a shared machine's other load does not inflate) of the run loop.
//
// Writes speed_accuracy.csv and prints a table of the cheapest run of each integrator that reaches
// a target error per case; exits 1 when a sanity check fails (errors must fall with n and with
// rtol on case a, CVODE and erk with events must reach 1e-6 on case a, case d's reference must resolve
// velocity Verlet's error at its coarsest n), 2 on a usage error.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "integrate/cvode.hpp"
#include "integrate/fixed_step.hpp"
#include "scene/scene.hpp"
#include "run/simulation.hpp"
#include "study/replica_summary.hpp"
#include "../output_file.hpp"

using sievedem::verification::open_output;

namespace {

using namespace sievedem;

constexpr double kDiameter = 0.01;   // m
constexpr double kDensity = 1200.0;  // kg/m³
constexpr double kK1 = 1.55e5;       // N/m
constexpr double kRatk = 0.773;      // K0/K1

struct Setting {
  // symplectic_euler | velocity_verlet | cvode_adams | cvode_bdf (+ _noevents) | arkode_erk (ARKODE's
  // explicit Runge–Kutta, Dormand–Prince 5(4), with events)
  std::string family;
  double value;        // n (fixed) or rtol (CVODE)
  std::string integrator_toml() const {
    if (family == "symplectic_euler" || family == "velocity_verlet")
      return fmt::format("kind = \"fixed\"\nscheme = \"{}\"\nsteps_per_collision = {:.17g}\n", family, value);
    const bool bdf = family.find("bdf") != std::string::npos;
    const bool events = family.find("noevents") == std::string::npos;
    if (family == "arkode_erk")
      return fmt::format("kind = \"cvode\"\nmethod = \"erk\"\nrtol = {:.3g}\natol = {:.3g}\nevents = true\n", value, value);
    return fmt::format("kind = \"cvode\"\nmethod = \"{}\"\nrtol = {:.3g}\natol = {:.3g}\nevents = {}\n",
                       bdf ? "bdf" : "adams", value, value, events ? "true" : "false");
  }
  bool fixed() const { return family.rfind("cvode", 0) != 0 && family.rfind("arkode", 0) != 0; }
};

struct Outcome {
  State state;
  Particles particles;
  IntegratorCounters counters;
  long root_evaluations = 0;
  double wall = 0;
  double cpu = 0;  // s, process CPU time of the run loop
  std::string events;  // CVODE --single: switches by root function
  double height = NAN, temperature = NAN;  // m, m²/s²: case d's time means (BedSampler)
};

// Case d's observables, sampled at each output time from t_from on: the bed height (mean y of the
// spheres, m) and the granular temperature (mean over spheres of |v − v̄|²/3, m²/s², v̄ the mean
// velocity), each summed for a time mean.
struct BedSampler : Observer {
  double t_from = 0;
  double sum_h = 0, sum_T = 0;
  long count = 0;
  void on_output(const Simulation& sim) override {
    const State& s = sim.state();
    if (sim.time() < t_from - 1e-12 || s.size() == 0) return;
    const double n = static_cast<double>(s.size());
    Vec3 vbar = Vec3::Zero();
    double h = 0;
    for (std::size_t i = 0; i < s.size(); ++i) h += s.pos()(1, i), vbar += s.vel().col(i);
    vbar /= n;
    double T = 0;
    for (std::size_t i = 0; i < s.size(); ++i) T += (s.vel().col(i) - vbar).squaredNorm();
    sum_h += h / n;
    sum_T += T / (3.0 * n);
    ++count;
  }
};

std::string materials(double e, double mu) {
  return fmt::format("[[material]]\nname = \"m\"\ndensity = {}\nstiffness = {}\nrestitution = {}\nfriction = {}\n"
                     "tangential_stiffness_ratio = {}\n\n",
                     kDensity, kK1, e, mu, mu > 0 ? kRatk : 0.0);
}
std::string particle(const Vec3& x, const Vec3& v, double d = kDiameter) {
  return fmt::format("[[particle]]\ndiameter = {:.17g}\nposition = [{:.17g}, {:.17g}, {:.17g}]\nvelocity = [{:.17g}, {:.17g}, {:.17g}]\n\n",
                     d, x[0], x[1], x[2], v[0], v[1], v[2]);
}

double mass(double d = kDiameter) { return kDensity * M_PI * d * d * d / 6.0; }
// t_c of two equal spheres (what steps_per_collision refers to).
double pair_tc(double e) { return walton_contact_time(kK1, kK1 / (e * e), 0.5 * mass()); }

// One run. Its wall and CPU times are each the least over repetitions that together take at least
// kTimedSeconds of wall time (at most kMaxRepeats): single runs of a few microseconds are otherwise
// timer noise.
double cpu_now() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}
constexpr double kTimedSeconds = 0.02;
constexpr double kBedSampleInterval = 2.5e-4;  // s: 80 samples a 50 Hz period
constexpr int kMaxRepeats = 50;
// With a sampler (case d), every run stops at multiples of `interval` (CVODE too, as a user's run
// with outputs would) and the last run's time means are returned.
Outcome run(const std::string& scene_body, const Setting& s, double duration, bool log = false, bool timed = true,
            BedSampler* sampler = nullptr, double interval = 0) {
  const std::string text = scene_body + "[integrator]\n" + s.integrator_toml() + fmt::format("\n[run]\nduration = {:.17g}\n", duration);
  const Scene scene = parse_scene(text, "speed_accuracy");
  double best = HUGE_VAL, best_cpu = HUGE_VAL, total = 0;
  for (int k = 0; k < kMaxRepeats && (k == 0 || (timed && total < kTimedSeconds)); ++k) {
    Simulation again(scene);
    BedSampler scratch;
    if (sampler) scratch.t_from = sampler->t_from;
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpu_now();
    again.run_until(duration, interval, sampler ? &scratch : nullptr);
    const double c = cpu_now() - c0;
    const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::min(best, w);
    best_cpu = std::min(best_cpu, c);
    total += w;
  }
  Simulation sim(scene);
  if (auto* cv = dynamic_cast<CvodeIntegrator*>(&sim.integrator())) cv->log_events(log);
  if (sampler) sampler->sum_h = sampler->sum_T = 0, sampler->count = 0;
  sim.run_until(duration, interval, sampler);
  Outcome o;
  if (sampler && sampler->count > 0) o.height = sampler->sum_h / sampler->count, o.temperature = sampler->sum_T / sampler->count;
  o.wall = best;
  o.cpu = best_cpu;
  o.state = sim.state();
  o.particles = sim.dynamics().particles();
  o.counters = sim.integrator().counters();
  if (auto* cv = dynamic_cast<const CvodeIntegrator*>(&sim.integrator())) {
    o.root_evaluations = cv->cvode_counters().root_evaluations;
    if (log) {
      const char* what[] = {"start/end", "load/reload", "release/recompress", "stick/slide", "reversal"};
      long by[5] = {0, 0, 0, 0, 0}, late = 0;
      for (const CvodeEvent& e : cv->events())
        if (e.root >= 0) ++by[e.root], late += e.late;
      for (int r = 0; r < 5; ++r) o.events += fmt::format("{} {}, ", what[r], by[r]);
      o.events += fmt::format("late {}, capped steps {}", late, cv->cvode_counters().capped_steps);
    }
  }
  return o;
}

// ---- the cases: scene text for a phase φ of a fixed step (ignored by CVODE) ----
struct Case {
  std::string name;
  double duration;
  std::function<std::string(const Setting&, double phi)> scene;
  std::function<double(const Outcome&, const Outcome* ref)> error;  // ref null for a
  bool needs_reference;
  bool phased;
  std::vector<double> n_full = {10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000};  // n = 5 is refused (n >= 7.05)
  std::vector<double> n_reduced = {10, 100, 1000};
  std::vector<double> rtol_full = {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10};
  std::vector<double> rtol_reduced = {1e-4, 1e-7};
  std::vector<double> bdf_full = rtol_full, bdf_reduced = rtol_reduced;  // BDF (dense LU) may be limited
  // Case d: a scene per replica, how many, and when the time means start (s).
  std::function<std::string(int replica)> replica_scene;
  int replicas = 0;
  double average_from = 0;
};

double fixed_dt(const Setting& s, double e) { return s.fixed() ? pair_tc(e) / s.value : 0.0; }

Case head_on() {
  constexpr double e = 0.9, u0 = 1.0;
  Case c;
  c.name = "a_head_on";
  c.duration = 3e-4;
  c.phased = true;
  c.needs_reference = false;
  c.scene = [=](const Setting& s, double phi) {
    const double dt = fixed_dt(s, e);
    const double gap = dt > 0 ? u0 * (2 + phi) * dt : 2e-5;
    const double x = 0.5 * (kDiameter + gap);
    return materials(e, 0.0) + particle({-x, 0, 0}, {0.5 * u0, 0, 0}) + particle({x, 0, 0}, {-0.5 * u0, 0, 0});
  };
  c.error = [=](const Outcome& o, const Outcome*) {
    const double u = o.state.vel()(0, 1) - o.state.vel()(0, 0);
    return std::abs(u / u0 - e);
  };
  return c;
}

double velocity_error(const Outcome& o, const Outcome& r, double v0) {
  double err = 0;
  for (std::size_t i = 0; i < o.state.size(); ++i) {
    err = std::max(err, (o.state.vel().col(i) - r.state.vel().col(i)).norm() / v0);
    err = std::max(err, o.particles.radius[i] * (o.state.omega().col(i) - r.state.omega().col(i)).norm() / v0);
  }
  return err;
}

Case oblique() {
  constexpr double e = 0.9, mu = 0.8, v = 0.5;
  Case c;
  c.name = "b_oblique";
  c.duration = 4e-4;
  c.phased = true;
  c.needs_reference = true;
  c.scene = [=](const Setting& s, double phi) {
    const double dt = fixed_dt(s, e);
    const double gap = dt > 0 ? v * (2 + phi) * dt : 2e-5;
    return materials(e, mu) + "[[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\n" +
           particle({0, 0.5 * kDiameter + gap, 0}, {v, -v, 0});
  };
  c.error = [=](const Outcome& o, const Outcome* r) { return velocity_error(o, *r, v * std::sqrt(2.0)); };
  return c;
}

Case cradle() {
  constexpr double e = 0.9, v = 0.5, gap = 1e-4 * kDiameter;
  constexpr int chain = 10;
  Case c;
  c.name = "c_cradle";
  c.duration = 1.2e-3;
  c.phased = true;
  c.needs_reference = true;
  c.scene = [=](const Setting& s, double phi) {
    const double dt = fixed_dt(s, e);
    const double g0 = dt > 0 ? v * (2 + phi) * dt : 2e-5;
    std::string t = materials(e, 0.0) + particle({-kDiameter - g0, 0, 0}, {v, 0, 0});
    for (int k = 0; k < chain; ++k) t += particle({k * (kDiameter + gap), 0, 0}, {0, 0, 0});
    return t;
  };
  c.error = [=](const Outcome& o, const Outcome* r) { return velocity_error(o, *r, v); };
  return c;
}

Case bed(bool full) {
  constexpr double e = 0.9, mu = 0.5, pitch = 1.05 * kDiameter, L = 5 * pitch;
  Case c;
  c.name = "d_bed";
  c.duration = full ? 0.05 : 0.01;  // the reduced sweep: the first impacts on the plate
  c.average_from = 0.5 * c.duration;
  c.replicas = full ? 5 : 3;
  c.n_full = {10, 20, 50, 100, 200, 500, 1000};
  c.n_reduced = {10, 100};
  c.rtol_full = {1e-3, 1e-4, 1e-5};
  c.rtol_reduced = {1e-4};
  c.bdf_full = {};  // a dense LU of ~800 unknowns per Jacobian: 30–60 s a run, times R replicas
  c.bdf_reduced = {};
  c.phased = false;
  c.needs_reference = true;
  c.replica_scene = [=](int replica) {
    std::string t = "gravity = [0, -9.81, 0]\n\n" + materials(e, mu) +
                    fmt::format("[box]\nperiodic = [\"x\", \"z\"]\nlo = [0, -1, 0]\nhi = [{}, 1, {}]\n\n", L, L) +
                    "[[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n"
                    "motion = { velocity_amplitude = [0, 0.3, 0], frequency = [0, 50, 0] }\n\n";
    std::mt19937_64 rng(7 + replica);
    std::uniform_real_distribution<double> jitter(-0.02 * kDiameter, 0.02 * kDiameter), vel(-0.05, 0.05);
    for (int layer = 0; layer < 2; ++layer)
      for (int i = 0; i < 5; ++i)
        for (int k = 0; k < 5; ++k) {
          const Vec3 x((i + 0.5 + 0.25 * layer) * pitch + jitter(rng), (0.52 + 1.1 * layer) * kDiameter + std::abs(jitter(rng)),
                       (k + 0.5 + 0.25 * layer) * pitch + jitter(rng));
          t += particle(x, {vel(rng), vel(rng), vel(rng)});
        }
    return t;
  };
  const auto replica0 = c.replica_scene;
  c.scene = [replica0](const Setting&, double) { return replica0(0); };  // --single: replica 0
  c.error = [](const Outcome&, const Outcome*) { return static_cast<double>(NAN); };  // see bed_sweep
  return c;
}

struct Row {
  std::string c, family;
  double value, error;
  long rhs, roots, steps, jac, reinit, events, etf, ncf;
  double wall, cpu;
  double difference = NAN, ci95 = NAN;  // case d: the signed mean difference and its 95 % half-width
};

// Case d over its replicas: one row per setting for each observable, d_bed_height (Δh/d) and
// d_bed_temperature (ΔT/T_ref), Δ the mean paired difference against the reference with its
// Student-t 95 % interval; cost columns are the means per replica.
struct BedRun {
  std::vector<Outcome> replicas;
};
BedRun bed_runs(const Case& c, const Setting& s, bool timed) {
  BedRun b;
  for (int r = 0; r < c.replicas; ++r) {
    BedSampler sampler;
    sampler.t_from = c.average_from;
    b.replicas.push_back(run(c.replica_scene(r), s, c.duration, false, timed, &sampler, kBedSampleInterval));
  }
  return b;
}
std::vector<Row> bed_rows(const BedRun& b, const BedRun& ref, const std::string& family, double value) {
  std::vector<double> dh, dT;
  double T_ref = 0, wall = 0, cpu = 0;
  long rhs = 0, roots = 0, steps = 0, jac = 0, reinit = 0, events = 0, etf = 0, ncf = 0;
  const std::size_t R = b.replicas.size();
  for (std::size_t r = 0; r < R; ++r) {
    const Outcome &o = b.replicas[r], &q = ref.replicas[r];
    dh.push_back((o.height - q.height) / kDiameter);
    dT.push_back(o.temperature - q.temperature);
    T_ref += q.temperature / R;
    rhs += o.counters.force_evaluations, roots += o.root_evaluations, steps += o.counters.steps;
    jac += o.counters.jacobian_evaluations, reinit += o.counters.reinitialisations, events += o.counters.root_events;
    etf += o.counters.error_test_failures, ncf += o.counters.convergence_failures;
    wall += o.wall / R, cpu += o.cpu / R;
  }
  for (double& x : dT) x /= T_ref;
  for (std::size_t r = 0; r < R; ++r)
    if (!std::isfinite(dh[r]) || !std::isfinite(dT[r]))
      throw std::runtime_error(fmt::format("replica {}: no bed sample in the averaging window (duration too short?)", r));
  const long n = static_cast<long>(R);
  std::vector<Row> rows;
  for (const auto& [name, d] : {std::pair<std::string, const std::vector<double>*>{"d_bed_height", &dh}, {"d_bed_temperature", &dT}}) {
    const sweep::ReplicaStat st = sweep::replica_stat(*d);
    Row row{name, family, value, std::abs(st.mean), rhs / n, roots / n, steps / n, jac / n, reinit / n, events / n, etf / n, ncf / n,
            wall, cpu};
    row.difference = st.mean;
    row.ci95 = st.ci95;
    rows.push_back(row);
  }
  return rows;
}

struct Options {
  std::string out = ".";
  bool full = false;
  std::vector<std::string> cases = {"a", "b", "c", "d"};
  std::string single_family;  // --single FAMILY VALUE: one run per case, no reference, no CSV
  double single_value = 0;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) o.out = argv[++i];
    else if (a == "--full") o.full = true;
    else if (a == "--single" && i + 2 < argc) o.single_family = argv[++i], o.single_value = std::atof(argv[++i]);
    else if (a == "--cases" && i + 1 < argc) {
      o.cases.clear();
      for (char ch : std::string(argv[++i])) o.cases.push_back(std::string(1, ch));
    } else if (a == "--help" || a == "-h") {
      std::printf("usage: verify_speed_accuracy [--out DIR] [--full] [--cases abcd]\n"
                  "  --full       the whole sweep (label long): n = 10..1e4, rtol = 1e-3..1e-10, 8 phases\n"
                  "  --cases STR  a subset of the cases a, b, c, d\n"
                  "  --single FAMILY VALUE  one run of each case (no reference): its cost and counters\n");
      std::exit(0);
    } else {
      std::fprintf(stderr, "verify_speed_accuracy: unknown argument '%s' (try --help)\n", a.c_str());
      std::exit(2);
    }
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse(argc, argv);
  std::vector<Case> cases;
  for (const auto& k : opt.cases) {
    if (k == "a") cases.push_back(head_on());
    else if (k == "b") cases.push_back(oblique());
    else if (k == "c") cases.push_back(cradle());
    else if (k == "d") cases.push_back(bed(opt.full));
  }
  const int phases = opt.full ? 8 : 3;
  const std::vector<std::string> fixed_families = {"symplectic_euler", "velocity_verlet"};
  const std::vector<std::string> cvode_families = {"cvode_adams", "cvode_bdf", "cvode_adams_noevents", "cvode_bdf_noevents",
                                                   "arkode_erk"};

  if (!opt.single_family.empty()) {
    for (const Case& c : cases) {
      const Setting s{opt.single_family, opt.single_value};
      const Outcome o = run(c.scene(s, 0.5), s, c.duration, true);
      const IntegratorCounters& k = o.counters;
      std::printf("%s %s %g: rhs %ld roots %ld steps %ld jacobians %ld reinit %ld events %ld etf %ld ncf %ld rebuilds %ld wall %.3g s cpu %.3g s\n",
                  c.name.c_str(), s.family.c_str(), s.value, k.force_evaluations, o.root_evaluations, k.steps,
                  k.jacobian_evaluations, k.reinitialisations, k.root_events, k.error_test_failures, k.convergence_failures,
                  k.neighbor_rebuilds, o.wall, o.cpu);
      if (!o.events.empty()) std::printf("  switches: %s\n", o.events.c_str());
    }
    return 0;
  }
  std::vector<Row> rows;
  std::vector<std::string> failures;
  for (const Case& c : cases) {
    if (c.replicas > 0) {
      // Case d. CVODE at tight rtol is out of reach here (see README): the reference is the finest
      // fixed step on the same replicas, checked against the next coarser one.
      const double n_ref = opt.full ? 4000 : 500;
      const Setting sref{"velocity_verlet", n_ref}, scheck{"velocity_verlet", n_ref / 2};
      const BedRun ref = bed_runs(c, sref, false);
      std::printf("case %s: %d replicas, time means over [%g, %g] s\n", c.name.c_str(), c.replicas, c.average_from, c.duration);
      for (int r = 0; r < c.replicas; ++r)
        std::printf("  reference velocity_verlet n=%g replica %d: h = %.6g m, T = %.6g m^2/s^2 (%.2f s)\n", n_ref, r,
                    ref.replicas[r].height, ref.replicas[r].temperature, ref.replicas[r].wall);
      auto add = [&](const std::vector<Row>& rs) {
        for (const Row& r : rs) {
          rows.push_back(r);
          std::printf("  %-18s %-22s %-8.3g difference %-+10.3g ± %-9.3g%s rhs %-9ld roots %-8ld wall %.3g s cpu %.3g s\n",
                      r.c.c_str(), r.family.c_str(), r.value, r.difference, r.ci95,
                      std::abs(r.difference) <= r.ci95 ? " (covers 0)" : "           ", r.rhs, r.roots, r.wall, r.cpu);
          std::fflush(stdout);
        }
      };
      for (Row r : bed_rows(bed_runs(c, scheck, false), ref, "reference_check", n_ref / 2)) add({r});
      for (const auto& fam : fixed_families)
        for (double n : opt.full ? c.n_full : c.n_reduced) {
          try {
            add(bed_rows(bed_runs(c, {fam, n}, true), ref, fam, n));
          } catch (const std::exception& e) {
            std::printf("  %-22s %-8.3g failed: %s\n", fam.c_str(), n, e.what());
          }
        }
      for (const auto& fam : cvode_families)
        for (double r : fam.find("bdf") != std::string::npos ? (opt.full ? c.bdf_full : c.bdf_reduced)
                                                             : (opt.full ? c.rtol_full : c.rtol_reduced)) {
          try {
            add(bed_rows(bed_runs(c, {fam, r}, true), ref, fam, r));
          } catch (const std::exception& e) {
            std::printf("  %-22s %-8.3g failed: %s\n", fam.c_str(), r, e.what());
          }
        }
      continue;
    }
    Outcome ref;
    double reference_spread = NAN;
    if (c.needs_reference) {
      const double rt = 1e-11;
      const Setting sref{"cvode_adams", rt};
      ref = run(c.scene(sref, 0), sref, c.duration, false, false);
      const Setting sb{"cvode_bdf", rt};
      const Outcome check = run(c.scene(sb, 0), sb, c.duration, false, false);
      reference_spread = c.error(check, &ref);
      std::printf("%s: reference cvode_adams rtol=%g (%.2f s); BDF at the same rtol differs by %.3g\n", c.name.c_str(), rt, ref.wall,
                  c.error(check, &ref));
    }
    auto record = [&](const std::string& fam, double value, double err, const Outcome& o) {
      rows.push_back({c.name, fam, value, err, o.counters.force_evaluations, o.root_evaluations, o.counters.steps,
                      o.counters.jacobian_evaluations, o.counters.reinitialisations, o.counters.root_events,
                      o.counters.error_test_failures, o.counters.convergence_failures, o.wall, o.cpu});
      std::printf("  %-22s %-8.3g error %-10.3g rhs %-9ld roots %-8ld steps %-8ld wall %.3g s cpu %.3g s\n", fam.c_str(), value, err,
                  o.counters.force_evaluations, o.root_evaluations, o.counters.steps, o.wall, o.cpu);
      std::fflush(stdout);
    };
    if (c.needs_reference) rows.push_back({c.name, "reference_check", 0, reference_spread, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0});
    std::printf("case %s\n", c.name.c_str());
    for (const auto& fam : fixed_families)
      for (double n : opt.full ? c.n_full : c.n_reduced) {
        const Setting s{fam, n};
        double worst = -1;
        Outcome worst_o;
        const int np = c.phased ? phases : 1;
        try {
          for (int p = 0; p < np; ++p) {
            const double phi = (p + 0.5) / np;
            Outcome o = run(c.scene(s, phi), s, c.duration);
            const double err = c.error(o, c.needs_reference ? &ref : nullptr);
            if (!(err <= worst)) worst = err, worst_o = std::move(o);
          }
        } catch (const SceneError& e) {
          std::printf("  %-22s %-8.3g refused: %s\n", fam.c_str(), n, e.what());
          continue;
        } catch (const NumericalFault& e) {
          std::printf("  %-22s %-8.3g numerical fault: %s\n", fam.c_str(), n, e.what());
          continue;
        }
        record(fam, n, worst, worst_o);
      }
    for (const auto& fam : cvode_families)
      for (double r : fam.find("bdf") != std::string::npos ? (opt.full ? c.bdf_full : c.bdf_reduced)
                                                           : (opt.full ? c.rtol_full : c.rtol_reduced)) {
        const Setting s{fam, r};
        try {
          const Outcome o = run(c.scene(s, 0.5), s, c.duration);
          record(fam, r, c.error(o, c.needs_reference ? &ref : nullptr), o);
        } catch (const std::exception& e) {
          std::printf("  %-22s %-8.3g failed: %s\n", fam.c_str(), r, e.what());
        }
      }
  }

  const std::string path = opt.out + "/speed_accuracy.csv";
  std::ofstream csv = open_output(path);
  // setting: n (fixed steps) or rtol = atol (CVODE); error: each case's dimensionless measure (above).
  csv << "case [text],integrator [text],setting [1],error [1],rhs_evaluations [1],root_evaluations [1],cost_evaluations [1],"
         "steps [1],jacobians [1],reinitialisations [1],root_events [1],error_test_failures [1],convergence_failures [1],"
         "wall_seconds [s],cpu_seconds [s],difference [1],difference_ci95 [1]\n";
  for (const Row& r : rows)
    csv << fmt::format("{},{},{:.6g},{:.6e},{},{},{},{},{},{},{},{},{},{:.6e},{:.6e},{:.6e},{:.6e}\n", r.c, r.family, r.value, r.error, r.rhs, r.roots,
                       r.rhs + r.roots, r.steps, r.jac, r.reinit, r.events, r.etf, r.ncf, r.wall, r.cpu, r.difference, r.ci95);
  std::printf("wrote %s\n", path.c_str());

  // Cheapest run reaching a target error, per case and integrator family; for case d's observables
  // the target is the reference's own accuracy: the interval of the difference covers 0.
  const std::map<std::string, double> target = {{"a_head_on", 1e-6}, {"b_oblique", 1e-4}, {"c_cradle", 1e-4}};
  std::printf("\ncheapest run with error below the target (cost = RHS + root evaluations, per replica for d)\n");
  std::vector<std::string> names;
  for (const Row& r : rows)
    if (std::find(names.begin(), names.end(), r.c) == names.end()) names.push_back(r.c);
  for (const std::string& name : names) {
    const auto t = target.find(name);
    const bool statistical = t == target.end();
    if (statistical) std::printf("%s (95 %% interval of the difference covers 0)\n", name.c_str());
    else std::printf("%s (error < %g)\n", name.c_str(), t->second);
    std::map<std::string, const Row*> best;
    for (const Row& r : rows)
      if (r.c == name && r.family != "reference_check" &&
          (statistical ? std::abs(r.difference) <= r.ci95 : r.error < t->second)) {
        const Row*& b = best[r.family];
        if (!b || r.rhs + r.roots < b->rhs + b->roots) b = &r;
      }
    for (const auto& [fam, r] : best)
      std::printf("  %-22s setting %-8.3g error %-10.3g cost %-10ld wall %.3g s cpu %.3g s\n", fam.c_str(), r->value, r->error,
                  r->rhs + r->roots, r->wall, r->cpu);
  }

  // Sanity checks (the reduced sweep runs in `ctest -L verification`).
  for (const Case& c : cases) {
    if (c.name != "a_head_on") continue;
    auto err_of = [&](const std::string& fam, double v) {
      for (const Row& r : rows)
        if (r.c == c.name && r.family == fam && r.value == v) return r.error;
      return static_cast<double>(NAN);
    };
    for (const auto& fam : fixed_families)
      if (!(err_of(fam, 1000) < err_of(fam, 10))) failures.push_back(fam + ": the head-on error does not fall from n = 10 to 1000");
    for (const auto& fam : {"cvode_adams", "cvode_bdf", "arkode_erk"})
      if (!(err_of(fam, 1e-7) < err_of(fam, 1e-4)) || !(err_of(fam, 1e-7) < 1e-6))
        failures.push_back(std::string(fam) + ": the head-on error does not fall below 1e-6 at rtol = 1e-7");
  }
  // Case d: the reference must resolve the coarsest fixed step's error, or the bed's figures say
  // nothing: its difference from the check run plus the interval below that error.
  for (const std::string name : {"d_bed_height", "d_bed_temperature"}) {
    const Row *check = nullptr, *coarse = nullptr;
    for (const Row& r : rows)
      if (r.c == name && r.family == "reference_check") check = &r;
      else if (r.c == name && r.family == "velocity_verlet" && (!coarse || r.value < coarse->value)) coarse = &r;
    if (check && coarse && !(check->error + check->ci95 < coarse->error))
      failures.push_back(fmt::format("{}: the reference's spread {:.3g} does not resolve velocity Verlet n = {:g}'s error {:.3g}"
                                     " (raise the reference's n or the replicas)",
                                     name, check->error + check->ci95, coarse->value, coarse->error));
  }
  for (const auto& f : failures) std::printf("FAIL: %s\n", f.c_str());
  return failures.empty() ? 0 : 1;
}
