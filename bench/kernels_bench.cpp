// Google Benchmark kernels: the force loop (Walton/Walton–Braun and hooke/history on the thesis
// bed, 611 spheres on the 4 × 4 sieve, and on a 4 × 4 tiling of it, 9776 spheres), the neighbour build, and
// the two tangential laws alone: one contact stepped again and again (each call waits for the
// previous one's history: the latency of one contact) and 4096 independent contacts with random
// normals and slips, a third of them reversing every 7 calls (the throughput the force loop can
// reach, where consecutive contacts do not depend on each other). Items per second = particles
// (or contacts) per second.
//   build-perf/sievedem_bench_kernels [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "contact/contact_law.hpp"
#include "scene/scene.hpp"
#include "procedure/packing.hpp"
#include "run/simulation.hpp"

namespace sievedem {
namespace {

const std::string kSource = SIEVEDEM_SOURCE_DIR;

// The thesis bed on its closed pouring mesh (nothing passes), with Walton's laws (the thesis
// scene, n = 25) or the peers' (bench/thesis-bed-hooke.toml, the same dt).
Scene bed(bool hooke, int tiles) {
  Scene sc = hooke ? load_scene(kSource + "/bench/thesis-bed-hooke.toml")
                   : load_scene(kSource + "/scenes/thesis-sieve.toml", {"sieve.aperture=0.009"});
  Packing pk = read_packing(kSource + "/scenes/thesis-sieve-packing.csv", sc, 0);
  if (tiles > 1) {
    Packing big;
    const double cell = sc.model.sieve->cell_x();
    big.state = State(pk.state.size() * tiles * tiles);
    std::size_t k = 0;
    for (int a = 0; a < tiles; ++a)
      for (int c = 0; c < tiles; ++c)
        for (std::size_t i = 0; i < pk.state.size(); ++i, ++k) {
          big.particles.add(static_cast<int64_t>(k), 0, 2 * pk.particles.radius[i], sc.model.materials[0].density);
          big.state.pos().col(k) = pk.state.pos().col(i) + Vec3(a * cell, 0, c * cell);
          big.state.vel().col(k) = pk.state.vel().col(i);
          big.state.omega().col(k) = pk.state.omega().col(i);
        }
    sc.model.sieve->apertures *= tiles;
    sc.model.box.hi[0] *= tiles;
    sc.model.box.hi[2] *= tiles;
    pk = big;
  }
  install_packing(sc, pk);
  return sc;
}

void force_loop(benchmark::State& state, bool hooke, int tiles) {
  Simulation sim(bed(hooke, tiles));
  sim.dynamics().set_threads(1);
  sim.dynamics().rebuild_neighbors(sim.state(), 0.0);
  Forces f;
  EvaluationStats st;
  for (auto _ : state) {
    sim.dynamics().evaluate(0.0, 0.0, 1e-9, sim.state(), f, &st);
    benchmark::DoNotOptimize(f.force.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(sim.state().size()));
  state.counters["contacts"] = st.contacts;
}
void BM_ForceLoop_WaltonBraun(benchmark::State& s) { force_loop(s, false, static_cast<int>(s.range(0))); }
void BM_ForceLoop_HookeHistory(benchmark::State& s) { force_loop(s, true, static_cast<int>(s.range(0))); }
BENCHMARK(BM_ForceLoop_WaltonBraun)->Arg(1)->Arg(4)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ForceLoop_HookeHistory)->Arg(1)->Arg(4)->Unit(benchmark::kMicrosecond);

void BM_NeighborBuild(benchmark::State& state) {
  Simulation sim(bed(true, static_cast<int>(state.range(0))));
  sim.dynamics().set_threads(1);
  for (auto _ : state) sim.dynamics().rebuild_neighbors(sim.state(), 0.0);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(sim.state().size()));
  state.counters["pairs"] = static_cast<double>(sim.dynamics().pairs().size());
}
BENCHMARK(BM_NeighborBuild)->Arg(1)->Arg(4)->Unit(benchmark::kMicrosecond);

// One loaded contact sliding back and forth (the cube root's branch, reversals, the cap).
void BM_WaltonBraunContact(benchmark::State& state) {
  const WaltonBraunLaw law{0.773 * 1.55e5, 0.8};
  TangentialHistory h;
  const Vec3 n = Vec3::UnitY();
  long k = 0;
  for (auto _ : state) {
    const Vec3 ds((k++ / 50) % 2 ? -1e-7 : 1e-7, 0, 3e-8);
    benchmark::DoNotOptimize(walton_braun(law, 1.0, n, ds, h));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_WaltonBraunContact);

void BM_ShearHistoryContact(benchmark::State& state) {
  TangentialHistory h;
  const Vec3 n = Vec3::UnitY();
  long k = 0;
  for (auto _ : state) {
    const Vec3 v((k++ / 50) % 2 ? -0.02 : 0.02, 0, 0.006);
    benchmark::DoNotOptimize(shear_history(0.2857 * 1.55e5, 0.3, 0.8, n, v, 5e-6, h));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ShearHistoryContact);

// 4096 independent contacts (histories of their own), random unit normals and slips of 1e-7 m
// (about the thesis bed's per-step slip), normal forces 0.5–1 N; a third of the contacts reverse
// their slip every 7 calls, the rest every 50, so that sticking, sliding and reversals mix.
struct ManyContacts {
  static constexpr int kCount = 4096;
  std::vector<TangentialHistory> h = std::vector<TangentialHistory>(kCount);
  std::vector<Vec3> n, ds;
  std::vector<double> normal_force;
  std::vector<uint8_t> fast;
  ManyContacts() {
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-1, 1);
    for (int k = 0; k < kCount; ++k) {
      n.push_back(Vec3(u(rng), u(rng), u(rng)).normalized());
      ds.push_back(1e-7 * Vec3(u(rng), u(rng), u(rng)));
      normal_force.push_back(0.75 + 0.25 * u(rng));
      fast.push_back(k % 3 == 0);
    }
  }
  Vec3 slip(int k, long call) const { return ((call / (fast[k] ? 7 : 50)) % 2 ? -1.0 : 1.0) * ds[k]; }
};

void BM_WaltonBraunContacts(benchmark::State& state) {
  const WaltonBraunLaw law{0.773 * 1.55e5, 0.8};
  ManyContacts c;
  long call = 0;
  for (auto _ : state) {
    for (int k = 0; k < ManyContacts::kCount; ++k)
      benchmark::DoNotOptimize(walton_braun(law, c.normal_force[k], c.n[k], c.slip(k, call), c.h[k]));
    ++call;
  }
  state.SetItemsProcessed(state.iterations() * ManyContacts::kCount);
}
BENCHMARK(BM_WaltonBraunContacts);

void BM_ShearHistoryContacts(benchmark::State& state) {
  ManyContacts c;
  long call = 0;
  for (auto _ : state) {
    // v = ΔS/dt with dt = 5e-6 s: the same slips as a velocity.
    for (int k = 0; k < ManyContacts::kCount; ++k)
      benchmark::DoNotOptimize(shear_history(0.2857 * 1.55e5, 0.3, 0.8 * c.normal_force[k], c.n[k],
                                             c.slip(k, call) / 5e-6, 5e-6, c.h[k]));
    ++call;
  }
  state.SetItemsProcessed(state.iterations() * ManyContacts::kCount);
}
BENCHMARK(BM_ShearHistoryContacts);

}  // namespace
}  // namespace sievedem

BENCHMARK_MAIN();
