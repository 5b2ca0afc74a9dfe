// Verification case extremes: a grid of single impacts at the edges of the parameter space, each
// run by each integrator from its loosest accepted setting to a tight one. Every run must either
// (a) finish with a correct answer: e within the bound derived for its integrator and setting, the
//     tangential impulse within Coulomb's bound (and equal to it in gross sliding), no energy gained
//     beyond round-off (beyond the e bound where the law is elastic), and nothing inside anything;
// or (b) be refused when the scene is read (SceneError, exit 2) or stopped by the watchdog or the
//     integrator (NumericalFault, exit 1), with a message that says what to change.
// Anything else is a failure: a wrong answer that ran to the end ("wrong"), a run past its wall-time
// cap ("hang"), any other exception ("crash"). Writes extremes.csv; exit 1 on any failure.
//
// Grid (--full): K1 ∈ {1e3, 1e6, 1e9} N/m, e ∈ {0.05, 0.5, 1}, μ ∈ {0, 0.5, 2}, impact angle
// θ ∈ {0°, 45°, 80°} from the normal, configuration ∈ {equal pair (4 mm, 4 mm), pair of size ratio 10
// (4 mm, 40 mm), sphere on a plane wall (4 mm)}, glass (ρ = 2500 kg/m³), ratk = 0.773, impact speed
// v0 = 1 m/s (normal part v_n = v0 cos θ); integrators: velocity Verlet and symplectic Euler at
// n = t_c/dt ∈ {n_min, 50, 1000} (n_min: 1.02× the loosest the reader accepts, dt < 2/ω2), CVODE
// Adams and BDF at rtol = atol ∈ {1e-1 (refused when the scene is read: above kCvodeMaxRtol), 1e-2
// (the loosest accepted), 1e-4, 1e-6, 1e-8, 1e-10, 1e-12}, and ARKODE's explicit Runge–Kutta (erk)
// at the same and 1e-3, its loosest accepted (1e-2 is refused for it: above kErkMaxRtol).
// The default (CI) grid is a corner subset: K1 ∈ {1e3, 1e9}, e ∈ {0.05, 1}, μ ∈ {0, 2}, θ ∈ {0°, 80°},
// all three configurations, n ∈ {n_min, 1000}, rtol ∈ {1e-1, 1e-2, 1e-4, 1e-10} (erk: and 1e-3).
//
// Derived tolerances (u0 = v_n, the normal approach speed):
//  Normal restitution e_num = −u_n'/u_n, checked where the normal motion is one-dimensional: every
//  head-on impact and every wall impact (the wall's normal is fixed and the tangential force lies
//  in its plane, so the normal motion is exactly the head-on one, discrete or not). Oblique pairs:
//  the line of centres turns during the contact, no closed form; e is not checked there.
//   - fixed step (two_sphere/README.md): both schemes are one leapfrog map on each linear branch, the
//     error is second order from the three kinks of the law:
//       |Δe| ≤ 1.05·(ω1dt)²/(2e)·[(1 − e²)/4 + π²(1+e)²/(96en)] + 2·steps·2⁻⁵²,  ω1dt = π(1+e)/(2n)
//     (e = 1: π⁴/(48n³)), valid where the O(1/n) relative terms are small: asserted for n ≥ 50. At
//     n_min the expansion does not hold (ω2dt ≈ 2); there e is only required to be physical,
//     0 ≤ e_num ≤ 1 (+ round-off), with the energy and penetration checks below.
//   - CVODE: a step is accepted when its local error estimate is ≤ 1 in the weighted RMS norm over
//     the n_y components, so each velocity component errs by at most √n_y·(rtol·V_s + atol·V) per
//     step (cvode.hpp: V_s the scene speed, here v0; V ≤ V_s); on each frozen branch the contact is
//     a linear oscillator (an isometry in its energy norm) and the switches are located by the root
//     finder, so errors add without amplification over the N steps:
//       |Δe| ≤ B_e = 2·N·√n_y·(rtol + atol)·v0/u0.
//     erk: N = steps + switches, the state at each switch being ARKODE's interpolant at the root
//     (Hermite of degree 4 on 5th-order steps, an error of the order of a step's).
//     This is loose (it is ≥ 1, vacuous, at rtol ≥ 1e-2 for most runs): then only the physical
//     checks bite, and they are what a silent wrong answer (e = 3.32, e = −0.035) fails.
//  Tangential rebound (μ > 0, θ > 0; wall only, where J_n = (1 + e_num)·m·u0 exactly): the
//  tangential speed change Δv_t = v_t − v_t' satisfies Coulomb, |F_t| ≤ μN at every force
//  evaluation: −δ ≤ Δv_t ≤ μ(1 + e_num)u0 + δ; and if the contact point slips throughout
//  (v_t > 3.5μ(1+e)u0, gross sliding, sphere_wall/README.md) Δv_t = μ(1 + e_num)u0·(1 − lag) with
//  0 ≤ lag ≤ q³/(1+e) + δ/(μ(1+e)u0), q = μu0/(ratk(v_t − 3.5μu0)). The spin follows from the same
//  impulse: R·Δω = 2.5·Δv_t to δ. δ = 1e-9·v0 for the fixed step (round-off of O(n) kicks), B_e·u0
//  for CVODE.
//  Energy: E_end ≤ E_0·(1 + 1e-9) (round-off), and for e = 1, μ = 0 (nothing dissipates) ≤
//  E_0·(1 + 2B + B²) with B the e bound above (an elastic impact's error in e is its energy error).
//  Nothing inside: at the end the spheres are apart, the sphere is off the wall (runs continue past
//  the nominal end, up to 2000 free-flight overlap times, until the released overlap has closed).
//  Each run is a forked child with a wall-time cap (--cap; 20 s, 120 s with --full, where BDF at
//  rtol = 1e-12 on a soft oblique pair takes 2e5 steps, ~30 s on a busy core): a cap hit is a "hang".
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "integrate/cvode.hpp"
#include "integrate/fixed_step.hpp"
#include "scene/scene.hpp"
#include "core/errors.hpp"
#include "run/simulation.hpp"
#include "../output_file.hpp"

