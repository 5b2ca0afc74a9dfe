#include "scene/read_settings.hpp"

#include <fmt/format.h>

#include <cmath>

#include <string>

#include "integrate/cvode.hpp"
#include "scene/keys.hpp"

namespace sievedem::reading {

void read_gravity(Table& top, Model& m) {
  if (top.has("gravity")) m.gravity = top.vec3("gravity", between(-1e3, 1e3, "m/s^2"));
}

void read_integrator(Table& top, Scene& sc) {
  if (top.has("integrator")) {
    Table t = top.table("integrator");
    IntegratorSettings& ig = sc.integrator;
    ig.kind = t.choice<IntegratorKind>("kind", {{"fixed", IntegratorKind::fixed}, {"cvode", IntegratorKind::cvode}},
                                       IntegratorKind::fixed);
    t.refuse_unknown(ig.kind == IntegratorKind::fixed ? keys::integrator_fixed : keys::integrator_cvode);
    if (ig.kind == IntegratorKind::fixed) {
      ig.scheme = t.choice<Scheme>("scheme", {{"symplectic_euler", Scheme::symplectic_euler},
                                              {"velocity_verlet", Scheme::velocity_verlet}},
                                   Scheme::velocity_verlet);
      if (t.has("dt") && t.has("steps_per_collision"))
        t.fail("dt", "given together with steps_per_collision", "dt or steps_per_collision, not both");
      if (t.has("dt")) ig.dt = t.number("dt", between(0, 1, "s", true));
      else ig.steps_per_collision = t.number("steps_per_collision", between(1, 1e8, "1"), 50.0);
      t.finish(keys::integrator_fixed);
    } else {
      ig.method = t.choice<CvodeMethod>("method", {{"adams", CvodeMethod::adams}, {"bdf", CvodeMethod::bdf}, {"erk", CvodeMethod::erk}},
                                        CvodeMethod::adams);
      // What CVODE can deliver: it stops with CV_TOO_MUCH_ACC where u·‖y‖_WRMS > 1 (cvode.c, u =
      // DBL_EPSILON; ‖y‖ ≤ 1/rtol for the relative part), and its local error test sees the round-off
      // of the Nordsieck differences, several u·|y|: DASSL's accuracy test (100·u·‖y‖ ≤ 1) keeps
      // the factor 100 for that. So rtol ≥ 100·u. atol scales the absolute part to the natural
      // scales of each component, whose own round-off is u·scale: the same floor. ARKODE (erk) has
      // the same too-much-accuracy test (arkEvolve: u·‖y_n‖_WRMS > 1) and its error estimate, the
      // difference of the pair's two solutions, carries a few u·|y| of round-off: the same bounds.
      ig.rtol = t.number("rtol", between(kCvodeMinTolerance, kCvodeMaxRtol, "1; below 100*DBL_EPSILON CVODE cannot deliver it (CV_TOO_MUCH_ACC); above 1e-2 the error test admits a velocity error of a large part of the impact speed per step and resolves no contact"), 1e-6);
      // ERK: a tighter loosest rtol (cvode.hpp, kErkMaxRtol: its long steps gained energy at 7e-3).
      if (ig.method == CvodeMethod::erk && ig.rtol > kErkMaxRtol)
        t.fail("rtol", fmt::format("{:g} with method = \"erk\"", ig.rtol),
               fmt::format("rtol <= {:g} with method = \"erk\" (its long steps leave a contact unresolved and gained energy at "
                           "7e-3), or method = \"adams\"",
                           kErkMaxRtol));
      ig.atol = t.number("atol", between(kCvodeMinTolerance, 1, "dimensionless: a fraction of the natural scales L = 1e-3 d_min, V = L sqrt(K1/m*), V/R, K1 L; below 100*DBL_EPSILON CVODE cannot deliver it"), 1e-9);
      ig.max_step = t.number("max_step", nonnegative("s"), 0.0);
      ig.events = t.boolean("events", true);
      t.finish(keys::integrator_cvode);
    }
  } else {
    sc.integrator.steps_per_collision = 50.0;
  }
}

void read_neighbor(Table& top, Scene& sc) {
  if (top.has("neighbor")) {
    Table t = top.table("neighbor");
    t.refuse_unknown(keys::neighbor);
    sc.neighbor.skin = t.number("skin", between(0, 100, "m", true), 0.0);
    sc.neighbor.rule = t.choice<NeighborRule>("rule", {{"safe", NeighborRule::safe}, {"thesis", NeighborRule::thesis}},
                                              NeighborRule::safe);
    sc.neighbor.brute_force = t.choice<bool>("search", {{"cells", false}, {"all_pairs", true}}, false);
    // Steps between spatial sorts; left out: 1000 on a fixed step's bed of ≥ 2000 spheres.
    if (t.has("sort_every")) {
      sc.neighbor.sort_every = static_cast<int>(t.integer("sort_every", 0, 1000000000));
      if (sc.neighbor.sort_every > 0 && sc.integrator.kind != IntegratorKind::fixed)
        t.fail("sort_every", fmt::format("{} with integrator.kind = \"cvode\"", sc.neighbor.sort_every),
               "0 or leave it out: CVODE and ARKODE keep their history in the particle arrays' order, which a sort changes");
    }
    t.finish(keys::neighbor);
  }
}

void read_run(Table& top, Scene& sc) {
  {
    std::string procedure = sc.pour ? "pour_and_shake" : "run";
    if (top.has("run")) {
      Table t = top.table("run");
      t.refuse_unknown(keys::run);
      sc.duration = t.number("duration", between(0, 1e7, "s"), 0.0);
      procedure = t.string("procedure", "\"run\" | \"pour\" | \"shake\" | \"pour_and_shake\"", procedure);
      if (procedure != "run" && procedure != "pour" && procedure != "shake" && procedure != "pour_and_shake")
        t.fail("procedure", "\"" + procedure + "\"", "\"run\" | \"pour\" | \"shake\" | \"pour_and_shake\"");
      sc.packing = t.string("packing", "a packing CSV path, relative to the scene file", "");
      t.finish(keys::run);
      if ((procedure == "pour" || procedure == "pour_and_shake") && !sc.pour)
        t.fail("procedure", "\"" + procedure + "\" without a [pour] table", "a [pour] table for pouring");
      if (procedure != "pour" && sc.duration <= 0)
        t.fail("duration", "0", "duration > 0 (s) for procedure \"" + procedure + "\"");
    } else if (!sc.pour) {
      top.fail_missing("run", "a [run] table with duration (s)");
    }
    sc.shake = procedure != "pour";
    if (procedure == "shake" || procedure == "run") sc.pour.reset();
  }
}

void read_output(Table& top, Scene& sc) {
  if (top.has("output")) {
    Table t = top.table("output");
    t.refuse_unknown(keys::output);
    OutputSettings& o = sc.output;
    o.interval = t.number("interval", nonnegative("s"), 0.0);
    o.checkpoint_interval = t.number("checkpoint_interval", nonnegative("s"), 0.0);
    o.snapshot_interval = t.number("snapshot_interval", nonnegative("s"), 0.0);
    o.zones = static_cast<int>(t.integer("zones", 0, 10000, 0));
    o.zone_height = t.number("zone_height", nonnegative("m"), 0.0);
    o.samples_per_interval = static_cast<int>(t.integer("samples_per_interval", 1, 1000000, 50));
    o.progress = t.string("progress", "\"auto\" | \"bar\" | \"lines\" | \"none\"", "auto");
    if (o.progress != "auto" && o.progress != "bar" && o.progress != "lines" && o.progress != "none")
      t.fail("progress", "\"" + o.progress + "\"", "\"auto\" | \"bar\" | \"lines\" | \"none\"");
    // LAMMPS-style text dump of each snapshot (io/lammps_dump.hpp): none, one file, or one per snapshot.
    o.dump = t.string("dump", "\"none\" | \"single\" | \"per_snapshot\"", "none");
    if (o.dump != "none" && o.dump != "single" && o.dump != "per_snapshot")
      t.fail("dump", "\"" + o.dump + "\"", "\"none\" | \"single\" | \"per_snapshot\"");
    // Times of the partition curve (issue 18; procedure/size_classes.hpp), a pour size distribution's only.
    if (t.has("partition_times")) {
      const std::string allowed = fmt::format("an array of increasing times 0 <= t <= run.duration = {:g} s", sc.duration);
      const toml::value& x = t.raw("partition_times");
      if (!x.is_array() || x.as_array().empty()) t.fail("partition_times", show(x), allowed);
      if (!(sc.pour && sc.pour->polydisperse()))
        t.fail("partition_times", "given without a pour size distribution", "pour.diameters or pour.distribution with it");
      for (const toml::value& e : x.as_array()) {
        const double v = e.is_floating() ? e.as_floating() : e.is_integer() ? double(e.as_integer()) : std::nan("");
        if (!(v >= 0 && v <= sc.duration) || beyond_double(e) || (!o.partition_times.empty() && !(v > o.partition_times.back())))
          t.fail("partition_times", show(e), allowed);
        o.partition_times.push_back(v);
      }
    }
    t.finish(keys::output);
  }
}

  // Watchdog limits. A head-on impact at relative speed v overlaps by v·sqrt(m*/K1): at the thesis's
  // K1 = 1.55e5 N/m and 1 m/s about 0.006 of a 0.01 m sphere, so the default 0.1 of the sphere's
  // diameter (the smaller of a pair; against a bump or wall the sphere's own, never the bump's)
  // flags a fault, not an impact.
void read_watchdog(Table& top, Scene& sc) {
  if (top.has("watchdog")) {
    Table t = top.table("watchdog");
    t.refuse_unknown(keys::watchdog);
    sc.watchdog.max_overlap_ratio = t.number("max_overlap", between(0, 0.5, "of the sphere diameter, the smaller of a pair", true), 0.1);
    sc.watchdog.max_energy_rise = t.number("max_energy_rise", nonnegative("of the energy scale; 0 = no check"), 1.0);
    t.finish(keys::watchdog);
  }
}

}  // namespace sievedem::reading
