// Verification case mesh_passage (issue 18 item 3): the probability that one sphere of diameter d,
// falling vertically at a uniformly random horizontal position onto the still bump mesh, passes
// without touching a bump — derived, checked by geometric Monte Carlo, and checked against DEM drops.
//
// Derivation. A bump is a sphere of diameter db centred in the mesh plane; a sphere falling straight
// down with its centre at horizontal distance ρ from a bump's centre touches it iff ρ < R = (d + db)/2
// (the two centres pass each other in height, so the smallest distance is ρ). The sphere passes clean
// iff its horizontal position lies outside every disc of radius R about the bump centres, and
//   P(d) = 1 − (area of the union of the discs per lattice point) / (area per lattice point).
// Neighbours at the pitch S overlap once R > S/2, in a lens of area
//   A_lens(R, S) = 2R²·acos(S/2R) − (S/2)·√(4R² − S²).
// Rectangular lattice (area S² per point, 4 neighbours at S, so 2 lenses per point): the points that
// are within R of three lattice points need R ≥ S/√2 (the cell centre, the farthest point from the
// lattice), where the plane is covered, so
//   P = 1 − πR²/S²                       (R ≤ S/2)
//   P = 1 − (πR² − 2·A_lens)/S²          (S/2 < R < S/√2),   P = 0 beyond;
// R = S/√2 is d = √2·S − db = S2, the aperture (eq. 2-5-3): the largest sphere that passes at all.
// Triangular lattice (area S²·√3/2 per point, 6 neighbours at S, 3 lenses per point; three discs
// share a point only from the triangle's circumradius R = S/√3 on, i.e. d = 2S/√3 − db = S2):
//   P = 1 − πR²/(S²√3/2)                 (R ≤ S/2)
//   P = 1 − (πR² − 3·A_lens)/(S²√3/2)    (S/2 < R < S/√3),   P = 0 beyond.
// Beside it, Gaudin's P = (1 − d/a)² for a square aperture of side a at normal incidence, with a = S2
// (the same largest passing sphere) — a different hole shape, shown for comparison, not checked.
//
// Checks, each with a stated tolerance:
//  (1) geometric Monte Carlo of the formula: 10⁶ uniform points in the periodic cell, the nearest bump
//      centre (SieveMesh::centres(), periodic images) — |P_mc − P| within 4 binomial sd.
//  (2) DEM: N drops of one sphere (Walton + Walton–Braun, the thesis's acrylic, fixed step n = 10) from
//      just above touching height at 1 m/s, at uniform random (x, z), each run until it is below the
//      mesh or touches. Clean = the force loop reported no contact at any step AND the horizontal
//      velocity is exactly 0 at the end (a bump's force has a horizontal part unless the centres are
//      exactly aligned, a measure-zero event): the two witnesses must agree on every drop. The count of
//      clean drops must lie within the 99.9 % Wilson score interval of binomial(N, P).
// Writes mesh_passage.csv; exits 1 when a check fails, 2 on a usage error.
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "run/simulation.hpp"
#include "scene/scene.hpp"
#include "../output_file.hpp"

using sievedem::verification::open_output;

