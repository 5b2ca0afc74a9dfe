// Verification case sphere_wall: a sphere (d = 0.01 m, acrylic ρ = 1200 kg/m³, K1 = 1.55e5 N/m) on the
// plane wall y = 0 (normal +y, infinite mass), no gravity, and oblique sphere–sphere impacts, with
// Walton's normal law (thesis 2.2.1) and the Walton–Braun tangential law (thesis 2.2.2; ratk = K0/K1 =
// 2(1−ν)/(2−ν) ≈ 0.773, the library default). Scenes are built from TOML text with parse_scene and run
// in-process; writes sphere_wall_headon.csv, sphere_wall_oblique.csv and sphere_wall.csv (the energy
// sweep), prints the tables, exits 1 when a check fails (2 on a usage error).
//
// (1) Head-on, μ = 0. A wall is an infinite mass, so the relative motion is the two-sphere one with
//     m* = m: e = √(K1/K2), t_c = (π/2)(1+e)√(m/K1). Both schemes are one leapfrog map here (see
//     verification/two_sphere), and the worst error over start phases obeys the kink bound derived
//     there, |Δe| ≤ (ω1dt)²/(2e)·[(1 − e²)/4 + δ_n], ω1dt = π(1+e)/(2n), δ_n = π²(1+e)²/(96en), and
//     |Δt_c|/t_c = (ω1dt)²/(24e). Also checked: the wall gives the same e, to round-off, as two equal
//     spheres of mass 2m (m* = m) at the same n and phase.
// (2) Oblique, gross sliding. Normal speed v_n, tangential v_t (along +x), impact angle θ from the normal.
//     A solid sphere's contact point changes its slip speed by 3.5·J_t/m (1 from translation,
//     R²m/I = 2.5 from spin), so with J_t = μJ_n ≤ μ(1+e)m v_n the contact never sticks while
//     v_t > 3.5μ(1+e)v_n. Then T = μN throughout, J_t = μ(1+e)m v_n, Δv_t = μ(1+e)v_n and
//     ω = 2.5μ(1+e)v_n/R. Deviations, derived:
//       lag — Walton–Braun reaches μN only asymptotically while N grows: dT/dt = K0(1 − T/μN)^{1/3}v_slip
//         tracks d(μN)/dt = μK1α̇ when 1 − T/μN = q³, q = μα̇/(ratk·v_slip). Only the loading part lags
//         (once N falls the cap holds T = μN), that part carries the impulse m v_n of (1+e)m v_n, and
//         during it α̇ ≤ v_n and v_slip ≥ v_t − 3.5μv_n, so q ≤ q_max = μv_n/(ratk·(v_t − 3.5μv_n)) and
//         the relative impulse deficit is ≤ q_max³/(1+e). (The discrete law re-caps at a step when
//         q < (ΔN/N)^{1/3}, and a deficit raises the next stiffness, so it lags less: measured, not at all.)
//       discretisation — when T = μN at every evaluation, both kicks sum the same forces, so
//         Δv_t = μ(1 + e_num)v_n exactly and the ratio is off by (e_num − e)/(1 + e): the head-on
//         bound above divided by (1 + e).
//     Checked wherever v_t > 3.5μ(1+e)v_n: the lag (1 + e_num)/(1 + e) − ratio (the tangential law
//     alone) lies in [−1e-11, q_max³/(1+e) + 1e-11]; where q_max ≤ 0.1 (lag ≤ 1e-3, negligible) also
//     |ratio − 1| ≤ [q_max³ + kink bound]/(1 + e) + 1e-12. The spin ratio ωR/(2.5μ(1+e)v_n) must equal
//     the Δv_t ratio (the same force sums, kicked into v and ω) to 1e-9.
// (3) No impact may gain energy: kinetic plus rotational energy after ≤ before·(1 + 1e-12), over impact
//     angles 0°..89°, μ ∈ {0, 0.1, 0.25, 0.5, 0.75, 1}, n ∈ {50, 200}, both schemes, for sphere–wall
//     (without and with an initial 3-D spin) and sphere–sphere (equal spheres: one at rest; both moving
//     with initial spins), e ∈ {0.6, 0.9}. At e = 1 the normal kinks alone may return more than they
//     took: e_num² − 1 = (ω1dt)²·B with |B| ≤ ¼ for arbitrary phases (verification/two_sphere; an oblique
//     sphere–sphere contact does not keep the integer-n symmetry that makes it third order head-on),
//     so the long study (e ∈ {0.3, 0.6, 0.9, 1}) allows (π/n)²/4 at e = 1: discretisation, not friction.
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
#include "contact/material.hpp"
#include "run/simulation.hpp"
#include "../output_file.hpp"