using sievedem::verification::open_output;

namespace {

using namespace sievedem;

constexpr double kRho = 2500.0, kRatk = 0.773, kV0 = 1.0, kD = 0.004;

struct Case {
  const char* config;  // pair1, pair10, wall
  double k1, e, mu, angle;
  const char* integrator;  // verlet, euler, adams, bdf, erk
  double knob;             // n (fixed) or rtol (CVODE)
  bool n_min = false;
};

struct Result {
  std::string status = "crash";  // pass refused stopped wrong hang crash
  double e_num = NAN, e_bound = NAN, dvt = NAN, dvt_bound = NAN, energy_ratio = NAN, energy_bound = NAN, end_gap = NAN;
  long steps = 0;
  double wall_s = 0;
  std::string why;  // what failed, or the refusal/fault message
};

double mass(double d) { return kRho * M_PI * d * d * d / 6.0; }

// Loosest n the reader accepts (1.02× its bound), n = t_c/dt with t_c of the configuration.
double n_min_of(const Case& c, double tc) {
  // The loosest step the scene reader accepts, 2 % inside it. Stability (stability_bound()): the
  // lightest sphere against its own kind, normal K2·2/m and (with friction) tangential K0·7/m, the
  // stiffest of which sets dt_max = 2/ω. Accuracy (scene/build.cpp): the predicted restitution
  // error of the sphere–sphere contact of the lightest sphere (m* = m/2, the shortest t_c) at most
  // kMaxRestitutionError, n ≥ walton_min_steps(e) steps of that contact.
  const double m = mass(kD);
  const double w2 = std::max(2 * c.k1 / (c.e * c.e) / m, c.mu > 0 ? 7 * kRatk * c.k1 / m : 0.0);
  const double n_stable = tc * std::sqrt(w2) / 2.0;
  const double tc_lightest = walton_contact_time(c.k1, c.k1 / (c.e * c.e), 0.5 * m);
  const double n_accurate = walton_min_steps(c.e, kMaxRestitutionError) * tc / tc_lightest;
  return 1.02 * std::max(n_stable, n_accurate);
}

std::string scene_text(const Case& c, double& duration, double& tc, double& alpha_s) {
  const bool wall = std::string(c.config) == "wall";
  const double d1 = kD, d2 = std::string(c.config) == "pair10" ? 10 * kD : kD;
  const double m1 = mass(d1), m2 = mass(d2);
  const double mstar = wall ? m1 : m1 * m2 / (m1 + m2);
  const double th = c.angle * M_PI / 180.0, un = kV0 * std::cos(th), ut = kV0 * std::sin(th);
  const double w1 = std::sqrt(c.k1 / mstar);
  tc = walton_contact_time(c.k1, c.k1 / (c.e * c.e), mstar);
  alpha_s = un / w1;
  const double gap = 0.5 * alpha_s, t_hit = gap / un;
  // Force-free tail of a released overlap: α0/(e·u0) ≤ α_s(1 − e²)/(e u0).
  duration = t_hit + 3 * tc + 2 * alpha_s * (1 - c.e * c.e) / (c.e * un);
  std::string s = fmt::format(
      "[[material]]\nname = \"glass\"\ndensity = {}\nstiffness = {:.17g}\nrestitution = {:.17g}\nfriction = {:.17g}\n", kRho, c.k1, c.e,
      c.mu);
  if (c.mu > 0) s += fmt::format("tangential_stiffness_ratio = {}\n", kRatk);
  s += "\n";
  auto particle = [](double d, double x, double y, double vx, double vy) {
    return fmt::format("[[particle]]\ndiameter = {:.17g}\nposition = [{:.17g}, {:.17g}, 0]\nvelocity = [{:.17g}, {:.17g}, 0]\n\n", d, x, y,
                       vx, vy);
  };
  if (wall) {
    // Wall y = 0, normal +y; tangential motion along x.
    s += particle(d1, -ut * t_hit, 0.5 * d1 + gap, ut, -un);
    s += "[[wall]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n\n";
  } else {
    // Line of centres x at the impact; centre of mass at rest; u = v1 − v2 = (u_n, u_t).
    const double M = m1 + m2, sep = 0.5 * (d1 + d2) + gap;
    const double v1x = m2 / M * un, v1y = m2 / M * ut, v2x = -m1 / M * un, v2y = -m1 / M * ut;
    s += particle(d1, -sep * m2 / M, -v1y * t_hit, v1x, v1y);
    s += particle(d2, sep * m1 / M, -v2y * t_hit, v2x, v2y);
  }
  const std::string ig = c.integrator;
  if (ig == "adams" || ig == "bdf" || ig == "erk")
    s += fmt::format("[integrator]\nkind = \"cvode\"\nmethod = \"{}\"\nrtol = {:.3g}\natol = {:.3g}\n", ig, c.knob, c.knob);
  else
    s += fmt::format("[integrator]\nkind = \"fixed\"\nscheme = \"{}\"\ndt = {:.17g}\n", ig == "verlet" ? "velocity_verlet" : "symplectic_euler",
                     tc / c.knob);
  s += fmt::format("\n[run]\nduration = {:.17g}\n", duration);
  return s;
}

double energy(const Simulation& sim) {
  const auto& p = sim.dynamics().particles();
  double e = 0;
  for (std::size_t i = 0; i < sim.state().size(); ++i)
    e += 0.5 * p.mass[i] * sim.state().vel().col(i).squaredNorm() + 0.5 / p.inv_inertia[i] * sim.state().omega().col(i).squaredNorm();
  return e;
}

// Gap at the end (m): centre distance minus the radii (pair), height minus the radius (wall).
double end_gap(const Simulation& sim, bool wall) {
  const auto& R = sim.dynamics().particles().radius;
  const auto x = sim.state().pos();
  if (wall) return x(1, 0) - R[0];
  return (x.col(1) - x.col(0)).norm() - R[0] - R[1];
}

Result run_case(const Case& c) {
  Result r;
  double duration, tc, alpha_s;
  const std::string text = scene_text(c, duration, tc, alpha_s);
  const bool wall = std::string(c.config) == "wall";
  const std::string ig = c.integrator;
  const bool cvode = ig == "adams" || ig == "bdf" || ig == "erk";
  std::unique_ptr<Simulation> sim;
  try {
    sim = std::make_unique<Simulation>(parse_scene(text, "extremes"));
  } catch (const SceneError& e) {
    r.status = "refused";
    r.why = e.what();
    return r;
  } catch (const std::invalid_argument& e) {
    r.status = "refused";
    r.why = e.what();
    return r;
  }
  const double e0 = energy(*sim);
  const double th = c.angle * M_PI / 180.0, un = kV0 * std::cos(th), ut = kV0 * std::sin(th);
  try {
    sim->run_until(duration, 0.0, nullptr);
    // Past the nominal end until the released overlap has closed (e_num may be below e).
    const double t_max = duration + 2000 * alpha_s / un;
    for (double t = duration; end_gap(*sim, wall) <= 0 && t < t_max;) {
      t = std::min(t_max, t + 50 * alpha_s / un);
      sim->run_until(t, 0.0, nullptr);
    }
  } catch (const NumericalFault& f) {
    r.status = "stopped";
    r.why = f.what();
    r.steps = sim->integrator().counters().steps;
    return r;
  } catch (const std::exception& e) {
    r.status = "crash";
    r.why = e.what();
    return r;
  }
  r.steps = sim->integrator().counters().steps;
  // Measured quantities.
  const auto v = sim->state().vel();
  const auto w = sim->state().omega();
  const double R1 = 0.5 * kD;
  double un_out, ut_out;
  if (wall) {
    un_out = v(1, 0);
    ut_out = v(0, 0);
  } else {
    un_out = -(v(0, 0) - v(0, 1));  // separating along x: −(u·x̂)
    ut_out = v(1, 0) - v(1, 1);
  }
  r.e_num = un_out / un;
  r.end_gap = end_gap(*sim, wall);
  r.energy_ratio = energy(*sim) / e0;
  // Bound on e.
  const bool e_checked = c.angle == 0 || wall;
  double B = NAN;
  if (cvode) {
    const int n_y = 9 * static_cast<int>(sim->state().size()) + (c.mu > 0 ? 3 * 8 : 0);
    const long n = r.steps + (ig == "erk" ? sim->integrator().counters().root_events : 0);
    B = 2.0 * n * std::sqrt(n_y) * (2 * c.knob) * kV0 / un;
  } else {
    // The second-order bound the scene reader's accuracy check uses (fixed_step.hpp), at every
    // accepted n, the reader's loosest included (n_min_of()).
    B = c.e * walton_restitution_error(c.e, c.knob) + 2.0 * r.steps * std::ldexp(1.0, -52);
  }
  r.e_bound = B;
  std::vector<std::string> bad;
  if (e_checked) {
    if (std::isnan(B)) {
      if (!(r.e_num >= -1e-9 && r.e_num <= 1 + 1e-9)) bad.push_back(fmt::format("e = {:.6g} outside [0, 1]", r.e_num));
    } else if (!(std::abs(r.e_num - c.e) <= B)) {
      bad.push_back(fmt::format("|e − {}| = {:.3g} > bound {:.3g}", c.e, std::abs(r.e_num - c.e), B));
    }
  }
  // Tangential rebound (wall).
  if (wall && c.mu > 0 && c.angle > 0) {
    const double delta = cvode ? (std::isnan(B) ? 0 : B * un) : 1e-9 * kV0;
    const double dvt = ut - ut_out;
    const double cap = c.mu * (1 + r.e_num) * un;
    r.dvt = dvt;
    r.dvt_bound = cap;
    if (!(dvt >= -delta && dvt <= cap + delta)) bad.push_back(fmt::format("Δv_t = {:.6g} outside Coulomb's [0, {:.6g}]", dvt, cap));
    if (ut > 3.5 * c.mu * (1 + c.e) * un) {
      const double q = c.mu * un / (kRatk * (ut - 3.5 * c.mu * un));
      const double lag = 1 - dvt / cap;
      if (!(lag >= -delta / cap && lag <= q * q * q / (1 + c.e) + delta / cap))
        bad.push_back(fmt::format("gross sliding: Δv_t/μ(1+e)u = {:.9g}, lag bound {:.3g}", dvt / cap, q * q * q / (1 + c.e)));
    }
    const double spin = -w(2, 0) * R1;  // ω_z < 0 for a sphere moving +x over a wall below it
    if (!(std::abs(spin - 2.5 * dvt) <= 2.5 * delta + 1e-9 * kV0))
      bad.push_back(fmt::format("R·Δω = {:.9g} ≠ 2.5·Δv_t = {:.9g}", spin, 2.5 * dvt));
  }
  // Energy. Elastic normal law (e = 1): the error in e is the energy error, E'/E ≤ (1 + B)² for the
  // normal share; for an oblique pair under a fixed step the head-on cancellation (equal start and
  // end phases) does not hold and the kink bound is |e_num² − 1| ≤ (ω1dt)²/4 (two_sphere: B's
  // phase terms are at most 1/4 each and cancel to within 1/4).
  double eb = 1e-9;
  if (c.e == 1) {
    if (!cvode && !e_checked) {
      const double wdt = M_PI * (1 + c.e) / (2 * c.knob);
      eb = 1.05 * wdt * wdt / 4 + 2.0 * r.steps * std::ldexp(1.0, -52) + 1e-9;
    } else if (!std::isnan(B)) {
      eb = 2 * B + B * B + 1e-9;
    }
  }
  r.energy_bound = eb;
  if (!(r.energy_ratio <= 1 + eb)) bad.push_back(fmt::format("energy gained: E_end/E_0 = {:.9g} (allowed 1 + {:.3g})", r.energy_ratio, eb));
  if (!(r.end_gap > 0)) bad.push_back(fmt::format("inside at the end: gap {:.3g} m", r.end_gap));
  if (bad.empty()) {
    r.status = "pass";
  } else {
    r.status = "wrong";
    for (const auto& b : bad) r.why += (r.why.empty() ? "" : "; ") + b;
  }
  return r;
}

// ---- a forked child per run, with a wall-time cap ----
std::string escape(std::string s) {
  for (char& ch : s)
    if (ch == '\n' || ch == '\t' || ch == '"') ch = ' ';
  return s;
}

Result run_capped(const Case& c, int cap_s) {
  int fd[2];
  if (pipe(fd) != 0) throw std::runtime_error("pipe");
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    alarm(cap_s);
    Result r;
    try {
      r = run_case(c);
    } catch (const std::exception& e) {
      r.status = "crash";
      r.why = e.what();
    }
    const std::string line = fmt::format("{}\t{:.17g}\t{:.17g}\t{:.17g}\t{:.17g}\t{:.17g}\t{:.17g}\t{:.17g}\t{}\t{}\n", r.status, r.e_num,
                                         r.e_bound, r.dvt, r.dvt_bound, r.energy_ratio, r.energy_bound, r.end_gap, r.steps, escape(r.why));
    for (std::size_t off = 0; off < line.size();) {
      const ssize_t k = write(fd[1], line.data() + off, line.size() - off);
      if (k <= 0) break;
      off += k;
    }
    close(fd[1]);
    _exit(0);
  }
  close(fd[1]);
  std::string out;
  char buf[4096];
  for (ssize_t k; (k = read(fd[0], buf, sizeof buf)) > 0;) out.append(buf, k);
  close(fd[0]);
  int st = 0;
  waitpid(pid, &st, 0);
  Result r;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (WIFSIGNALED(st) && WTERMSIG(st) == SIGALRM) {
    r.status = "hang";
    r.why = fmt::format("wall-time cap of {} s hit", cap_s);
    return r;
  }
  if (out.empty()) {
    r.status = "crash";
    r.why = WIFSIGNALED(st) ? fmt::format("killed by signal {}", WTERMSIG(st)) : "no result";
    return r;
  }
  std::istringstream in(out);
  std::string f[10];
  for (int k = 0; k < 9; ++k) std::getline(in, f[k], '\t');
  std::getline(in, f[9], '\n');
  r.status = f[0];
  auto num = [](const std::string& s) { return s == "nan" ? NAN : std::strtod(s.c_str(), nullptr); };
  r.e_num = num(f[1]);
  r.e_bound = num(f[2]);
  r.dvt = num(f[3]);
  r.dvt_bound = num(f[4]);
  r.energy_ratio = num(f[5]);
  r.energy_bound = num(f[6]);
  r.end_gap = num(f[7]);
  r.steps = std::strtol(f[8].c_str(), nullptr, 10);
  r.why = f[9];
  return r;
}

