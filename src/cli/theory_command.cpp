// `sievedem theory ...`: the closed-form models of theory/ from the command line.
//
//   theory vibration --alpha A --vn2 V --gamma G [--sigma 0.01] [--g 9.81]   one row of Table 3.1
//   theory table-3.1 [--g 9.81]                                               all 12 rows
//   theory flux --T T --nu NU (--r R --delta D | --s2 S2 [--pitch P]) [...]   Richman-Wang (1-3-4)
//   theory tstar [--s2 S2 ...] [--sigma 0.01] [--pitch 0.01] [--g 9.81]       t*/t, Table 3.7
//   theory fit CURVE.csv --law whitby|kaye|standish [--x COLUMN] [--y COLUMN]  rate-law fit
//                                 (defaults: series.csv's "time [s]" and "mass_holdup_remaining [1]")
//
// Errors are thrown (std::invalid_argument, std::runtime_error); the caller prints them.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "theory/rate_laws.hpp"
#include "theory/richman_wang.hpp"
#include "theory/vibration.hpp"

namespace sievedem::cli {

void register_theory_command(CLI::App& app);

namespace {

namespace th = sievedem::theory;

constexpr double kThesisSigma = 0.01;  // m, sphere diameter of thesis chapter 3
constexpr double kThesisPitch = 0.01;  // m, sieve lattice pitch of thesis section 3.4
constexpr double kGravity = 9.81;      // m/s^2

// An option with a default, shown in --help (required options have none to show).
template <class T>
CLI::Option* add_default(CLI::App* cmd, const std::string& name, T& var, const std::string& desc) {
  return cmd->add_option(name, var, desc)->capture_default_str();
}

void print_table_header() {
  fmt::print("{:>6} {:>6} {:>6} {:>12} {:>12} {:>12} {:>10} {:>10} {:>10}\n", "alpha", "Vn^2",
             "Vt^2", "vampx[m/s]", "vampy[m/s]", "vampz[m/s]", "frqx[Hz]", "frqy[Hz]", "frqz[Hz]");
}

void print_table_row(double alpha, double vn2, double vt2, const th::BoundaryMotion& m) {
  fmt::print("{:>6g} {:>6g} {:>6g} {:>12.4f} {:>12.4f} {:>12.4f} {:>10.2f} {:>10.2f} {:>10.2f}\n",
             alpha, vn2, vt2, m.vamp[0], m.vamp[1], m.vamp[2], m.frequency[0], m.frequency[1],
             m.frequency[2]);
}

void add_vibration(CLI::App& theory) {
  struct Opts {
    double alpha = 0, vn2 = 0, gamma = 0, sigma = kThesisSigma, g = kGravity;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd =
      theory.add_subcommand("vibration",
                            "velocity amplitude and frequency per axis from (alpha, Vn^2, Gamma), "
                            "eqs (3-0-2)..(3-0-10)");
  cmd->add_option("--alpha", o->alpha, "velocity intensity V/sqrt(g sigma) [1]")->required();
  cmd->add_option("--vn2", o->vn2, "normal share Vn^2 in [0, 3] [1]")->required();
  cmd->add_option("--gamma", o->gamma, "acceleration of vibration a w^2/g [1]")->required();
  add_default(cmd, "--sigma", o->sigma, "sphere diameter [m]");
  add_default(cmd, "--g", o->g, "gravitational acceleration [m/s^2]");
  cmd->callback([o] {
    const auto m = th::boundary_motion(o->alpha, o->vn2, o->gamma, o->sigma, o->g);
    fmt::print("# sigma = {:g} m, Gamma = {:g}, g = {:g} m/s^2\n", o->sigma, o->gamma, o->g);
    print_table_header();
    print_table_row(o->alpha, o->vn2, 0.5 * (3.0 - o->vn2), m);
  });
}

void add_table_3_1(CLI::App& theory) {
  auto g = std::make_shared<double>(kGravity);
  auto* cmd = theory.add_subcommand(
      "table-3.1",
      "thesis Table 3.1: alpha in {0.25, 0.5, 1} x Vn^2 in {0..3}, sigma = 0.01 m, "
      "Gamma = 30");
  add_default(cmd, "--g", *g, "gravitational acceleration [m/s^2] (the thesis printed g = 9.8)");
  cmd->callback([g] {
    fmt::print("# Table 3.1: sigma = 0.01 m, Gamma = 30, g = {:g} m/s^2\n", *g);
    print_table_header();
    for (const auto& row : th::table_3_1(*g))
      print_table_row(row.alpha, row.vn2, row.vt2, row.motion);
  });
}

void add_flux(CLI::App& theory) {
  struct Opts {
    double temperature = 0, slip = 0, nu = 0, rho_p = 1200;
    double r = 0, delta = 0, s2 = 0, pitch = kThesisPitch;
    std::vector<double> vamp{0, 0, 0};
    double sigma = kThesisSigma, g = kGravity;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = theory.add_subcommand(
      "flux",
      "Richman-Wang mass flux through the vibrating floor (normal +y), eqs (1-3-3)..(1-3-5)");
  cmd->add_option("--T", o->temperature, "granular temperature T [m^2/s^2]")->required();
  add_default(cmd, "--slip", o->slip,
              "normal slip velocity v.N = (U - u).N [m/s], > 0 when spheres move towards "
              "the floor");
  cmd->add_option("--nu", o->nu, "solid fraction next to the floor [1]")->required();
  add_default(cmd, "--rho-p", o->rho_p, "particle material density [kg/m^3]");
  // No default shown: r and Delta, or S2, must be given (0 is unset).
  auto* r = cmd->add_option("--r", o->r, "r = sigma/d [1]")->default_str("");
  auto* delta = cmd->add_option("--delta", o->delta, "Delta = s/d [1]")->default_str("");
  auto* s2 = cmd->add_option("--s2", o->s2,
                             "aperture S2 [m]: d = sqrt(2) pitch - S2, s = S2 (thesis 3.4)")
                 ->default_str("");
  add_default(cmd, "--pitch", o->pitch, "sieve lattice pitch [m], with --s2");
  add_default(cmd, "--vamp", o->vamp, "floor velocity amplitudes x,y,z [m/s]: B = diag(vamp^2/2)")
      ->delimiter(',')
      ->expected(3);
  add_default(cmd, "--sigma", o->sigma, "sphere diameter [m]");
  add_default(cmd, "--g", o->g, "gravitational acceleration [m/s^2]");
  r->needs(delta);
  delta->needs(r);
  s2->excludes(r);
  s2->excludes(delta);
  cmd->callback([o, r, s2] {
    th::RichmanWangInput in;
    in.temperature = o->temperature;
    in.slip_velocity = {0.0, o->slip, 0.0};
    in.normal = {0.0, 1.0, 0.0};
    in.boundary_moment = th::sinusoidal_boundary_moment({o->vamp[0], o->vamp[1], o->vamp[2]});
    in.solid_fraction = o->nu;
    in.particle_density = o->rho_p;
    in.particle_diameter = o->sigma;
    in.gravity = o->g;
    if (s2->count() > 0) {
      const auto m = th::thesis_mesh_ratios(o->sigma, o->s2, o->pitch);
      in.r = m.r;
      in.delta = m.delta;
      fmt::print("{:<14} = {:.6g} m (sqrt(2) pitch - S2)\n", "d", m.d);
    } else if (r->count() > 0) {
      in.r = o->r;
      in.delta = o->delta;
    } else {
      throw std::invalid_argument("theory flux: give either --r and --delta, or --s2");
    }
    const auto f = th::richman_wang_flux(in);
    fmt::print("{:<14} = {:.6g} [1]\n", "r", in.r);
    fmt::print("{:<14} = {:.6g} [1]\n", "Delta", in.delta);
    fmt::print("{:<14} = {:.6g} m^2/s^2\n", "T N.b.N", f.normal_spread);
    fmt::print("{:<14} = {:.6g} [1]\n", "phi", f.phi);
    fmt::print("{:<14} = {:.6g} [1]\n", "open factor", f.open_factor);
    fmt::print("{:<14} = {:.6g} [1]\n", "F(phi)", f.erfc_term);
    fmt::print("{:<14} = {:.6g} kg/(m^2 s)\n", "Q", f.Q);
    fmt::print("{:<14} = {:.6g} [1]\n", "q", f.q);
    fmt::print("{:<14} = {:.6g} [1]\n", "q (phi = 0)", f.q_phi0);
  });
}

void add_tstar(CLI::App& theory) {
  struct Opts {
    std::vector<double> s2{0.0104, 0.0108, 0.0112};  // Table 3.7
    double sigma = kThesisSigma, pitch = kThesisPitch, g = kGravity;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = theory.add_subcommand(
      "tstar", "t*/t = [1 - (1+r)^2/(1+Delta)^2] sqrt(g/sigma), eqs (3-4-1), (3-4-2); Table 3.7");
  add_default(cmd, "--s2", o->s2, "aperture(s) S2 [m]; default Table 3.7's");
  add_default(cmd, "--sigma", o->sigma, "sphere diameter [m]");
  add_default(cmd, "--pitch", o->pitch, "sieve lattice pitch [m]: d = sqrt(2) pitch - S2");
  add_default(cmd, "--g", o->g, "gravitational acceleration [m/s^2]");
  cmd->callback([o] {
    fmt::print("# sigma = {:g} m, pitch = {:g} m, g = {:g} m/s^2, s = S2\n", o->sigma, o->pitch,
               o->g);
    fmt::print("{:>10} {:>10} {:>9} {:>9} {:>10} {:>10}\n", "S2[m]", "d[m]", "r[1]", "Delta[1]",
               "open[1]", "t*/t[1/s]");
    for (double s2 : o->s2) {
      const auto m = th::thesis_mesh_ratios(o->sigma, s2, o->pitch);
      fmt::print("{:>10.5g} {:>10.5g} {:>9.4f} {:>9.4f} {:>10.6f} {:>10.4f}\n", s2, m.d, m.r,
                 m.delta, th::open_factor(m.r, m.delta),
                 th::tstar_per_time(m.r, m.delta, o->sigma, o->g));
    }
  });
}

void add_fit(CLI::App& theory) {
  struct Opts {
    std::string path, law, x = "time [s]", y = "mass_holdup_remaining [1]";  // a run's series.csv
    int classes = 1;
  };
  auto o = std::make_shared<Opts>();
  auto* cmd = theory.add_subcommand(
      "fit", "fit a sieving-rate law (thesis 1.2.5) to a curve by nonlinear least squares");
  cmd->add_option("curve", o->path, "CSV file with a header line")->required();
  cmd->add_option("--law", o->law,
                  "whitby (a t^b), kaye (Wr + (W0-Wr) e^-Kt) or standish "
                  "(sum W_i e^-k_i t)")
      ->required()
      ->check(CLI::IsMember({"whitby", "kaye", "standish"}));
  add_default(cmd, "--x", o->x, "time column name");
  add_default(cmd, "--y", o->y, "value column name");
  add_default(cmd, "--classes", o->classes, "number of size classes (standish)");
  cmd->callback([o] {
    const auto law = th::parse_rate_law(o->law);
    if (law != th::RateLaw::standish && o->classes != 1)
      throw std::invalid_argument("theory fit: --classes applies to --law standish only");
    const auto curve = th::read_curve_csv(o->path, o->x, o->y);
    const auto fit = [&] {
      try {
        return th::fit_rate_law(curve, law, o->classes);
      } catch (const std::runtime_error& e) {  // name the file (bad input stays invalid_argument)
        throw std::runtime_error(fmt::format("theory fit {}: {}", o->path, e.what()));
      }
    }();
    fmt::print("# {} fit of {} ({} vs {}): [t] is the unit of '{}', [y] of '{}'\n",
               th::rate_law_name(law), o->path, o->y, o->x, o->x, o->y);
    fmt::print("{:<6} {:>14}    {:<12} {}\n", "param", "value", "std error", "unit");
    for (const auto& p : fit.parameters)
      fmt::print("{:<6} {:>14.6g} +- {:<12.4g} {}\n", p.name, p.value, p.std_error, p.unit);
    fmt::print("points = {}, dof = {}, RSS = {:.6g} [y]^2, residual std = {:.6g} [y]\n", fit.points,
               fit.dof, fit.rss, fit.residual_std);
    fmt::print("iterations = {}, converged on {}\n", fit.iterations, fit.convergence);
  });
}

}  // namespace

void register_theory_command(CLI::App& app) {
  auto* theory = app.add_subcommand("theory",
                                    "closed-form models: vibration parameters, "
                                    "Richman-Wang flux, t*, rate-law fits");
  theory->require_subcommand(1);
  add_vibration(*theory);
  add_table_3_1(*theory);
  add_flux(*theory);
  add_tstar(*theory);
  add_fit(*theory);
}

}  // namespace sievedem::cli