using sievedem::verification::open_output;

namespace {

using namespace sievedem;

constexpr double kDensity = 1200.0;    // kg/m³
constexpr double kStiffness = 1.55e5;  // K1, N/m
constexpr double kDiameter = 0.01;     // m
constexpr double kSpeed = 1.0;         // impact speed (relative), m/s
constexpr int kWholeSteps = 2;         // free steps before the contact begins
constexpr double kEnergyAllowance = 1e-12;  // relative round-off allowance on E_after/E_before
constexpr double kBoundAllowance = 1.05;    // leading-order bounds: O(1/n) relative terms
constexpr double kLagAsserted = 0.1;        // q_max up to which the gross-sliding formula is checked
constexpr double kRatk = kDefaultTangentialStiffnessRatio;

enum class Config { wall, wall_spin, pair_rest, pair_moving_spin };
const char* name(Config c) {
  switch (c) {
    case Config::wall: return "wall";
    case Config::wall_spin: return "wall_spin";
    case Config::pair_rest: return "pair_rest";
    case Config::pair_moving_spin: return "pair_moving_spin";
  }
  return "?";
}
bool is_wall(Config c) { return c == Config::wall || c == Config::wall_spin; }

double sphere_mass(double d) { return kDensity * M_PI * d * d * d / 6.0; }
std::string num(double x) { return fmt::format("{:.17e}", x); }
std::string vec(const Vec3& v) { return "[" + num(v.x()) + ", " + num(v.y()) + ", " + num(v.z()) + "]"; }

// Contact time of the configuration's head-on collision: m* = m (wall) or m/2 (equal pair).
double contact_time(Config c, double e, double d = kDiameter) {
  const double m = sphere_mass(d);
  return walton_contact_time(kStiffness, kStiffness / (e * e), is_wall(c) ? m : 0.5 * m);
}

struct Impact {
  Config config = Config::wall;
  Scheme scheme = Scheme::velocity_verlet;
  double n = 50, e = 0.9, mu = 0, angle_deg = 0, phi = 0.5;
  double diameter = kDiameter;  // of the pair's spheres (the m* = m comparison uses 2^{1/3}·d)
};

struct Outcome {
  double E0 = 0, E1 = 0;     // J, translational + rotational, before and after
  double e_normal = 0;       // normal restitution (wall: −v_y after / v_y before; pair: along the line of centres)
  double dvt_ratio = NAN;    // wall: −Δv_x/(μ(1+e)v_n)
  double spin_ratio = NAN;   // wall: −ω_z R/(2.5μ(1+e)v_n)
  double t_force = NAN;      // s, head-on: refined force duration (free-flight lines; see two_sphere)
  long steps = 0;
};

std::string scene_text(const Impact& im, double dt) {
  const double th = im.angle_deg * M_PI / 180.0;
  const double vn = kSpeed * std::cos(th), vt = kSpeed * std::sin(th);
  const double R = 0.5 * im.diameter;
  std::string s = fmt::format(
      "[[material]]\nname = \"acrylic\"\ndensity = {}\nstiffness = {}\nrestitution = {}\nfriction = {}\n\n",
      num(kDensity), num(kStiffness), num(im.e), num(im.mu));
  const double lead = (kWholeSteps + im.phi) * dt;  // time to first contact
  if (is_wall(im.config)) {
    s += "[[wall]]\nkind = \"plane\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 1.0, 0.0]\n\n";
    const Vec3 w = im.config == Config::wall_spin ? Vec3(Vec3(0.5, 0.3, -0.8) * (kSpeed / R)) : Vec3(Vec3::Zero());
    s += fmt::format("[[particle]]\ndiameter = {}\nposition = {}\nvelocity = {}\nangular_velocity = {}\n\n",
                     num(im.diameter), vec(Vec3(0, R + vn * lead, 0)), vec(Vec3(vt, -vn, 0)), vec(w));
  } else {
    // Sphere 1 moves along +x relative to sphere 2 with impact parameter b = 2R sin θ along y; the
    // centre distance reaches 2R after `lead`.
    const double b = 2 * R * std::sin(th);
    const double x1 = -(std::sqrt(4 * R * R - b * b) + kSpeed * lead);
    Vec3 c = Vec3::Zero(), w1 = Vec3::Zero(), w2 = Vec3::Zero();
    if (im.config == Config::pair_moving_spin) {
      c = Vec3(0.2, -0.1, 0.3);  // m/s, common drift
      w1 = Vec3(0.4, -0.2, 0.6) * (kSpeed / R);
      w2 = Vec3(-0.5, 0.3, 0.1) * (kSpeed / R);
    }
    const Vec3 u(kSpeed, 0, 0);
    const Vec3 v1 = im.config == Config::pair_rest ? u : Vec3(c + 0.5 * u);
    const Vec3 v2 = im.config == Config::pair_rest ? Vec3::Zero() : Vec3(c - 0.5 * u);
    s += fmt::format("[[particle]]\ndiameter = {}\nposition = {}\nvelocity = {}\nangular_velocity = {}\n\n",
                     num(im.diameter), vec(Vec3(x1, b, 0)), vec(v1), vec(w1));
    s += fmt::format("[[particle]]\ndiameter = {}\nposition = [0.0, 0.0, 0.0]\nvelocity = {}\nangular_velocity = {}\n\n",
                     num(im.diameter), vec(v2), vec(w2));
  }
  s += fmt::format("[integrator]\nkind = \"fixed\"\nscheme = \"{}\"\ndt = {}\n\n[run]\nduration = 1.0\n",
                   to_string(im.scheme), num(dt));
  return s;
}

double total_energy(const Simulation& sim) {
  return kinetic_energy(sim.state(), sim.dynamics().particles()) +
         rotational_energy(sim.state(), sim.dynamics().particles());
}

// Gap along the contact normal and its rate (> 0 separating).
struct Gap {
  double gap, rate;
};
Gap gap_of(const Simulation& sim, bool wall) {
  const State& s = sim.state();
  const Particles& p = sim.dynamics().particles();
  if (wall) return {s.pos()(1, 0) - p.radius[0], s.vel()(1, 0)};
  const Vec3 d = s.pos().col(0) - s.pos().col(1);
  const Vec3 nrm = d.normalized();
  return {d.norm() - p.radius[0] - p.radius[1], (s.vel().col(0) - s.vel().col(1)).dot(nrm)};
}

class Watch : public Observer {
 public:
  explicit Watch(bool wall) : wall_(wall) {}
  int contacts = 0;
  bool touched = false;
  double alpha_max = 0;
  void on_step(const Simulation& sim, const EvaluationStats& st) override {
    contacts = st.contacts;
    touched |= st.contacts > 0;
    alpha_max = std::max(alpha_max, -gap_of(sim, wall_).gap);
  }

