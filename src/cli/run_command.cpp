#include <fmt/format.h>

#include <atomic>
#include <csignal>
#include <filesystem>

#include "cli/commands.hpp"
#include "cli/progress.hpp"
#include "io/scene.hpp"
#include "procedure/run_scene.hpp"

namespace sievedem::cli {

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
};

void add_common(CLI::App* c, RunArgs& a, bool with_scene = true) {
  if (with_scene) {
    c->add_option("scene", a.scene, "scene file (TOML)")->required();
    c->add_option("--set", a.sets, "override a scene key: key.path=TOML value (repeatable)");
  }
  c->add_option("-o,--output", a.out, "output folder (default: out/<scene name>)");
  c->add_option("--progress", a.progress, "auto | bar | lines | none (default: the scene's output.progress)");
  c->add_flag("--no-plot", a.no_plot, "do not draw the PNG plots");
}

// Runs one procedure: validates everything first, creates the output folder only then.
void execute(const RunArgs& a, RunOptions opt, const std::string& checkpoint = "") {
  Scene scene;
  std::string progress_mode = a.progress.empty() ? "auto" : a.progress;
  if (!a.progress.empty() && a.progress != "auto" && a.progress != "bar" && a.progress != "lines" && a.progress != "none")
    throw SceneError("--progress", 0, "--progress", a.progress, "auto | bar | lines | none");
  std::string out = a.out;
  if (checkpoint.empty()) {
    scene = load_scene(a.scene, a.sets);
    if (a.progress.empty()) progress_mode = scene.output.progress;
    if (out.empty()) out = "out/" + std::filesystem::path(a.scene).stem().string();
  } else {
    // A checkpoint that is not there is bad input (exit 2), as a scene that is not there.
    std::error_code ec;
    const auto st = std::filesystem::status(checkpoint, ec);
    if (!std::filesystem::exists(st))
      throw SceneError(checkpoint, 0, "(checkpoint)", "cannot be opened (no such file)", "a checkpoint.h5 written by a run");
    if (!std::filesystem::is_regular_file(st))
      throw SceneError(checkpoint, 0, "(checkpoint)", "is not a regular file", "a checkpoint.h5 written by a run");
    if (out.empty()) throw SceneError("restart", 0, "-o", "missing", "an output folder for the continued run");
  }
  opt.output_dir = out;
  opt.prepare_output = [out] {
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (ec) throw std::runtime_error(fmt::format("{}: cannot create output folder ({})", out, ec.message()));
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
  auto* restart = app.add_subcommand("restart", "continue a run from its checkpoint, bit for bit");
  restart->add_option("checkpoint", restart_args->scene, "checkpoint file (DIR/checkpoint.h5)")->required();
  add_common(restart, *restart_args, false);
  restart->add_option("--set", restart_args->sets, "extend or re-output the run: run.duration=..., output.*=...");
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
    const Scene scene = load_scene(info_args->scene, info_args->sets);
    fmt::print("{}", describe(scene));
  });
}

}  // namespace sievedem::cli
