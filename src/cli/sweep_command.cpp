// `sievedem sweep SWEEP.toml -j N -o DIR`: expand a sweep file into cases and run them, N at a time on
// this machine, or spread over MPI ranks when launched by mpirun (built with SIEVEDEM_HAVE_MPI).
#include <fmt/format.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <thread>

#include "cli/commands.hpp"
#include "io/folder_lock.hpp"
#include "core/errors.hpp"
#include "study/case_result.hpp"
#include "study/sweep_index.hpp"
#include "study/sweep_runner.hpp"
#include "study/sweep_spec.hpp"

#ifdef SIEVEDEM_HAVE_MPI
#define OMPI_SKIP_MPICXX 1   // the C API only: no deprecated C++ bindings (and their warnings)
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace sievedem::cli {

namespace {

volatile bool g_sweep_stop = false;
extern "C" void on_sweep_signal(int) { g_sweep_stop = true; }

struct SweepArgs {
  std::string file;
  std::string out;
  int jobs = 1;
  bool dry_run = false;
  bool index_only = false;
  bool list = false;
  std::string mpi = "auto";
  std::vector<std::string> sets;
  std::string progress = "auto";
  double heartbeat = 30;
};

// Launched by an MPI launcher (OpenMPI, or a PMI-based one)?
bool under_mpi_launcher() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

void execute_sweep(const SweepArgs& a) {
  sweep::Spec spec = sweep::load_spec(a.file);
  for (const auto& s : a.sets) {
    if (s.find('=') == std::string::npos) throw SceneError("--set", 0, s, "not of the form key.path=value", "key.path=TOML value");
    spec.sets.push_back(s);
  }
  if (a.jobs < 1) throw SceneError("-j", 0, "--jobs", std::to_string(a.jobs), "an integer >= 1");
  if (a.mpi != "auto" && a.mpi != "on" && a.mpi != "off")
    throw SceneError("--mpi", 0, "--mpi", a.mpi, "auto | on | off");
  if (!std::filesystem::exists(spec.scene)) throw SceneError(a.file, 0, "scene", "no such file " + spec.scene, "an existing scene file");

  std::vector<sweep::PourJob> pours;
  const std::vector<sweep::Case> cases = sweep::expand(spec, &pours);
  if (a.list) {
    fmt::print("{} case(s), {} pour(s) of base scene {}\n", cases.size(), pours.size(), spec.scene);
    for (const auto& p : pours) {
      std::string s;
      for (const auto& x : p.sets) s += " --set " + x;
      fmt::print("pour {}:{}\n", p.name, s);
    }
    for (const auto& c : cases) {
      std::string s;
      for (const auto& x : c.sets) s += " --set " + x;
      fmt::print("{:4d} {}{}{}\n", c.index, c.name, s, c.packing_name.empty() ? "" : " (packing " + c.packing_name + ")");
    }
    return;
  }

  sweep::Options opt;
  opt.out = a.out.empty() ? "out/" + spec.name : a.out;
  opt.jobs = a.jobs;
  opt.dry_run = a.dry_run;
  opt.stop = &g_sweep_stop;
  bool use_mpi = false;
#ifdef SIEVEDEM_HAVE_MPI
  use_mpi = a.mpi == "on" || (a.mpi == "auto" && under_mpi_launcher());
  if (use_mpi) {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SINGLE, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &opt.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &opt.ranks);
    opt.barrier = [] { MPI_Barrier(MPI_COMM_WORLD); };
  }
#else
  if (a.mpi == "on") throw SceneError("--mpi", 0, "--mpi", "on: this sievedem was built without MPI (SIEVEDEM_HAVE_MPI)", "auto | off");
  if (under_mpi_launcher())
    fmt::print(stderr, "warning: started by an MPI launcher, but this sievedem has no MPI: every rank runs every case\n");
#endif
  const int rank = opt.rank;
  opt.log = [rank, &opt](const std::string& s) {
    if (opt.ranks > 1) fmt::print("[rank {}] {}\n", rank, s);
    else fmt::print("{}\n", s);
    std::fflush(stdout);
  };
  if (a.progress != "auto" && a.progress != "lines" && a.progress != "none")
    throw SceneError("command line", 0, "--progress", a.progress, "auto | lines | none");
  if (a.progress != "none") {
    opt.progress = opt.log;
    opt.heartbeat_seconds = a.heartbeat;
  }
  // Threads per case when the user has not chosen: the cores shared by the concurrent cases.
  if (!std::getenv("OMP_NUM_THREADS")) {
    int local = 1;
    if (const char* l = std::getenv("OMPI_COMM_WORLD_LOCAL_SIZE")) local = std::max(1, std::atoi(l));
    const int cores = std::max(1u, std::thread::hardware_concurrency());
    setenv("OMP_NUM_THREADS", std::to_string(std::max(1, cores / (local * a.jobs))).c_str(), 1);
  }
  g_sweep_stop = false;
  std::signal(SIGINT, on_sweep_signal);
  std::signal(SIGTERM, on_sweep_signal);

  sweep::Summary sum;
  if (a.index_only) {
    if (rank == 0) {
      std::filesystem::create_directories(opt.out);
      const io::FolderLock lock = io::FolderLock::acquire(opt.out);  // not while a sweep writes there
      std::vector<sweep::CaseResult> results;
      for (const auto& c : cases) results.push_back(sweep::analyse_case(opt.out + "/cases/" + c.name));
      sweep::write_index(opt.out, spec, cases, results);
      for (const auto& r : results) sum.failed += r.status != "complete";
      opt.log(fmt::format("index: {}/index.csv ({} case(s), {} not complete)", opt.out, cases.size(), sum.failed));
    }
  } else {
    sum = sweep::run(spec, opt);
#ifdef SIEVEDEM_HAVE_MPI
    if (use_mpi) {  // every rank's counts, for rank 0's summary line (`failed` is rank 0's count from the index)
      int local[2] = {sum.ran, sum.skipped}, total[2] = {0, 0};
      MPI_Reduce(local, total, 2, MPI_INT, MPI_SUM, 0, MPI_COMM_WORLD);
      sum.ran = total[0];
      sum.skipped = total[1];
    }
#endif
    if (rank == 0 && !a.dry_run)
      opt.log(fmt::format("sweep {}: {} case(s): {} ran now, {} already complete, {} not complete; {:.1f} s wall",
                          spec.name, sum.cases, sum.ran, sum.skipped, sum.failed, sum.wall_seconds));
  }
#ifdef SIEVEDEM_HAVE_MPI
  if (use_mpi) {
    int local_bad = sum.failed > 0 || g_sweep_stop, any_bad = 0;
    MPI_Allreduce(&local_bad, &any_bad, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    MPI_Finalize();
    if (any_bad) throw std::runtime_error("sweep: some cases are not complete (see the index)");
    return;
  }
#endif
  (void)use_mpi;
  if (g_sweep_stop) throw std::runtime_error("sweep stopped by a signal; run the same command again to resume");
  if (sum.failed > 0) throw std::runtime_error(fmt::format("sweep: {} case(s) not complete (see the index)", sum.failed));
}

}  // namespace

void register_sweep_command(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  auto* c = app.add_subcommand("sweep",
                               "run a parameter sweep: every case of a sweep file as its own run into DIR/cases/<case>/, "
                               "resuming where a killed sweep stopped; writes DIR/index.csv and DIR/index.h5");
  c->add_option("sweep", a->file, "sweep file (TOML: scene, [[axis]] key/values|range/zip, [pour] by)")->required();
  c->add_option("-o,--output", a->out, "output folder (default: out/<sweep name>)");
  c->add_option("-j,--jobs", a->jobs, "cases run at a time on this machine (per MPI rank)");
  c->add_option("--set", a->sets, "override a scene key in every case: key.path=TOML value (repeatable)");
  c->add_flag("--dry-run", a->dry_run, "print the commands the sweep would run, run nothing");
  c->add_flag("--list", a->list, "list the cases and pours and exit");
  c->add_flag("--index-only", a->index_only, "rebuild DIR/index.csv and index.h5 from what is on disk");
  c->add_option("--mpi", a->mpi, "auto (when started by mpirun) | on | off");
  c->add_option("--progress", a->progress,
                "auto | lines | none: a line per pour and case start and finish with \"k of K done, ~T left\", "
                "and a heartbeat naming the running ones (none: only failures and the summary)");
  c->add_option("--heartbeat", a->heartbeat, "seconds between heartbeat lines (0: none)")
      ->check(CLI::Range(0.0, 86400.0));
  c->callback([a] { execute_sweep(*a); });
}

}  // namespace sievedem::cli
