#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli/commands.hpp"
#include "cli/progress.hpp"
#include "io/folder_lock.hpp"
#include "io/provenance.hpp"
#include "scene/scene.hpp"
#include "procedure/run_scene.hpp"
#include "study/sweep_spec.hpp"

namespace sievedem::cli {

namespace {
std::vector<std::string> g_command_line;
}  // namespace

void set_command_line(const std::vector<std::string>& argv) { g_command_line = argv; }
const std::vector<std::string>& command_line() { return g_command_line; }

namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

struct RunArgs {
  std::string scene;
  std::string out;
  std::vector<std::string> sets;
  std::string progress;
  std::string from;
  bool no_plot = false;
  bool overwrite = false;
};

void add_common(CLI::App* c, RunArgs& a, bool with_scene = true) {
  const std::string out_default = with_scene ? "out/<scene name>" : "the checkpoint's folder";
  if (with_scene) {
    c->add_option("scene", a.scene, "scene file (TOML)")->required();
    c->add_option("--set", a.sets, "override a scene key: key.path=TOML value (repeatable)");
    c->add_flag("--overwrite", a.overwrite,
                "without -o: replace the results of an earlier run in out/<scene name> (refused otherwise)");
  }
  c->add_option("-o,--output", a.out,
                 "output folder (default: " + out_default + "); locked while this command writes it. A new run "
                 "first removes an earlier run's results there (checkpoint.h5, run.h5, run.xdmf, series.csv, "
                 "final.csv, summary.json, profiles_long_term.csv, fault-snapshot.csv/.json, dump.lammpstrj, the "
                 "plots, packing.csv "
                 "when it pours, and *.tmp.<pid> of these), nothing else and no file it reads; a restart "
                 "keeps run.h5, run.xdmf, series.csv and the checkpoint it continues from");
  c->add_option("--progress", a.progress, "auto | bar | lines | none (default: the scene's output.progress)");
  c->add_flag("--no-plot", a.no_plot, "do not draw the PNG plots");
}

namespace fs = std::filesystem;

// The results a run writes into its folder (README, "Outputs of a sieving run"). A new run into a folder
// removes the ones an earlier run left there, so that nothing in the folder is another run's result
// (a later fault named the old run's checkpoint.h5 as "last good checkpoint"), and every
// <name>.tmp.<pid> that a killed writer left behind. Only these names, never anything else and never
// recursively; never a file this run reads (a packing, a checkpoint, the scene, even when they lie in
// the folder). A restart continues its run: it keeps run.h5, run.xdmf and series.csv (the run file it
// continues) and the checkpoint it starts from.
const std::vector<std::string> kRunResults = {"checkpoint.h5",          "run.h5",        "run.xdmf",
                                              "series.csv",             "final.csv",     "summary.json",
                                              "profiles_long_term.csv", "fault-snapshot.csv", "holdup.png",
                                              "profiles.png",           "plot.log",      "fault-snapshot.json",
                                              "dump.lammpstrj",         "classes.csv",   "partition.csv"};
const std::vector<std::string> kRestartKeeps = {"run.h5", "run.xdmf", "series.csv"};

bool is_temporary_of(const std::string& file, const std::string& name) {
  const std::string prefix = name + ".tmp.";
  if (file.size() <= prefix.size() || file.compare(0, prefix.size(), prefix) != 0) return false;
  return std::all_of(file.begin() + prefix.size(), file.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// The results of an earlier run that dir holds (kRunResults and packing.csv), by name.
std::vector<std::string> earlier_results(const std::string& dir) {
  std::vector<std::string> names = kRunResults, held;
  names.push_back("packing.csv");
  for (const auto& n : names) {
    std::error_code ec;
    if (fs::is_regular_file(fs::symlink_status(fs::path(dir) / n, ec))) held.push_back(n);
  }
  return held;
}

// Removes the earlier run's results from dir (see kRunResults), or only the temporaries; returns the
// names removed.
std::vector<std::string> clear_old_results(const std::string& dir, bool restart, bool pours,
                                           const std::vector<std::string>& inputs, bool temporaries_only = false) {
  std::vector<std::string> names;
  for (const auto& n : temporaries_only ? std::vector<std::string>{} : kRunResults)
    if (!restart || std::find(kRestartKeeps.begin(), kRestartKeeps.end(), n) == kRestartKeeps.end()) names.push_back(n);
  if (pours && !temporaries_only) names.push_back("packing.csv");  // rewritten by this pour
  auto is_input = [&](const fs::path& f) {
    for (const auto& in : inputs) {
      std::error_code ec;
      if (!in.empty() && fs::equivalent(f, in, ec)) return true;
    }
    return false;
  };
  std::vector<std::string> removed;
  auto remove = [&](const fs::path& f) {
    std::error_code ec;
    if (!fs::is_regular_file(fs::symlink_status(f, ec)) || is_input(f)) return;
    if (!fs::remove(f, ec) || ec)
      throw std::runtime_error(fmt::format("{}: cannot remove an earlier run's result ({})", f.string(), ec.message()));
    removed.push_back(f.filename().string());
  };
  for (const auto& n : names) remove(fs::path(dir) / n);
  std::vector<std::string> all = kRunResults;
  all.push_back("packing.csv");
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string file = e.path().filename().string();
    for (const auto& n : all)
      if (is_temporary_of(file, n)) remove(e.path());
  }
  return removed;
}

// A sweep file given where a scene is expected is named as one, with the command that runs it
// (exit 2; the scene reader alone answers "axis: unknown key").
Scene load_scene_not_sweep(const std::string& path, const std::vector<std::string>& sets) {
  try {
    return load_scene(path, sets);
  } catch (const SceneError&) {
    bool sweep_file = false;
    try {
      sweep::load_spec(path);
      sweep_file = true;
    } catch (const std::exception&) {  // not a valid sweep file: perhaps one whose base scene is gone
      std::ifstream in(path);
      std::string line;
      while (!sweep_file && std::getline(in, line))
        sweep_file = line.find_first_not_of(" \t") != std::string::npos &&
                     line.compare(line.find_first_not_of(" \t"), 8, "[[axis]]") == 0;
    }
    if (!sweep_file) throw;
    throw SceneError(path, 0, "(scene file)", "is a sweep file (it has [[axis]] tables), not a scene",
                     "a scene file; run the sweep with: sievedem sweep " + path + " -o DIR");
  }
}

// Runs one procedure: validates everything first, creates the output folder only then.
void execute(const RunArgs& a, RunOptions opt, const std::string& checkpoint = "") {
  Scene scene;
  std::string progress_mode = a.progress.empty() ? "auto" : a.progress;
  if (!a.progress.empty() && a.progress != "auto" && a.progress != "bar" && a.progress != "lines" && a.progress != "none")
    throw SceneError("command line", 0, "--progress", a.progress, "auto | bar | lines | none");
  std::string out = a.out;
  if (checkpoint.empty()) {
    scene = load_scene_not_sweep(a.scene, a.sets);
    if (a.progress.empty()) progress_mode = scene.output.progress;
    if (out.empty()) {
      out = "out/" + std::filesystem::path(a.scene).stem().string();
      // The default folder is shared by every run of the scene: an earlier run's results there are
      // replaced only when asked (an explicit -o DIR names the folder, so it is asked).
      if (!a.overwrite) {
        const std::vector<std::string> held = earlier_results(out);
        if (!held.empty()) {
          std::string list;
          for (const auto& h : held) list += (list.empty() ? "" : ", ") + h;
          throw std::invalid_argument(fmt::format(
              "{} already holds a run ({}): pass -o DIR for another folder, or --overwrite to replace its results",
              out, list));
        }
      }
    }
  } else {
    // A checkpoint that is not there is bad input (exit 2), as a scene that is not there.
    std::error_code ec;
    const auto st = std::filesystem::status(checkpoint, ec);
    if (!std::filesystem::exists(st))
      throw SceneError(checkpoint, 0, "(checkpoint)", "cannot be opened (no such file)", "a checkpoint.h5 written by a run");
    if (!std::filesystem::is_regular_file(st))
      throw SceneError(checkpoint, 0, "(checkpoint)", "is not a regular file", "a checkpoint.h5 written by a run");
    // The run continues where it was written.
    if (out.empty()) out = std::filesystem::path(checkpoint).parent_path().string();
    if (out.empty()) out = ".";
  }
  opt.output_dir = out;
  opt.provenance = io::process_provenance(command_line());
  if (checkpoint.empty()) {
    opt.provenance.scene_file = fs::absolute(a.scene).lexically_normal().string();
    std::ifstream in(a.scene, std::ios::binary);  // read as the scene reader read it: byte for byte
    std::ostringstream text;
    text << in.rdbuf();
    opt.provenance.scene_as_given = text.str();
  }
  io::FolderLock lock;  // held until the run is over (and released by the kernel however it ends)
  // What this run reads (kept even in the folder) and whether it pours (then packing.csv is its own).
  std::vector<std::string> inputs = {a.scene, opt.packing, checkpoint};
  if (!scene.packing.empty()) {
    inputs.push_back(scene.packing);
    inputs.push_back((fs::path(a.scene).parent_path() / scene.packing).string());
  }
  const bool pours = checkpoint.empty() && !opt.shake_only && scene.pour &&
                     (opt.pour_only || (opt.packing.empty() && scene.packing.empty()));
  opt.prepare_output = [out, &lock, inputs, pours, restart = !checkpoint.empty()] {
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (ec) throw std::runtime_error(fmt::format("{}: cannot create output folder ({})", out, ec.message()));
    lock = io::FolderLock::acquire(out);  // one writer per folder: a second one is refused by name
    auto say = [](const std::string& dir, const std::vector<std::string>& removed) {
      if (removed.empty()) return;
      std::string list;
      for (const auto& r : removed) list += (list.empty() ? "" : ", ") + r;
      fmt::print("output: {}: removed an earlier run's {}\n", dir, list);
    };
    say(out, clear_old_results(out, restart, pours, inputs));
    // A restart from a killed run's checkpoint into another folder: the temporaries the kill left beside
    // the checkpoint go too, when no one writes that folder now (its lock is free). Best effort.
    if (restart) {
      std::error_code ec;
      const fs::path source = fs::absolute(inputs[2], ec).parent_path();
      if (!ec && !fs::equivalent(source, out, ec)) {
        try {
          if (const auto source_lock = io::FolderLock::try_acquire(source.string()))
            say(source.string(), clear_old_results(source.string(), true, false, inputs, true));
        } catch (const std::exception&) {  // a folder we may not write: its temporaries stay
        }
      }
    }
  };
  opt.plot = !a.no_plot;
  std::unique_ptr<Progress> bar;
  opt.progress = [&](const std::string& phase, double f, const std::string& detail) {
    if (!bar || f < 0) {
      if (bar) bar->finish();
      bar = std::make_unique<Progress>(phase, progress_mode);
      if (f < 0) return;
    }
    bar->update(f, detail);
  };
  g_stop.store(false);
  opt.stop = &g_stop;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const RunReport report = checkpoint.empty() ? run_scene(scene, opt) : restart_run(checkpoint, opt);
  if (bar) bar->finish();
  fmt::print("{}", report.text);
  if (report.interrupted) throw std::runtime_error("stopped by a signal after writing a checkpoint");
}

}  // namespace

void register_run_commands(CLI::App& app) {
  auto run_args = std::make_shared<RunArgs>();
  auto* run = app.add_subcommand("run", "run a scene: pour and/or shake as it asks, writing results to -o DIR");
  add_common(run, *run_args);
  run->callback([run_args] { execute(*run_args, RunOptions{}); });

  auto pour_args = std::make_shared<RunArgs>();
  auto* pour = app.add_subcommand("pour", "pour a scene's [pour] spheres onto its closed sieve and write DIR/packing.csv");
  add_common(pour, *pour_args);
  pour->callback([pour_args] {
    RunOptions o;
    o.pour_only = true;
    execute(*pour_args, o);
  });

  auto shake_args = std::make_shared<RunArgs>();
  auto* shake = app.add_subcommand("shake", "shake a packing on the scene's sieve (aperture and motion from the scene)");
  add_common(shake, *shake_args);
  shake->add_option("--from", shake_args->from, "packing CSV (from `sievedem pour`)")->required();
  shake->callback([shake_args] {
    RunOptions o;
    o.shake_only = true;
    o.packing = shake_args->from;
    execute(*shake_args, o);
  });

  auto restart_args = std::make_shared<RunArgs>();
  auto* restart = app.add_subcommand(
      "restart",
      "continue a run from its checkpoint, bit for bit (the run file too: profiles and "
      "snapshots up to the checkpoint are copied from run.h5 beside the checkpoint, which must be there; -o may "
      "be its folder); CVODE too, as it starts afresh at every checkpoint time; except a CVODE restart from a checkpoint "
      "written at a signal, which continues to the tolerances, not bit for bit (the restart says so)");
  restart->add_option("checkpoint", restart_args->scene, "checkpoint file (DIR/checkpoint.h5)")->required();
  add_common(restart, *restart_args, false);
  restart->add_option("--set", restart_args->sets,
                      "extend or re-output the run: run.duration=..., output.*=... (not output.zones, "
                      "output.zone_height or the output interval, which shape the checkpointed state)");
  restart->callback([restart_args] {
    RunOptions o;
    o.restart_sets = restart_args->sets;
    execute(*restart_args, o, restart_args->scene);
  });

  auto info_args = std::make_shared<RunArgs>();
  auto* info = app.add_subcommand("info", "print what a scene builds (particles, contact models, boundaries, integrator, dt and n) without running it");
  info->add_option("scene", info_args->scene, "scene file (TOML)")->required();
  info->add_option("--set", info_args->sets, "override a scene key: key.path=TOML value (repeatable)");
  info->callback([info_args] {
    // The packing a shake starts from is read as `run` reads it: dt and n for its spheres.
    const Scene scene = with_run_packing(load_scene_not_sweep(info_args->scene, info_args->sets));
    fmt::print("{}", describe(scene));
  });
}

}  // namespace sievedem::cli
