#include <fmt/format.h>
#include <sys/stat.h>

#include <filesystem>

#include "cli/commands.hpp"
#include "cli/progress.hpp"
#include "io/scene.hpp"
#include "procedure/run_scene.hpp"

namespace sievedem::cli {

namespace {

struct RunArgs {
  std::string scene;
  std::string out;
  std::vector<std::string> sets;
  std::string progress;
};

void make_output_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(fmt::format("{}: cannot create output folder ({})", dir, ec.message()));
}

}  // namespace

void register_run_commands(CLI::App& app) {
  auto args = std::make_shared<RunArgs>();

  auto* run = app.add_subcommand("run", "run a scene: pour and/or shake as it asks, writing results to -o DIR");
  run->add_option("scene", args->scene, "scene file (TOML)")->required();
  run->add_option("-o,--output", args->out, "output folder (default: out/<scene name>)");
  run->add_option("--set", args->sets, "override a scene key: key.path=TOML value (repeatable)");
  run->add_option("--progress", args->progress, "auto | bar | lines | none (default: the scene's output.progress)");
  run->callback([args] {
    Scene scene = load_scene(args->scene, args->sets);  // validated before anything is created
    if (!args->progress.empty()) {
      if (args->progress != "auto" && args->progress != "bar" && args->progress != "lines" && args->progress != "none")
        throw SceneError("--progress", 0, "--progress", args->progress, "auto | bar | lines | none");
      scene.output.progress = args->progress;
    }
    std::string out = args->out;
    if (out.empty()) out = "out/" + std::filesystem::path(args->scene).stem().string();
    RunOptions opt;
    opt.output_dir = out;
    opt.prepare_output = [out] { make_output_dir(out); };
    Progress* bar = nullptr;
    std::unique_ptr<Progress> holder;
    opt.progress = [&](const std::string& phase, double f, const std::string& detail) {
      if (!bar || f < 0) {
        if (bar) bar->finish();
        holder = std::make_unique<Progress>(phase, scene.output.progress);
        bar = holder.get();
        if (f < 0) return;
      }
      bar->update(f, detail);
    };
    const RunReport report = run_scene(scene, opt);
    if (bar) bar->finish();
    fmt::print("{}", report.text);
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