 private:
  bool wall_;
};

Outcome impact(const Impact& im) {
  const double tc = contact_time(im.config, im.e, im.diameter);
  const double dt = tc / im.n;
  const Scene scene = parse_scene(scene_text(im, dt), "sphere_wall");
  Simulation sim(scene);
  const bool wall = is_wall(im.config);
  const double th = im.angle_deg * M_PI / 180.0;
  const double vn = kSpeed * std::cos(th);
  Outcome o;
  o.E0 = total_energy(sim);
  const Gap g0 = gap_of(sim, wall);
  const Vec3 v0 = sim.state().vel().col(0);
  Watch watch(wall);
  watch.alpha_max = -g0.gap;
  // Force and force-free overlap last ≤ t_c + (1 − e²)/(e ω1) ≈ 2.5 t_c (e = 0.3); then go on until
  // the bodies are apart, out of contact and separating (free flight cannot bring them back).
  const double w1 = std::sqrt(kStiffness / (wall ? sphere_mass(im.diameter) : 0.5 * sphere_mass(im.diameter)));
  long target = static_cast<long>(std::ceil((-g0.gap / g0.rate + 1.1 * (tc + (1 - im.e * im.e) / (im.e * w1))) / dt)) + 2;
  for (int chunk = 0;; ++chunk) {
    sim.run_until(target * dt, 0.0, &watch);
    const Gap g = gap_of(sim, wall);
    if (watch.touched && watch.contacts == 0 && g.gap > 0 && g.rate > 0) break;
    if (chunk > 40)
      throw std::runtime_error(fmt::format("{} angle {} mu {}: no separation after {} steps", name(im.config),
                                           im.angle_deg, im.mu, target));
    target += static_cast<long>(std::ceil(0.25 * im.n));
  }
  o.steps = sim.integrator().counters().steps;
  o.E1 = total_energy(sim);
  const Vec3 v1 = sim.state().vel().col(0);
  if (wall) {
    o.e_normal = -v1.y() / v0.y();
    if (im.mu > 0 && vn > 0) {
      const double R = 0.5 * im.diameter;
      o.dvt_ratio = -(v1.x() - v0.x()) / (im.mu * (1 + im.e) * vn);
      const double w0z = scene.state.omega()(2, 0);
      o.spin_ratio = -(sim.state().omega()(2, 0) - w0z) * R / (2.5 * im.mu * (1 + im.e) * vn);
    }
    if (im.angle_deg == 0) {
      const Gap g = gap_of(sim, wall);
      const double alpha0 = watch.alpha_max * (1 - im.e * im.e);
      const double tf = o.steps * dt;
      o.t_force = tf - (g.gap + alpha0) / g.rate - (-g0.gap / g0.rate);
    }
  } else {
    const Gap g = gap_of(sim, wall);
    o.e_normal = g.rate / (-g0.rate);  // along the line of centres at the start and the end
    if (im.angle_deg == 0) {
      const double alpha0 = watch.alpha_max * (1 - im.e * im.e);
      o.t_force = o.steps * dt - (g.gap + alpha0) / g.rate - (-g0.gap / g0.rate);
    }
  }
  return o;
}

double kink_bound(double e, double n) {
  const double w1dt = M_PI * (1 + e) / (2 * n);
  return w1dt * w1dt / (2 * e) * ((1 - e * e) / 4 + M_PI * M_PI * (1 + e) * (1 + e) / (96 * e * n));
}

struct Options {
  std::string out = ".";
  bool long_study = false;
};

Options parse_args(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) o.out = argv[++i];
    else if (a == "--long") o.long_study = true;
    else if (a == "--help" || a == "-h") {
      std::printf("usage: verify_sphere_wall [--out DIR] [--long]\n"
                  "  --out DIR  write sphere_wall*.csv into DIR (default .)\n"
                  "  --long     energy sweep every 0.5 deg, e in {0.3,0.6,0.9,1}, n in {20,50,200,1000}\n");
      std::exit(0);
    } else {
      std::fprintf(stderr, "verify_sphere_wall: unknown argument '%s' (try --help)\n", a.c_str());
      std::exit(2);
    }
  }
  return o;
}

