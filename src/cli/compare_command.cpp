// `sievedem compare RUN.h5 [-o DIR] [--zone K] [--window W] [--no-plot]`: a sieving run beside the
// Richman–Wang flux computed from its own measured state next to the floor (analysis/compare.hpp
// has the formula chain). Prints the rate table, the overall ratio measured/predicted and the
// rate-law fits; writes DIR/compare.csv and DIR/compare.png (DIR defaults to the run file's folder).
//
// Exit codes (main.cpp): a file that is not a run file or lacks a dataset is a run-time failure
// (std::runtime_error / io::IoError, exit 1); bad arguments exit 2 (std::invalid_argument,
// CLI11's own errors).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <mutex>
#include <thread>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>

#include "analysis/compare.hpp"
#include "analysis/compare_report.hpp"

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

// libhdf5 1.10 can loop for ever on a damaged run file that has no seal (fuzz/known/fuzz_run_file; a
// sealed file is refused by its checksum before HDF5 reads it, an unsealed one is read unchecked so
// that a run in progress stays readable). The read is therefore bounded: 60 s plus 30 s per GB of
// file, far above what an intact file needs (the seal's checksum streams at several hundred MB/s),
// after which the command stops with exit 1 instead of hanging. SIEVEDEM_READ_DEADLINE_S overrides
// the bound (the test of this uses 2 s).
class ReadDeadline {
 public:
  explicit ReadDeadline(const std::string& path) {
    std::error_code ec;
    const double bytes = static_cast<double>(std::filesystem::file_size(path, ec));
    double seconds = 60.0 + 30.0 * (ec ? 0.0 : bytes / 1e9);
    if (const char* s = std::getenv("SIEVEDEM_READ_DEADLINE_S")) seconds = std::atof(s);
    watcher_ = std::thread([this, path, seconds] {
      std::unique_lock<std::mutex> lock(mutex_);
      if (done_cv_.wait_for(lock, std::chrono::duration<double>(seconds), [this] { return done_; })) return;
      std::fprintf(stderr,
                   "error: %s: reading the run file took more than %.0f s: libhdf5 loops on some damaged files "
                   "that have no seal; the file is probably damaged (rerun the case, or restart it from its "
                   "checkpoint)\n",
                   path.c_str(), seconds);
      std::fflush(stderr);
      std::_Exit(1);
    });
  }
  ReadDeadline(const ReadDeadline&) = delete;
  ReadDeadline& operator=(const ReadDeadline&) = delete;
  ~ReadDeadline() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    done_cv_.notify_one();
    watcher_.join();
  }

 private:
  std::mutex mutex_;
  std::condition_variable done_cv_;
  bool done_ = false;
  std::thread watcher_;
};

RunMeasurements read_bounded(const std::string& path, std::optional<int> zone) {
  ReadDeadline deadline(path);
  return read_run_measurements(path, zone);
}

void execute(const CompareArgs& a, const CLI::Option* zone_option) {
  std::optional<int> zone;
  if (zone_option->count() > 0) zone = a.zone;
  const RunMeasurements run = read_bounded(a.run, zone);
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
                   ->check(CLI::NonNegativeNumber)
                   ->default_str("");  // -1: unset, not a value to show
  cmd->add_option("--window", args->window,
                  "odd number of output intervals in the measured-rate slope (1 = plain "
                  "difference per interval)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--no-plot", args->no_plot, "do not run scripts/plot_compare.py");
  cmd->callback([args, zone] { execute(*args, zone); });
}

}  // namespace sievedem::cli
