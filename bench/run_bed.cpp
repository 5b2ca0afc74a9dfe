// The sievedem side of bench/vs-lammps: runs a scene from a packing for a number of fixed steps
// and prints what the comparison needs, one "key value" per line:
//   particles, steps, loop_wall_s, loop_cpu_s (process CPU time of the loop), particle_steps_per_s
//   (wall and CPU), pairs and contacts per particle, bytes_per_particle (resident memory the run
//   added over the program before the scene, divided by N), threads, mean_height_m.
// The loop is Simulation::run_until (force evaluation, integration, neighbour upkeep, the
// numerical watchdog and the removal of passed spheres), without diagnostics or output files.
//   sievedem_bench_run SCENE [--from PACKING] --steps N [--threads T] [--set key=value ...]
// (without --from, the scene's run.packing).
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>

#include "scene/scene.hpp"
#include "procedure/packing.hpp"
#include "run/simulation.hpp"

#if defined(SIEVEDEM_HAVE_OPENMP)
#include <omp.h>
#endif

namespace {

double resident_bytes() {
  std::ifstream in("/proc/self/statm");
  long pages_total = 0, pages_resident = 0;
  in >> pages_total >> pages_resident;
  return static_cast<double>(pages_resident) * 4096.0;
}

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace sievedem;
  std::string scene_path, packing_path;
  long steps = 1000;
  int threads = 0;
  std::vector<std::string> sets;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    auto next = [&]() -> std::string {
      if (a + 1 >= argc) throw std::runtime_error(arg + " needs a value");
      return argv[++a];
    };
    if (arg == "--from") packing_path = next();
    else if (arg == "--steps") steps = std::stol(next());
    else if (arg == "--threads") threads = std::stoi(next());
    else if (arg == "--set") sets.push_back(next());
    else if (scene_path.empty()) scene_path = arg;
    else {
      std::fprintf(stderr, "usage: sievedem_bench_run SCENE --from PACKING --steps N [--threads T] [--set k=v]\n");
      return 2;
    }
  }
  try {
    const double rss0 = resident_bytes();
    Scene sc = load_scene(scene_path, sets);
    if (packing_path.empty() && !sc.packing.empty()) {  // run.packing is relative to the scene file
      const std::size_t slash = scene_path.find_last_of('/');
      packing_path = (slash == std::string::npos ? std::string() : scene_path.substr(0, slash + 1)) + sc.packing;
    }
    if (!packing_path.empty()) install_packing(sc, read_packing(packing_path, sc, 0));
    Simulation sim(sc);
    if (threads > 0) {
      // The kicks and drifts of a bed over 20000 spheres take OpenMP's default team: without
      // this a 1-thread run of the 13 x 13 bed used 1.6 CPU s per wall second (a second
      // thread kicking and then spinning).
#if defined(SIEVEDEM_HAVE_OPENMP)
      omp_set_num_threads(threads);
#endif
      sim.dynamics().set_threads(threads);
      sim.dynamics().rebuild_neighbors(sim.state(), sim.time());
    }
    const std::size_t n = sim.state().size();
    const double t_end = sim.time() + steps * sim.dt();
    const double cpu0 = cpu_seconds();
    const auto wall0 = std::chrono::steady_clock::now();
    sim.run_until(t_end, 0.0, nullptr);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    const double cpu = cpu_seconds() - cpu0;
    const long done = sim.integrator().counters().steps;
    EvaluationStats st;
    Forces f;
    sim.dynamics().evaluate(sim.time(), sim.time(), 0.0, sim.state(), f, &st);
    double mean_y = 0;
    for (std::size_t i = 0; i < sim.state().size(); ++i) mean_y += sim.state().pos()(1, i);
    mean_y /= std::max<std::size_t>(1, sim.state().size());
    fmt::print("particles {}\nsteps {}\nthreads {}\nloop_wall_s {:.6g}\nloop_cpu_s {:.6g}\n", n, done,
               sim.dynamics().threads(), wall, cpu);
    fmt::print("particle_steps_per_s_wall {:.6g}\nparticle_steps_per_s_cpu {:.6g}\n", n * double(done) / wall,
               n * double(done) / cpu);
    fmt::print("pairs_per_particle {:.4g}\ncontacts_per_particle {:.4g}\nrebuilds {}\n",
               double(sim.dynamics().pairs().size()) / n, double(st.contacts) / n, sim.dynamics().rebuilds());
    fmt::print("bytes_per_particle {:.0f}\nmean_height_m {:.6g}\n", (resident_bytes() - rss0) / n, mean_y);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sievedem_bench_run: %s\n", e.what());
    return 1;
  }
  return 0;
}