// A refusal or a stop must say what to change: the scene error names the key and what it expects;
// a fault must carry a remedy.
bool says_what_to_change(const Result& r) {
  if (r.status == "refused") return r.why.find("expected") != std::string::npos || r.why.find(":") != std::string::npos;
  if (r.status == "stopped")
    return r.why.find("rtol") != std::string::npos || r.why.find("time step") != std::string::npos ||
           r.why.find("fixed") != std::string::npos || r.why.find("dt") != std::string::npos || r.why.find("stiff") != std::string::npos;
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = ".";
  bool full = false;
  int cap_s = 0;  // s per run; default 20 (reduced) or 120 (full: BDF at rtol 1e-12 on soft oblique pairs takes ~30 s)
  std::string only;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a == "--full") full = true;
    else if (a == "--cap" && i + 1 < argc) cap_s = std::atoi(argv[++i]);
    else if (a == "--only" && i + 1 < argc) only = argv[++i];  // one run: config,K1,e,mu,angle,integrator,knob (0 = n_min)
    else {
      std::fprintf(stderr, "usage: verify_extremes [--out DIR] [--full] [--cap SECONDS] [--only config,K1,e,mu,angle,integrator,knob]\n");
      return 2;
    }
  }
  if (cap_s <= 0) cap_s = full ? 120 : 20;
  const std::vector<double> K1 = full ? std::vector<double>{1e3, 1e6, 1e9} : std::vector<double>{1e3, 1e9};
  const std::vector<double> E = full ? std::vector<double>{0.05, 0.5, 1.0} : std::vector<double>{0.05, 1.0};
  const std::vector<double> MU = full ? std::vector<double>{0, 0.5, 2} : std::vector<double>{0, 2};
  const std::vector<double> ANG = full ? std::vector<double>{0, 45, 80} : std::vector<double>{0, 80};
  const std::vector<double> NS = full ? std::vector<double>{0, 50, 1000} : std::vector<double>{0, 1000};  // 0: n_min
  const std::vector<double> RT = full ? std::vector<double>{1e-1, 1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12}
                                      : std::vector<double>{1e-1, 1e-2, 1e-4, 1e-10};
  std::vector<double> RT_erk = RT;
  RT_erk.insert(RT_erk.begin() + 2, 1e-3);  // erk's loosest accepted rtol (kErkMaxRtol)
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  std::ofstream csv = open_output(out + "/extremes.csv");
  if (ec || !csv) {
    std::fprintf(stderr, "verify_extremes: cannot write %s/extremes.csv\n", out.c_str());
    return 1;
  }
  // knob: the integrator's setting, steps per collision n (verlet, euler) or rtol = atol (adams, bdf, erk).
  csv << "config [text],k1 [N/m],e [1],mu [1],angle [deg],integrator [text],knob [1],status [text],e_num [1],e_bound [1],"
         "dvt [m/s],dvt_bound [m/s],energy_ratio [1],energy_bound [1],end_gap [m],steps [1],wall_s [s],message [text]\n";
  int counts[6] = {0, 0, 0, 0, 0, 0};
  const char* names[6] = {"pass", "refused", "stopped", "wrong", "hang", "crash"};
  int unhelpful = 0;
  double worst_wall = 0;
  for (const char* config : {"pair1", "pair10", "wall"})
    for (double k1 : K1)
      for (double e : E)
        for (double mu : MU)
          for (double ang : ANG)
            for (const char* ig : {"verlet", "euler", "adams", "bdf", "erk"}) {
              const bool cv = std::string(ig) == "adams" || std::string(ig) == "bdf" || std::string(ig) == "erk";
              for (double knob : std::string(ig) == "erk" ? RT_erk : cv ? RT : NS) {
                Case c{config, k1, e, mu, ang, ig, knob};
                if (!only.empty() && only != fmt::format("{},{:g},{:g},{:g},{:g},{},{:g}", config, k1, e, mu, ang, ig, knob)) continue;
                if (!cv && knob == 0) {
                  const bool wall = std::string(config) == "wall";
                  const double m1 = mass(kD), m2 = std::string(config) == "pair10" ? mass(10 * kD) : mass(kD);
                  const double mstar = wall ? m1 : m1 * m2 / (m1 + m2);
                  const double tc = walton_contact_time(k1, k1 / (e * e), mstar);
                  c.knob = n_min_of(c, tc);
                  c.n_min = true;
                }
                const Result r = run_capped(c, cap_s);
                worst_wall = std::max(worst_wall, r.wall_s);
                int k = 0;
                while (k < 5 && r.status != names[k]) ++k;
                ++counts[k];
                const bool helpful = says_what_to_change(r);
                if (!helpful) ++unhelpful;
                if (k >= 3 || !helpful)
                  std::printf("%-7s %s K1=%g e=%g mu=%g %g° %s %g: %s\n", r.status.c_str(), config, k1, e, mu, ang, ig, c.knob,
                              r.why.substr(0, 300).c_str());
                csv << fmt::format("{},{:g},{:g},{:g},{:g},{},{:.6g},{},{:.9g},{:.3g},{:.9g},{:.9g},{:.12g},{:.3g},{:.3g},{},{:.3f},\"{}\"\n", config,
                                   k1, e, mu, ang, ig, c.knob, r.status, r.e_num, r.e_bound, r.dvt, r.dvt_bound, r.energy_ratio,
                                   r.energy_bound, r.end_gap, r.steps, r.wall_s, escape(r.why.substr(0, 400)));
              }
            }
  int total = 0;
  for (int c : counts) total += c;
  std::printf("extremes (%s grid): %d runs: ", full ? "full" : "reduced", total);
  for (int k = 0; k < 6; ++k) std::printf("%s %d%s", names[k], counts[k], k < 5 ? ", " : "");
  std::printf("; refusals/stops without a remedy: %d; slowest run %.2f s\n", unhelpful, worst_wall);
  const bool ok = counts[3] == 0 && counts[4] == 0 && counts[5] == 0 && unhelpful == 0;
  csv.close();
  if (!csv) {
    std::fprintf(stderr, "verify_extremes: writing %s/extremes.csv failed\n", out.c_str());
    return 1;
  }
  return ok ? 0 : 1;
}