std::ofstream open_csv(const std::string& path) { return open_output(path); }

}  // namespace

int main(int argc, char** argv) {
  const Options opt = parse_args(argc, argv);
  const std::vector<Scheme> schemes = {Scheme::symplectic_euler, Scheme::velocity_verlet};
  std::vector<std::string> failures;

  // (1) Head-on.
  std::printf("(1) head-on sphere-wall, mu = 0, 10 start phases; m* = m\n");
  std::printf("  %-16s %4s %6s %12s %10s %10s %10s %10s %10s %10s\n", "scheme", "e", "n", "e_mean", "|de|worst",
              "bound", "|dtc|worst", "theory", "|e-e_pair|", "t_c [s]");
  auto headon = open_csv(opt.out + "/sphere_wall_headon.csv");
  headon << "scheme [text],e_nominal [1],n [1],dt [s],tc_exact [s],e_mean [1],e_err_worst [1],e_err_bound [1],"
            "tc_relerr_worst [1],tc_relerr_theory [1],e_diff_vs_pair_mstar_m [1],phases [1]\n";
  double headon_pair_diff = 0;
  for (Scheme sch : schemes)
    for (double e : {0.3, 0.6, 0.9, 1.0})
      for (double n : {20.0, 50.0, 200.0, 1000.0}) {
        double e_mean = 0, e_worst = 0, tc_worst = 0, pair_diff = 0;
        const double tc = contact_time(Config::wall, e);
        for (int k = 0; k < 10; ++k) {
          Impact im;
          im.config = Config::wall, im.scheme = sch, im.n = n, im.e = e, im.phi = 0.05 + 0.1 * k;
          const Outcome o = impact(im);
          e_mean += o.e_normal / 10;
          e_worst = std::max(e_worst, std::abs(o.e_normal - e));
          tc_worst = std::max(tc_worst, std::abs(o.t_force - tc) / tc);
          // Two equal spheres of mass 2m: m* = m, same t_c, same dt, same phase.
          Impact pair = im;
          pair.config = Config::pair_rest, pair.diameter = kDiameter * std::cbrt(2.0);
          pair_diff = std::max(pair_diff, std::abs(impact(pair).e_normal - o.e_normal));
        }
        headon_pair_diff = std::max(headon_pair_diff, pair_diff);
        const double w1dt = M_PI * (1 + e) / (2 * n);
        const double bound = e < 1 ? kink_bound(e, n) : std::pow(M_PI, 4) / (48 * n * n * n);
        const double tc_theory = w1dt * w1dt / (24 * e);
        headon << fmt::format("{},{},{},{:.9e},{:.9e},{:.12f},{:.6e},{:.6e},{:.6e},{:.6e},{:.3e},10\n", to_string(sch), e,
                              n, tc / n, tc, e_mean, e_worst, bound, tc_worst, tc_theory, pair_diff);
        std::printf("  %-16s %4.2g %6g %12.9f %10.3e %10.3e %10.3e %10.3e %10.2e %10.4e\n", to_string(sch), e, n, e_mean,
                    e_worst, bound, tc_worst, tc_theory, pair_diff, tc);
        if (n >= 50 && e_worst > kBoundAllowance * bound + 1e-11)
          failures.push_back(fmt::format("head-on {} e={} n={}: worst |de| {:.4g} > bound {:.4g}", to_string(sch), e, n,
                                         e_worst, kBoundAllowance * bound));
        if (n >= 50 && tc_worst > kBoundAllowance * tc_theory + 1e-9)
          failures.push_back(fmt::format("head-on {} e={} n={}: worst |dt_c|/t_c {:.4g} > {:.4g}", to_string(sch), e,
                                         n, tc_worst, kBoundAllowance * tc_theory));
      }
  if (headon_pair_diff > 1e-10)
    failures.push_back(fmt::format("wall vs pair with m* = m: e differs by {:.3g} (> 1e-10)", headon_pair_diff));
  std::printf("  wall vs two spheres of mass 2m (m* = m): worst |e difference| = %.2e\n\n", headon_pair_diff);

  // (3) Energy sweep, which also holds the oblique wall impacts of (2).
  std::vector<double> angles, mus = {0, 0.1, 0.25, 0.5, 0.75, 1.0}, ns = {50, 200}, es = {0.6, 0.9};
  const double step = opt.long_study ? 0.5 : 1.0;
  for (double a = 0; a <= 89.0 + 1e-9; a += step) angles.push_back(a);
  if (opt.long_study) ns = {20, 50, 200, 1000}, es = {0.3, 0.6, 0.9, 1.0};
  const std::vector<Config> configs = {Config::wall, Config::wall_spin, Config::pair_rest, Config::pair_moving_spin};

  auto sweep = open_csv(opt.out + "/sphere_wall.csv");
  sweep << "config [text],scheme [text],n [1],e_nominal [1],mu [1],angle [deg],phase [1],v_n [m/s],v_t [m/s],E_before [J],"
           "E_after [J],energy_ratio [1],e_normal [1],dvt_ratio [1],spin_ratio [1],gross_sliding [text],q_lag [1],steps [1]\n";
  auto oblique = open_csv(opt.out + "/sphere_wall_oblique.csv");
  oblique << "scheme [text],n [1],e_nominal [1],mu [1],angle [deg],v_n [m/s],v_t [m/s],v_slip_min [m/s],q_lag [1],"
             "dvt_ratio [1],spin_ratio [1],deviation [1],tolerance [1],lag [1],lag_tolerance [1],pass [text]\n";

  struct Worst {
    double ratio = -1;
    std::string where;
  } worst, worst_e1;
  long runs = 0, oblique_checked = 0, gross_count = 0;
  double lag_over_bound = 0;
  double oblique_worst_dev = 0, oblique_worst_over_tol = 0, spin_mismatch = 0, scheme_diff = 0, lag_worst = -1;
  struct Cell {
    double ratio = -1, angle = 0;
  };
  std::vector<std::vector<Cell>> by_config_mu(configs.size(), std::vector<Cell>(mus.size()));
  std::string oblique_worst_where;
  int phase_index = 0;
  for (std::size_t ci = 0; ci < configs.size(); ++ci)
    for (double e : es)
      for (double n : ns)
        for (std::size_t mi = 0; mi < mus.size(); ++mi)
          for (double a : angles) {
            const Config cfg = configs[ci];
            const double mu = mus[mi];
            // Start phases spread by the golden ratio, the same for both schemes.
            const double phi = std::fmod(0.05 + 0.6180339887498949 * (phase_index++), 1.0);
            double ratio_scheme[2] = {0, 0};
            for (int si = 0; si < 2; ++si) {
              Impact im;
              im.config = cfg, im.scheme = schemes[si], im.n = n, im.e = e, im.mu = mu, im.angle_deg = a, im.phi = phi;
              const Outcome o = impact(im);
              ++runs;
              const double th = a * M_PI / 180.0;
              const double vn = kSpeed * std::cos(th), vt = kSpeed * std::sin(th);
              const double ratio = o.E1 / o.E0;
              ratio_scheme[si] = ratio;
              const double slip_min = vt - 3.5 * mu * (1 + e) * vn;  // slip speed at the end of contact
              // Gross sliding is judged from v_t alone: only for the spin-free wall impact.
              const bool gross = cfg == Config::wall && mu > 0 && slip_min > 0;
              const double q = gross ? mu * vn / (kRatk * (vt - 3.5 * mu * vn)) : NAN;
              const std::string where = fmt::format("{} {} n={} e={} mu={} angle={} deg", name(cfg), to_string(schemes[si]),
                                                    n, e, mu, a);
              sweep << fmt::format("{},{},{},{},{},{},{:.4f},{:.9e},{:.9e},{:.12e},{:.12e},{:.15f},{:.12f},{:.12f},{:.12f},{},{:.4e},{}\n",
                                   name(cfg), to_string(schemes[si]), n, e, mu, a, phi, vn, vt, o.E0, o.E1, ratio,
                                   o.e_normal, o.dvt_ratio, o.spin_ratio,
                                   cfg != Config::wall ? "n/a" : (gross ? "yes" : "no"), q, o.steps);
              Worst& w = e < 1 ? worst : worst_e1;
              Cell& cell = by_config_mu[ci][mi];
              if (e < 1 && ratio > cell.ratio) cell.ratio = ratio, cell.angle = a;
              if (ratio > w.ratio) w.ratio = ratio, w.where = where;
              const double allowance = e < 1 ? kEnergyAllowance : kEnergyAllowance + 0.25 * std::pow(M_PI / n, 2);
              if (ratio > 1 + allowance)
                failures.push_back(fmt::format("{}: energy after/before = {:.15f} > 1 + {:.1e}", where, ratio, allowance));
              if (gross) {
                spin_mismatch = std::max(spin_mismatch, std::abs(o.spin_ratio - o.dvt_ratio));
                const double tol = (q * q * q + kink_bound(e, n)) / (1 + e) + 1e-12;
                const double dev = std::abs(o.dvt_ratio - 1);
                const double lag = (1 + o.e_normal) / (1 + e) - o.dvt_ratio;  // > 0: T below μN somewhere
                const double lag_tol = q * q * q / (1 + e) + 1e-11;
                const bool asserted = q <= kLagAsserted;
                const bool pass = lag >= -1e-11 && lag <= lag_tol && (!asserted || dev <= tol);
                lag_worst = std::max(lag_worst, lag);
                ++gross_count;
                if (lag > 1e-11) lag_over_bound = std::max(lag_over_bound, lag / (q * q * q / (1 + e)));
                if (asserted) {
                  ++oblique_checked;
                  if (dev / tol > oblique_worst_over_tol) oblique_worst_over_tol = dev / tol, oblique_worst_where = where;
                  oblique_worst_dev = std::max(oblique_worst_dev, dev);
                }
                oblique << fmt::format("{},{},{},{},{},{:.9e},{:.9e},{:.9e},{:.4e},{:.12f},{:.12f},{:.4e},{:.4e},{:.3e},{:.3e},{}\n",
                                       to_string(schemes[si]), n, e, mu, a, vn, vt, slip_min, q, o.dvt_ratio, o.spin_ratio,
                                       dev, tol, lag, lag_tol, pass ? (asserted ? "yes" : "lag only (q > 0.1)") : "NO");
                if (!pass)
                  failures.push_back(fmt::format("{}: dv_t/(mu(1+e)v_n) = {:.12f}: |dev| {:.3e} (tol {:.3e}), lag {:.3e} "
                                                 "(tol {:.3e}), q = {:.3g}", where, o.dvt_ratio, dev, tol, lag, lag_tol, q));
              }
            }
            scheme_diff = std::max(scheme_diff, std::abs(ratio_scheme[0] - ratio_scheme[1]));
          }
  if (spin_mismatch > 1e-9)
    failures.push_back(fmt::format("spin ratio differs from the dv_t ratio by {:.3g} (> 1e-9)", spin_mismatch));

  std::printf("(2) oblique sphere-wall impacts in gross sliding (v_t > 3.5 mu (1+e) v_n), ratk = %.4f\n", kRatk);
  std::printf("  %ld cases with lag parameter q_max <= %.2g checked against dv_t = mu(1+e)v_n and w = 2.5 mu(1+e)v_n/R\n",
              oblique_checked, kLagAsserted);
  std::printf("  largest |dv_t/(mu(1+e)v_n) - 1| = %.3e; largest deviation/tolerance = %.3f at %s\n", oblique_worst_dev,
              oblique_worst_over_tol, oblique_worst_where.c_str());
  std::printf("  largest |spin ratio - dv_t ratio| = %.2e\n", spin_mismatch);
  std::printf("  largest lag (1+e_num)/(1+e) - dv_t ratio over all %ld gross-sliding impacts (any q) = %.2e;\n"
              "  largest lag / (q_max^3/(1+e)) = %.3g\n", gross_count, lag_worst, lag_over_bound);
  std::printf("  (table: sphere_wall_oblique.csv)\n\n");
  std::printf("(3) energy sweep: %ld impacts (%zu angles x %zu mu x %zu n x %zu e x %zu configs x 2 schemes)\n", runs,
              angles.size(), mus.size(), ns.size(), es.size(), configs.size());
  std::printf("  largest E_after/E_before (e < 1) = %.15f at %s\n", worst.ratio, worst.where.c_str());
  if (worst_e1.ratio >= 0)
    std::printf("  largest E_after/E_before (e = 1) = %.15f at %s\n", worst_e1.ratio, worst_e1.where.c_str());
  std::printf("  largest |ratio(symplectic_euler) - ratio(velocity_verlet)| = %.2e\n", scheme_diff);
  std::printf("  (table: sphere_wall.csv)\n");

  std::printf("\n  largest E_after/E_before per config and mu (e < 1; all n and schemes) [at angle, deg]\n  %-17s", "config");
  for (double mu : mus) std::printf("   mu = %-4g         ", mu);
  std::printf("\n");
  for (std::size_t ci = 0; ci < configs.size(); ++ci) {
    std::printf("  %-17s", name(configs[ci]));
    for (const Cell& c : by_config_mu[ci]) std::printf("  %.9f [%4.1f]", c.ratio, c.angle);
    std::printf("\n");
  }
  std::printf("wrote %s/sphere_wall_headon.csv, sphere_wall_oblique.csv, sphere_wall.csv\n", opt.out.c_str());
  if (!failures.empty()) {
    std::printf("\nFAILED (%zu):\n", failures.size());
    for (std::size_t i = 0; i < failures.size() && i < 40; ++i) std::printf("  %s\n", failures[i].c_str());
    if (failures.size() > 40) std::printf("  ... and %zu more\n", failures.size() - 40);
    return 1;
  }
  std::printf("all checks passed\n");
  return 0;
}
