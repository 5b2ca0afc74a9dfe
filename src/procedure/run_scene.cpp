#include "procedure/run_scene.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <toml.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/least_squares.hpp"
#include "procedure/run_outputs.hpp"
#include "io/checkpoint.hpp"
#include "io/summary_json.hpp"
#include "io/text_output.hpp"
#include "procedure/checkpointing.hpp"
#include "procedure/feed.hpp"
#include "procedure/pour.hpp"
#include "procedure/size_classes.hpp"
#include "run/simulation.hpp"

namespace sievedem {

namespace {

std::string resolve_relative(const std::string& scene_path, const std::string& file) {
  if (file.empty() || std::filesystem::path(file).is_absolute()) return file;
  if (std::filesystem::exists(file)) return file;
  return (std::filesystem::path(scene_path).parent_path() / file).string();
}

double reference_diameter(const Scene& sc) {
  if (sc.pour) return sc.pour->diameter;
  if (sc.feed) return sc.feed->size.diameter;  // the feed's diameter, or its pool's number mean
  const auto& r = sc.particles.radius;
  double s = 0;
  for (double x : r) s += 2 * x;
  return r.empty() ? 0.01 : s / r.size();
}

double floor_area(const Scene& sc) {
  if (sc.model.sieve) return sc.model.sieve->area();
  const auto& b = sc.model.box;
  return (b.periodic[0] ? b.length(0) : 1.0) * (b.periodic[2] ? b.length(2) : 1.0);
}

void write_summary(const std::string& dir, const Simulation& sim, const std::string& procedure, const ReportKind& kind,
                   double holdup0, double holdup1, bool interrupted, const io::Provenance& provenance,
                   const nlohmann::ordered_json& classes = {}) {
  const auto& c = sim.integrator().counters();
  nlohmann::ordered_json fields = {
                      {"procedure", procedure},
                      {"integrator", sim.setup().integrator.kind == IntegratorKind::fixed ? "fixed" : "cvode"},
                      {"scheme", sim.integrator().name()},
                      {"steps", io::summary_number(c.steps)},
                      {"force_evaluations", io::summary_number(c.force_evaluations)},
                      {"neighbor_rebuilds", io::summary_number(c.neighbor_rebuilds)},
                      {"jacobian_evaluations", io::summary_number(c.jacobian_evaluations)},
                      {"linear_solves", io::summary_number(c.linear_solves)},
                      {"root_events", io::summary_number(c.root_events)},
                      {"reinitialisations", io::summary_number(c.reinitialisations)},
                      {"error_test_failures", io::summary_number(c.error_test_failures)},
                      {"convergence_failures", io::summary_number(c.convergence_failures)},
                      {"wall_seconds", io::summary_number(sim.wall_seconds())},
                      {"simulated_seconds", io::summary_number(sim.time())},
                      {"dt", io::summary_number(sim.dt())},
                      {"steps_per_collision", io::summary_number(sim.setup().integrator.steps_per_collision)},
                      {"contact_time", io::summary_number(sim.setup().integrator.contact_time)},
                      {"particles", io::summary_number(sim.state().size())}};
  // The hold-up is the sieve's (thesis eq. 2-8-1/2-8-2): reported only where there is one.
  if (kind.sieve) {
    fields["mass_holdup_start"] = io::summary_number(holdup0);
    fields["mass_holdup_end"] = io::summary_number(holdup1);
  }
  for (const auto& [key, value] : classes.items()) fields[key] = value;  // a pour size distribution's (size_classes.hpp)
  fields["interrupted"] = interrupted ? "yes" : "no";
  fields["provenance"] = io::provenance_json(provenance);
  // Overlaps per contact kind over the run's steps (Simulation::overlap_summary): the largest,
  // the 99th percentile over contact-steps (upper edge of its quarter-octave bin) and the time with
  // any contact deeper than 1 % of the sphere diameter.
  for (int kind = 0; kind < 3; ++kind) {
    std::string name = contact_kind_name(kind);
    std::replace(name.begin(), name.end(), '-', '_');
    const OverlapSummary& o = sim.overlap_summary(kind);
    fields["overlap_max_" + name] = io::summary_number(o.max_ratio);
    fields["overlap_p99_" + name] = io::summary_number(o.quantile(0.99));
    fields["overlap_time_above_1pct_" + name] = io::summary_number(o.time_above);
  }
  fields["units"] = std::string("seconds s, dt s, contact_time s; ") + (kind.sieve ? "mass hold-up dimensionless; " : "") +
                    (classes.empty() ? "" : "cut_size_* m, imperfection and d50_over_S2 dimensionless; ") + "overlap_max_*, overlap_p99_* "
                    "fractions of the sphere diameter (sphere_sphere: the smaller of the pair), overlap_time_above_1pct_* s";
  io::write_summary_json(dir + "/summary.json", fields);
}

}  // namespace

ReportKind report_kind(const Scene& sc) {
  ReportKind k;
  k.sieve = sc.model.sieve.has_value();
  k.floor = !k.sieve && !sc.model.walls.empty();
  k.phase = shaking_phase(sc);
  return k;
}

std::string resolved_scene_text(const Scene& sc, const std::string& packing) {
  std::istringstream in(sc.text);
  toml::value root = toml::parse(in, sc.path);
  const std::string given = !packing.empty() ? packing : sc.packing;
  if (!given.empty()) {
    if (!root.as_table().count("run")) root.as_table()["run"] = toml::table{};
    root.as_table()["run"].as_table()["packing"] =
        std::filesystem::absolute(packing.empty() ? resolve_relative(sc.path, given) : given).lexically_normal().string();
  }
  std::ostringstream os;
  os << root;
  return os.str();
}

Scene with_run_packing(const Scene& scene) {
  if (scene.packing.empty() || !scene.shake || scene.particles.size() > 0) return scene;
  Scene sc = scene;
  sc.packing = std::filesystem::absolute(resolve_relative(sc.path, sc.packing)).lexically_normal().string();
  Packing pk = read_packing(sc.packing, sc, sc.pour ? sc.pour->material : 0);
  assign_pour_materials(pk, sc, sc.packing);
  install_packing(sc, pk);
  check_start(sc, sc.packing);
  return sc;
}

// The printed table of a run without a sieve: time and the energies, every 20th row and the last.
static std::string energy_table(const std::vector<SeriesRow>& rows) {
  std::string t = fmt::format("{:>10} {:>14} {:>14} {:>14}\n", "t [s]", "kinetic [J]", "rotational [J]", "elastic [J]");
  const std::size_t every = std::max<std::size_t>(1, rows.size() / 20);
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (k % every == 0 || k + 1 == rows.size())
      t += fmt::format("{:10.4g} {:14.6e} {:14.6e} {:14.6e}\n", rows[k].time, rows[k].kinetic_energy,
                       rows[k].rotational_energy, rows[k].elastic_energy);
  return t;
}

// Flow of a printed row: the remaining hold-up mass ρ_p·σ·A·m_t,remaining (kg; it only falls, one
// sphere at a time, unlike the flickering m_t) fitted by least squares over the rows from the
// previous printed row to this one, negated: kg/s leaving, over the whole printed interval rather
// than the last output interval (core/least_squares.hpp, the slope compare's measured rate uses).
std::string holdup_table(const std::vector<SeriesRow>& rows, double kg_per_holdup) {
  std::string t = fmt::format("{:>10} {:>9} {:>9} {:>12} {:>14} {:>9}\n", "t [s]", "m_t [1]", "N_on [1]", "m_t left [1]",
                              "flow [kg/s]", "p_w [1]");
  if (rows.empty()) return t;
  std::vector<double> time(rows.size()), mass(rows.size());
  for (std::size_t k = 0; k < rows.size(); ++k) time[k] = rows[k].time, mass[k] = kg_per_holdup * rows[k].mass_holdup_remaining;
  const std::size_t every = std::max<std::size_t>(1, rows.size() / 20);
  std::size_t last = 0;
  for (std::size_t k = 0; k < rows.size(); ++k)
    if (k % every == 0 || k + 1 == rows.size()) {
      const SeriesRow& r = rows[k];
      std::string flow = fmt::format("{:>14}", "-");
      if (k > last && time[k] > time[last]) {
        // Relative to the interval's first mass: a constant stretch gives exactly 0 (its mean of
        // equal large values need not round back to them: 1e-29 kg/s printed otherwise); 0 − x
        // prints no "-0".
        std::vector<double> t_win(time.begin() + last, time.begin() + k + 1), m_win(k - last + 1);
        for (std::size_t i = last; i <= k; ++i) m_win[i - last] = mass[i] - mass[last];
        flow = fmt::format("{:14.4e}", 0.0 - lsq_slope(t_win, m_win, 0, k - last));
      }
      t += fmt::format("{:10.4f} {:9.3f} {:9.0f} {:12.3f} {} {:9.4f}\n", r.time, r.mass_holdup, r.particles_on_sieve,
                       r.mass_holdup_remaining, flow, r.weight_passing);
      last = k;
    }
  return t;
}

namespace {

// The floor's mean height (m): floor_y + the mean of u_y(t) = (vamp/ω)(sin(ωt + φ) − sin φ) over a
// period, −(vamp/ω)·sin φ; the rest height when the floor does not oscillate (ω = 0 or no motion).
double mean_floor_y(const Model& m) {
  const BoundaryMotion* motion = m.sieve ? &m.sieve->motion : (m.walls.empty() ? nullptr : &m.walls[0].motion);
  const double y0 = floor_height(m, 0.0);
  if (motion == nullptr || motion->frequency[1] == 0) return y0;
  const double w = 2 * M_PI * motion->frequency[1];
  return y0 - motion->velocity_amplitude[1] / w * std::sin(motion->phase[1]);
}

// Y = (y_c − mean floor height)/σ: a zone's centre above the floor's mean level, in diameters
// (the thesis's Y = y/σ, Case 1 scene); W = √(T/(σ|g|)) with the scene's |g|.
void write_long_term_profiles(const std::string& path, const SieveMonitor& mon, double sigma, double floor_mean) {
  const ZoneProfiles& z = mon.profiles();
  if (z.zones() == 0) return;
  const auto a = z.long_term();
  std::string out =
      "zone_lower [m],zone_upper [m],Y [1],solid_fraction [1],velocity_x [m/s],velocity_y [m/s],velocity_z [m/s],"
      "granular_temperature [m^2/s^2],W [1]";
  for (const char* q : ZoneProfiles::kComponents) out += fmt::format(",kinetic_stress_{} [Pa]", q);
  for (const char* q : ZoneProfiles::kComponents) out += fmt::format(",stress_{} [Pa]", q);
  out += ",pressure [Pa],deviatoric_stress [Pa]\n";
  for (int k = 0; k < z.zones(); ++k) {
    const double yc = 0.5 * (z.lower()[k] + z.upper()[k]);
    out += fmt::format("{},{},{},{},{},{},{},{},{}", z.lower()[k], z.upper()[k], (yc - floor_mean) / sigma, a.solid_fraction[k],
                       a.velocity_x[k], a.velocity_y[k], a.velocity_z[k], a.granular_temperature[k],
                       fluctuation_ratio(a.granular_temperature[k], sigma, mon.gravity()));
    for (const auto& q : a.kinetic_stress) out += fmt::format(",{}", q[k]);
    for (const auto& q : a.stress) out += fmt::format(",{}", q[k]);
    out += fmt::format(",{},{}\n", a.pressure[k], a.deviatoric_stress[k]);
  }
  write_file_atomically(path, out);
}

void plot(const std::string& dir, const RunOptions& opt, const ReportKind& kind, bool profiles, std::string& text) {
  // holdup.png needs a sieve; profiles.png needs zones. A run with neither draws nothing.
  if (!opt.plot || (!kind.sieve && !profiles)) return;
  // The plotting script sits beside the binary's source tree; find it from the binary or the cwd.
  std::string script;
  for (const char* c : {"scripts/plot_run.py", SIEVEDEM_SOURCE_DIR "/scripts/plot_run.py"})
    if (std::filesystem::exists(c)) {
      script = c;
      break;
    }
  if (script.empty()) return;
  const std::string cmd = fmt::format("/usr/bin/python3 '{}' '{}/run.h5' -o '{}'{} > '{}/plot.log' 2>&1", script, dir, dir,
                                      kind.sieve ? "" : " --no-holdup", dir);
  std::string drawn;
  if (kind.sieve) drawn = dir + "/holdup.png";
  if (profiles) drawn += (drawn.empty() ? "" : ", ") + dir + "/profiles.png";
  if (std::system(cmd.c_str()) == 0) text += fmt::format("plot: {}\n", drawn);
  else text += fmt::format("plot: not drawn (see {}/plot.log)\n", dir);
}

RunReport shake(Simulation& sim, SieveMonitor& mon, const Scene& sc, const RunOptions& opt, const std::string& procedure,
                RunReport rep, Feed* feed = nullptr) {
  const std::string dir = opt.output_dir;
  sim.set_stop_flag(opt.stop);
  const double interval = sc.output.interval > 0 ? sc.output.interval : sc.duration / 100;
  const double ck = sc.output.checkpoint_interval;
  const double h0 = mon.rows().empty() ? mon.holdup(sim) : mon.rows().front().mass_holdup;
  // kg per unit of m_t: ρ_p·σ·A, ρ_p the spheres' mean density (mass over volume; exact for one
  // material, as in the thesis).
  double mass = 0, volume = 0;
  for (std::size_t i = 0; i < sim.state().size(); ++i) {
    const double r = sim.dynamics().particles().radius[i];
    mass += sim.dynamics().particles().mass[i], volume += 4.0 / 3.0 * M_PI * r * r * r;
  }
  const double kg_per_holdup = volume > 0 ? mass / volume * reference_diameter(sc) * floor_area(sc) : 0.0;
  if (mon.rows().empty()) {
    mon.on_output(sim);  // the t = 0 row
    mon.write_snapshot(sim);
  }
  const ReportKind kind = report_kind(sc);
  if (opt.progress) opt.progress(kind.phase, -1, "");
  const double t0 = sim.time();
  while (sim.time() < sc.duration - 0.5 * sim.dt()) {
    double t_next = sc.duration;
    if (ck > 0) t_next = std::min(t_next, ck * (std::floor((sim.time() + 0.5 * sim.dt()) / ck) + 1));
    sim.run_until(t_next, interval, &mon, [&](double) {
      if (!opt.progress) return;
      const double f = (sim.time() - t0) / (sc.duration - t0);
      if (kind.sieve)  // verification/crash_safety/crash_safety.sh parses "N_on X, Y left"
        opt.progress(kind.phase, f,
                     fmt::format("t = {:.4f} s, m_t = {:.2f}, N_on {:.0f}, {} left", sim.time(),
                                 mon.rows().empty() ? 0.0 : mon.rows().back().mass_holdup,
                                 mon.rows().empty() ? 0.0 : mon.rows().back().particles_on_sieve,
                                 sim.state().size()));
      else
        opt.progress(kind.phase, f,
                     fmt::format("t = {:.4g} s, kinetic energy {:.3g} J", sim.time(),
                                 mon.rows().empty() ? 0.0 : mon.rows().back().kinetic_energy));
    });
    // Spheres that fell since the last output row go into the log the checkpoint saves.
    mon.collect_passages(sim);
    // A fed run has no checkpoint (its feed's state is not in one; the reader refuses its interval).
    if (!feed && (ck > 0 || sim.stopped())) io::write_checkpoint(dir + "/checkpoint.h5", take_checkpoint(sim, mon));
    if (sim.stopped()) {
      rep.interrupted = true;
      break;
    }
  }
  mon.collect_passages(sim);
  mon.write_snapshot(sim);
  nlohmann::ordered_json class_fields;
  std::string class_text;
  if (mon.classes() > 0 && !mon.rows().empty()) {
    const double s2 = sc.model.sieve->aperture();
    const CutSize cut = write_size_class_outputs(dir, mon, s2, sc.output.partition_times);
    class_fields["size_classes"] = io::summary_number(double(mon.classes()));
    class_fields["cut_size_d50"] = io::summary_number(cut.d50);
    class_fields["cut_size_d25"] = io::summary_number(cut.d25);
    class_fields["cut_size_d75"] = io::summary_number(cut.d75);
    class_fields["imperfection"] = io::summary_number(cut.imperfection);
    class_fields["d50_over_S2"] = io::summary_number(cut.d50 / s2);
    class_text = fmt::format("size classes: cut size d50 = {:.4g} m (d50/S2 = {:.4g}), imperfection (d75 - d25)/(2 d50) = {:.3g}; "
                             "per class in {}/classes.csv and {}/partition.csv\n",
                             cut.d50, cut.d50 / s2, cut.imperfection, dir, dir);
  }
  if (feed) {
    feed->step(sim);  // the last discharges
    // Named: a range-for over items() of a temporary would outlive the json it iterates.
    const nlohmann::ordered_json fed = feed->write_outputs(dir, mon.passages(), sim, &class_text);
    for (const auto& [key, value] : fed.items()) class_fields[key] = value;
  }
  mon.close();
  write_final_csv(dir + "/final.csv", sim.dynamics().particles(), sim.state());
  write_long_term_profiles(dir + "/profiles_long_term.csv", mon, reference_diameter(sc), mean_floor_y(sc.model));
  const double h1 = mon.holdup(sim);
  write_summary(dir, sim, procedure, kind, h0, h1, rep.interrupted, opt.provenance, class_fields);
  const auto& c = sim.integrator().counters();
  rep.text += fmt::format("{}: {} steps of dt = {:.4g} s (n = {:.3g} steps per collision) to t = {:.4g} s in {:.1f} s wall ({:.3g} particle-steps/s)\n",
                          kind.phase, c.steps, sim.dt(), sc.integrator.steps_per_collision, sim.time(), sim.wall_seconds(),
                          sim.wall_seconds() > 0 ? double(c.steps) * sim.state().size() / sim.wall_seconds() : 0.0);
  // Only what the scene builds is reported: the hold-up, its flow and the passages need a sieve.
  if (kind.sieve) {
    rep.text += "mass hold-up m_t(t):\n" + holdup_table(mon.rows(), kg_per_holdup);
    // An open deck's discharged spheres were particles too (without a feed, nothing else takes them
    // from the simulation; a restart counts those since it started).
    const bool open = sc.model.discharge_x.has_value();
    const std::size_t out = feed ? feed->discharged().size() : open ? sim.take_discharges().size() : 0;
    rep.text += fmt::format("{} of {} particles passed the sieve{}\n", mon.passages().size(),
                            mon.passages().size() + sim.state().size() + out,
                            open ? fmt::format(", {} were discharged past the deck's end", out) : "");
  } else {
    rep.text += "energies:\n" + energy_table(mon.rows());
  }
  rep.text += class_text;
  if (rep.interrupted)
    rep.text += feed ? "interrupted: a fed run writes no checkpoint (its outputs so far are written)\n"
                     : fmt::format("interrupted: checkpoint written to {}/checkpoint.h5\n", dir);
  rep.text += fmt::format("outputs: {0}/run.h5 (+ .xdmf for ParaView), {0}/series.csv, {0}/final.csv, {0}/summary.json{1}\n",
                          dir, mon.profiles().zones() > 0 ? fmt::format(", {}/profiles_long_term.csv", dir) : "");
  plot(dir, opt, kind, mon.profiles().zones() > 0, rep.text);
  return rep;
}

}  // namespace

namespace {

RunReport run_scene_steps(const Scene& scene_in, const RunOptions& opt) {
  Scene sc = scene_in;
  RunReport rep;
  const std::string dir = opt.output_dir;
  std::string packing_path = !opt.packing.empty() ? opt.packing : resolve_relative(sc.path, sc.packing);
  const bool do_pour = !opt.shake_only && sc.pour && (opt.pour_only || packing_path.empty());
  const bool do_shake = !opt.pour_only && (sc.shake || opt.shake_only);

  // Everything that can be refused is checked before the output folder is touched.
  Packing packing;
  if (!do_pour && do_shake && !packing_path.empty()) {
    packing = read_packing(packing_path, sc, sc.pour ? sc.pour->material : 0);
    assign_pour_materials(packing, sc, packing_path);
    install_packing(sc, packing);  // sizes dt from the packing's spheres: refused past the stability bound
    check_start(sc, packing_path);
  }
  if (do_shake && !do_pour && packing_path.empty() && sc.particles.size() == 0 && !sc.feed)
    throw SceneError(sc.path, 0, "run.packing", "no particles to shake", "a packing (run.packing or --from) or [[particle]] entries");
  // Warned before anything is written: outputs every few steps of a long run fill a disk.
  if (do_shake) {
    const std::string big = output_size_warning(sc, do_pour ? std::size_t(sc.pour->count) : sc.particles.size());
    if (!big.empty()) fmt::print(stderr, "warning: {}\n", big);
  }
  RunOptions run_opt = opt;
  run_opt.provenance.scene_resolved = resolved_scene_text(sc, do_pour ? "" : opt.packing);
  if (opt.prepare_output) opt.prepare_output();

  if (do_pour) {
    PourReport pr;
    packing = pour(sc, pr, opt.progress, opt.stop);
    if (pr.interrupted)  // nothing half-poured is written as if it were a packing
      throw std::runtime_error(fmt::format("stopped by a signal during the pour (at t = {:.4g} s of growth and settling): "
                                           "no packing written to {}/packing.csv",
                                           pr.growth_time + pr.settle_time, dir));
    write_packing(dir + "/packing.csv", packing.particles, packing.state);
    rep.text += fmt::format("pour: {} spheres, radius growth {:.3g} s, settled for {:.3g} s: {} (KE {:.3g} J per particle), {} steps, {:.1f} s wall; wrote {}/packing.csv\n",
                            packing.particles.size(), pr.growth_time, pr.settle_time,
                            pr.settled ? "at rest" : "max_time reached", pr.kinetic_energy_per_particle, pr.steps,
                            pr.wall_seconds, dir);
  }
  if (!do_shake) return rep;
  if (do_pour) install_packing(sc, packing);

  Simulation sim(sc);
  SieveMonitor mon(sc, reference_diameter(sc), floor_area(sc),
                   sc.output.interval > 0 ? sc.output.interval : sc.duration / 100);
  mon.attach_output(dir + "/run.h5", dir + "/series.csv", sc.output.snapshot_interval);
  mon.write_provenance(run_opt.provenance);
  const std::string phase = report_kind(sc).phase;
  if (sc.feed) {
    Feed feed(sc, sim);
    feed.step(sim);  // the spheres due at t = 0
    sim.set_feed([&feed](Simulation& s) { feed.step(s); });
    return shake(sim, mon, sc, run_opt, "feed_and_" + phase, rep, &feed);
  }
  return shake(sim, mon, sc, run_opt, do_pour ? "pour_and_" + phase : phase, rep);
}

namespace {

// Whether a run folder's summary.json (written atomically, last) records a run that was not
// interrupted; false when it is missing or unreadable.
bool run_finished(const std::filesystem::path& summary) {
  std::ifstream f(summary);
  if (!f) return false;
  const nlohmann::json j = nlohmann::json::parse(f, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("interrupted")) return false;
  const nlohmann::json& i = j["interrupted"];  // "no" (io/summary_json), or a boolean
  return (i.is_string() && i.get<std::string>() == "no") || (i.is_boolean() && !i.get<bool>());
}

}  // namespace

RunReport restart_run_steps(const std::string& path, const RunOptions& opt) {
  const io::Checkpoint c = io::read_checkpoint(path);
  const Scene sc = scene_from_checkpoint(c, path, opt.restart_sets);
  if (sc.feed)  // the reader refuses a fed scene's checkpoint interval; a checkpoint of one is not restartable
    throw SceneError(path, 0, "feed", "a checkpoint of a fed scene ([feed]): the feed's state (next insertion, position stream) is not in it",
                     "a fresh run of the scene: fed runs are not restartable");
  // The run file so far, read before the continued one replaces it (a restart into the same folder).
  const io::RunFileHistory history = run_file_history(c, path);
  // A checkpoint at the end of a finished run has no step left: refused before the folder is touched
  // (it would rewrite the finished run's outputs from it). At the end as the shake loop ends: within
  // half a fixed step of run.duration (CVODE stops at run.duration itself). Finished: its folder's
  // summary.json, written last, says the run was not interrupted. A run killed after its last
  // checkpoint but before that (the crash test's SIGKILL finds the window) is completed from it.
  const double t_ck = c.scalar.count("time") ? c.scalar.at("time") : 0.0;
  const double half_step = sc.integrator.kind == IntegratorKind::fixed ? 0.5 * sc.integrator.dt : 0.0;
  if (t_ck >= sc.duration - half_step && run_finished(std::filesystem::path(path).parent_path() / "summary.json")) {
    throw SceneError(path, 0, "run.duration",
                     fmt::format("{:.6g} s: the checkpoint is at the end of its run (t = {:.6g} s), no step is left "
                                 "to run and the finished run's outputs stay as they are",
                                 sc.duration, t_ck),
                     fmt::format("a longer run: sievedem restart {} --set run.duration=T with T > {:.6g} s", path, t_ck));
  }
  if (opt.prepare_output) opt.prepare_output();
  Simulation sim(sc);
  SieveMonitor mon(sc, reference_diameter(sc), floor_area(sc),
                   sc.output.interval > 0 ? sc.output.interval : sc.duration / 100);
  mon.attach_output(opt.output_dir + "/run.h5", opt.output_dir + "/series.csv", sc.output.snapshot_interval);
  // A restart's scene is the checkpoint's (after --set): the scene file is not read again.
  RunOptions run_opt = opt;
  run_opt.provenance.scene_file = std::filesystem::absolute(path).lexically_normal().string();
  run_opt.provenance.scene_as_given = sc.text;
  run_opt.provenance.scene_resolved = resolved_scene_text(sc);
  mon.write_provenance(run_opt.provenance);
  restore_checkpoint(c, path, sim, mon, &history);
  RunReport rep;
  rep.text = fmt::format("restart: from {} at t = {:.6g} s\n", path, sim.time());
  if (sc.integrator.kind == IntegratorKind::cvode && !cvode_restart_is_exact(c))
    rep.text += "restart: this checkpoint was written at a signal (or by a build without the CVODE save), not at a "
                "checkpoint time, where the uninterrupted run did not restart CVODE: the run continues to its "
                "tolerances from here, not bit for bit with an uninterrupted one\n";
  if (!history.path.empty())
    rep.text += fmt::format("restart: {} profile rows and {} snapshots copied from {}{}\n", history.profile_time.size(),
                            history.snapshots.size(), history.path,
                            history.sealed ? "" : " (it has no seal: the run was killed; read without a checksum)");
  return shake(sim, mon, sc, run_opt, "restart", rep);
}

// A numerical fault stops the run: the state it reached goes to DIR/fault-snapshot.csv (a packing
// file, `sievedem shake --from` reads it; the fault itself in DIR/fault-snapshot.json), beside the last good
// DIR/checkpoint.h5, which stays as it was; the fault is rethrown naming both.
template <class Run>
RunReport with_fault_snapshot(const std::string& dir, Run run) {
  try {
    return run();
  } catch (const NumericalFault& f) {
    std::string snapshot = "no snapshot";
    if (f.snapshot && std::filesystem::is_directory(dir)) {
      // The CSV has no comment lines (one header row, as final.csv): the fault goes to the JSON beside it.
      const std::string path = dir + "/fault-snapshot.csv";
      write_final_csv(path, f.snapshot->particles, f.snapshot->state);
      io::write_summary_json(dir + "/fault-snapshot.json",
                             {{"fault", f.what()}, {"time [s]", io::summary_number(f.time)}, {"step", f.step}});
      snapshot = "state at the fault in " + path + " (the fault in fault-snapshot.json)";
    }
    const std::string ck = dir + "/checkpoint.h5";
    throw NumericalFault(f.kind,
                         fmt::format("{} [{}; {}]", f.what(), snapshot,
                                     std::filesystem::exists(ck) ? "last good checkpoint " + ck : "no checkpoint yet"),
                         f.time, f.step, f.ids, f.snapshot);
  }
}

}  // namespace

RunReport run_scene(const Scene& scene, const RunOptions& opt) {
  return with_fault_snapshot(opt.output_dir, [&] { return run_scene_steps(scene, opt); });
}

RunReport restart_run(const std::string& path, const RunOptions& opt) {
  return with_fault_snapshot(opt.output_dir, [&] { return restart_run_steps(path, opt); });
}

}  // namespace sievedem