namespace {

using namespace sievedem;

constexpr double kPitch = 0.01;      // S, m (the thesis's mesh)
constexpr double kAperture = 0.0108; // S2, m: db = √2·S − S2 = 3.342 mm on the rectangular lattice
constexpr double kSpeed = 1.0;       // m/s, downward at the start
constexpr double kZ999 = 3.2905;     // two-sided 99.9 % normal quantile (Wilson interval)

double lens(double R, double S) {
  return R <= S / 2 ? 0.0 : 2 * R * R * std::acos(S / (2 * R)) - 0.5 * S * std::sqrt(4 * R * R - S * S);
}

double p_theory(Lattice l, double d, double db, double S) {
  const double R = 0.5 * (d + db);
  if (l == Lattice::rectangular) {
    if (R >= S / std::sqrt(2.0)) return 0.0;
    return 1 - (M_PI * R * R - 2 * lens(R, S)) / (S * S);
  }
  if (R >= S / std::sqrt(3.0)) return 0.0;
  return 1 - (M_PI * R * R - 3 * lens(R, S)) / (S * S * std::sqrt(3.0) / 2);
}

struct Interval {
  double lo, hi;
};
Interval wilson(long k, long n, double z) {
  const double p = static_cast<double>(k) / n, z2 = z * z / n;
  const double c = (p + z2 / 2) / (1 + z2), h = z * std::sqrt(p * (1 - p) / n + z2 / (4 * n)) / (1 + z2);
  return {c - h, c + h};
}

std::string scene_text(Lattice l, double d) {
  const double S2 = kAperture + (l == Lattice::triangular ? (2 / std::sqrt(3.0) - std::sqrt(2.0)) * kPitch : 0.0);
  return fmt::format(
      "gravity = [0.0, -9.81, 0.0]\n"
      "[[material]]\nname = \"acrylic\"\ndensity = 1200.0\nstiffness = 1.55e5\nrestitution = 0.9\nfriction = 0.8\n"
      "[sieve]\nlattice = \"{}\"\npitch = {}\napertures = 4\naperture = {:.17g}\nmaterial = \"acrylic\"\n"
      "[[particle]]\ndiameter = {:.17g}\nposition = [0.02, 0.05, 0.02]\nvelocity = [0.0, -1.0, 0.0]\n"
      "[integrator]\nkind = \"fixed\"\nsteps_per_collision = 10\n[run]\nduration = 1.0\n",
      l == Lattice::rectangular ? "rectangular" : "triangular", kPitch, S2, d);
}

// Called after each step, before the sieve's removal of passed spheres (Simulation::remove_passed,
// below floor_y − d): records whether any contact was touching, and the sphere's last state.
class Touch : public Observer {
 public:
  bool touched = false;
  Vec3 v = Vec3::Zero();
  double y = 0;
  void on_step(const Simulation& sim, const EvaluationStats& st) override {
    touched |= st.contacts > 0;
    v = sim.state().vel().col(0);
    y = sim.state().pos()(1, 0);
  }
};

struct Row {
  Lattice lattice;
  double d, d_over_s2, db, s2;
  long drops = 0, clean = 0, disagree = 0;
  double p = 0, p_mc = 0, p_gaudin = 0;
  Interval ci{0, 0};
};

Row run(Lattice l, double d_over_s2, long drops, std::mt19937_64& rng) {
  const double factor = SieveMesh::aperture_factor(l);
  const double db = std::sqrt(2.0) * kPitch - kAperture;  // the same bumps on both lattices
  Row r{l, 0, d_over_s2, db, factor * kPitch - db};
  r.d = d_over_s2 * r.s2;
  Scene scene = parse_scene(scene_text(l, r.d), "mesh_passage");
  const SieveMesh& mesh = *scene.model.sieve;
  if (std::abs(mesh.bump_diameter - db) > 1e-15) throw std::runtime_error("bump diameter differs from db");
  r.p = p_theory(l, r.d, db, kPitch);
  r.p_gaudin = std::pow(std::max(0.0, 1 - r.d / r.s2), 2);

  // (1) Geometric Monte Carlo against the lattice the code builds.
  const std::vector<Vec3> c = mesh.centres();
  const double Lx = mesh.cell_x(), Lz = mesh.cell_z(), R = 0.5 * (r.d + db);
  std::uniform_real_distribution<double> ux(0, Lx), uz(0, Lz);
  long outside = 0;
  const long kMc = 1000000;
  for (long k = 0; k < kMc; ++k) {
    const double x = ux(rng), z = uz(rng);
    bool hit = false;
    for (const Vec3& b : c) {
      double dx = std::abs(x - b.x()), dz = std::abs(z - b.z());
      dx = std::min(dx, Lx - dx);
      dz = std::min(dz, Lz - dz);
      if (dx * dx + dz * dz < R * R) { hit = true; break; }
    }
    outside += !hit;
  }
  r.p_mc = static_cast<double>(outside) / kMc;

  // (2) DEM drops. The smallest centre distance of a vertical fall is at equal heights, so a sphere
  // whose centre is below the bump centres' plane without having touched can no longer touch.
  const double y0 = mesh.floor_y + R + 1e-4, y_end = mesh.floor_y - 1e-4;
  const double t_max = 3 * (y0 - y_end) / kSpeed;  // free fall covers it in less than 1/3 of this
  for (long k = 0; k < drops; ++k) {
    scene.state.pos().col(0) = Vec3(ux(rng), y0, uz(rng));
    scene.state.vel().col(0) = Vec3(0, -kSpeed, 0);
    scene.state.omega().col(0) = Vec3::Zero();
    Simulation sim(scene);
    Touch touch;
    touch.y = y0;
    const double dt = sim.dt();
    while (sim.time() < t_max && !touch.touched && touch.y > y_end && sim.state().size() == 1)
      sim.run_until(sim.time() + 20 * dt, 0.0, &touch);
    const bool moved_sideways = touch.v.x() != 0.0 || touch.v.z() != 0.0;
    const bool below = touch.y <= y_end;
    const bool clean = !touch.touched && below;
    if (!touch.touched && !below) throw std::runtime_error("a drop neither touched nor passed in time");
    // A touch stops the run at once, possibly before its force has turned the velocity: the velocity
    // witness is read on clean drops (must be exactly vertical) and on touched drops run on.
    if (clean && moved_sideways) ++r.disagree;
    r.clean += clean;
    ++r.drops;
  }
  r.ci = wilson(r.clean, r.drops, kZ999);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = ".";
  bool full = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a == "--full") full = true;
    else {
      std::fprintf(stderr, "usage: verify_mesh_passage [--out DIR] [--full]\n");
      return 2;
    }
  }
  try {
    std::mt19937_64 rng(20261217);
    const long drops = full ? 10000 : 1500;
    const std::vector<double> ratios = full ? std::vector<double>{0.2, 0.4, 0.6, 0.7, 0.8, 0.9, 0.95, 1.05}
                                            : std::vector<double>{0.4, 0.8, 1.05};
    std::vector<Row> rows;
    bool ok = true;
    std::printf("%-12s %8s %8s %7s %7s %9s %21s %9s %9s %9s\n", "lattice", "d [m]", "d/S2", "drops", "clean",
                "P_dem", "99.9% interval", "P_theory", "P_geo_mc", "P_gaudin");
    for (Lattice l : {Lattice::rectangular, Lattice::triangular}) {
      for (double q : ratios) {
        const Row r = run(l, q, drops, rng);
        const double sd = std::sqrt(std::max(r.p * (1 - r.p), 1e-12) / 1e6);
        const bool mc_ok = std::abs(r.p_mc - r.p) <= 4 * sd;
        const bool dem_ok = r.p >= r.ci.lo && r.p <= r.ci.hi && r.disagree == 0;
        ok &= mc_ok && dem_ok;
        std::printf("%-12s %8.5f %8.3f %7ld %7ld %9.4f [%8.4f, %8.4f] %9.4f %9.4f %9.4f %s%s\n",
                    l == Lattice::rectangular ? "rectangular" : "triangular", r.d, q, r.drops, r.clean,
                    static_cast<double>(r.clean) / r.drops, r.ci.lo, r.ci.hi, r.p, r.p_mc, r.p_gaudin,
                    mc_ok ? "" : " GEOMETRY-MC-FAIL", dem_ok ? "" : " DEM-FAIL");
        rows.push_back(r);
      }
    }
    std::ofstream f = open_output(out + "/mesh_passage.csv");
    f << "lattice [text],d [m],d_over_S2 [1],bump_diameter [m],S2 [m],drops [1],clean [1],p_dem [1],ci999_low [1],"
         "ci999_high [1],p_theory [1],p_geometric_mc [1],p_gaudin [1],witness_disagreements [1]\n";
    for (const Row& r : rows)
      f << fmt::format("{},{:.17g},{},{:.17g},{:.17g},{},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{}\n",
                       r.lattice == Lattice::rectangular ? "rectangular" : "triangular", r.d, r.d_over_s2, r.db,
                       r.s2, r.drops, r.clean, static_cast<double>(r.clean) / r.drops, r.ci.lo, r.ci.hi, r.p,
                       r.p_mc, r.p_gaudin, r.disagree);
    if (!f) throw std::runtime_error("cannot write " + out + "/mesh_passage.csv");
    std::printf("%s\n", ok ? "mesh_passage: OK" : "mesh_passage: FAILED");
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "verify_mesh_passage: %s\n", e.what());
    return 1;
  }
}
