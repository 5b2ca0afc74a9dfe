// `sievedem compare RUN.h5 [-o DIR] [--zone K] [--window W] [--no-plot]`: a sieving run beside the
// Richman–Wang flux computed from its own measured state next to the floor (procedure/compare.hpp
// has the formula chain). Prints the rate table, the overall ratio measured/predicted and the
// rate-law fits; writes DIR/compare.csv and DIR/compare.png (DIR defaults to the run file's folder).
//
// Exit codes (main.cpp): a file that is not a run file or lacks a dataset is a run-time failure
// (std::runtime_error / io::IoError, exit 1); bad arguments exit 2 (std::invalid_argument,
// CLI11's own errors).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>

#include "procedure/compare.hpp"

namespace sievedem::cli {

void register_compare_command(CLI::App& app);

namespace {

struct CompareArgs {
  std::string run;
  std::string out;
  int zone = -1;
  int window = CompareOptions{}.window;
  bool no_plot = false;
};

void execute(const CompareArgs& a, const CLI::Option* zone_option) {
  std::optional<int> zone;
  if (zone_option->count() > 0) zone = a.zone;
  const RunMeasurements run = read_run_measurements(a.run, zone);
  CompareOptions options;
  options.window = a.window;
  const Comparison c = compare_run(run, options);

  namespace fs = std::filesystem;
  const std::string dir =
      !a.out.empty() ? a.out : (fs::path(a.run).has_parent_path() ? fs::path(a.run).parent_path().string() : ".");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(fmt::format("{}: cannot create the output folder: {}", dir, ec.message()));
  const std::string csv = (fs::path(dir) / "compare.csv").string();
  const std::string png = (fs::path(dir) / "compare.png").string();
  const std::string log = (fs::path(dir) / "compare_plot.log").string();
  write_comparison_csv(csv, run, c);

  std::string text = format_comparison(run, c);
  if (!run.sealed)
    text += fmt::format("note: {} has no seal (a run still being written or killed, or an older build's file): read "
                        "without a checksum\n",
                        run.path);
  text += fmt::format("wrote {}\n", csv);
  if (!a.no_plot) {
    if (plot_comparison(csv, png, log)) text += fmt::format("plot: {}\n", png);
    else text += fmt::format("plot: not drawn (see {})\n", log);
  }
  fmt::print("{}", text);
}

}  // namespace

void register_compare_command(CLI::App& app) {
  auto args = std::make_shared<CompareArgs>();
  auto* cmd = app.add_subcommand(
      "compare",
      "set a sieving run beside the Richman-Wang flux from its measured T, nu, v at the floor; "
      "fit the rate laws");
  cmd->add_option("run", args->run, "run file (DIR/run.h5 of `sievedem shake` or `run`)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->out,
                  "folder for compare.csv and compare.png (default: the run file's folder)");
  auto* zone = cmd->add_option("--zone", args->zone,
                               "y-zone index (0 = lowest) to take T, nu, v from (default: the "
                               "lowest zone whose centre is above the floor top)")
                   ->check(CLI::NonNegativeNumber);
  cmd->add_option("--window", args->window,
                  "odd number of output intervals in the measured-rate slope (1 = plain "
                  "difference per interval)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--no-plot", args->no_plot, "do not run scripts/plot_compare.py");
  cmd->callback([args, zone] { execute(*args, zone); });
}

}  // namespace sievedem::cli
