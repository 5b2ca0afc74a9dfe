// Writes checkpoint seeds for the fuzz corpora into DIR/checkpoint and DIR/sealed (the same files
// without their 512-byte user block): a real one (the thesis bed after a few steps of shaking, with
// contact histories and monitor state) and small synthetic ones (empty, one of each kind of entry);
// and run-file seeds into DIR/run: a small run file compare reads (the thesis scene, 3 zones, 4 rows),
// sealed, unsealed (a NUL user block, as a killed run leaves it) and without profiles.
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "procedure/run_outputs.hpp"
#include "io/checkpoint.hpp"
#include "io/run_file.hpp"
#include "procedure/checkpointing.hpp"
#include "procedure/packing.hpp"
#include "run/simulation.hpp"

using namespace sievedem;

int main(int argc, char** argv) {
  if (argc != 2) {
    fmt::print(stderr, "usage: fuzz_make_seeds DIR\n");
    return 2;
  }
  namespace fs = std::filesystem;
  const fs::path dir = argv[1];
  fs::create_directories(dir / "checkpoint");
  fs::create_directories(dir / "sealed");
  std::vector<std::pair<std::string, io::Checkpoint>> seeds;

  Scene sc = load_scene(std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/thesis-sieve.toml");
  install_packing(sc, read_packing(std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/thesis-sieve-packing.csv", sc, 0));
  Simulation sim(sc);
  SieveMonitor mon(sc, 0.01, sc.model.sieve->area(), 1e-4);
  sim.run_until(2e-4, 1e-4, &mon);
  seeds.emplace_back("thesis-bed", make_checkpoint(sim, mon));

  seeds.emplace_back("empty", io::Checkpoint{});
  io::Checkpoint small;
  small.real["state"] = {0.0, 1.0, -2.5, 1e-300};
  small.integer["id"] = {0, 1, -7};
  small.text["scene"] = "[run]\nduration = 1.0\n";
  small.scalar["time"] = 0.25;
  seeds.emplace_back("small", small);

  for (const auto& [name, c] : seeds) {
    const fs::path p = dir / "checkpoint" / (name + ".h5");
    io::write_checkpoint(p.string(), c);
    std::ifstream in(p, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(dir / "sealed" / (name + ".hdf5"), std::ios::binary)
        << bytes.substr(io::detail::kCheckpointUserBlock);
  }
  fmt::print("wrote {} checkpoint seeds to {}\n", seeds.size(), dir.string());

  fs::create_directories(dir / "run");
  const std::vector<io::Column> series{{"time", "s"}, {"floor_y", "m"}, {"mass_holdup_remaining", "1"}};
  const std::vector<io::Column> fields{{"solid_fraction", "1"}, {"velocity_y", "m/s"}, {"granular_temperature", "m^2/s^2"}};
  for (const bool profiles : {true, false}) {
    const fs::path p = dir / "run" / (profiles ? "small.h5" : "no-profiles.h5");
    io::RunFile run(p.string(), sc.text, series);
    if (profiles) run.define_profiles({0.0, 0.01, 0.02}, {0.01, 0.02, 0.03}, fields);
    for (int k = 0; k < 4; ++k) {
      run.append_series({0.01 * k, 1e-4 * k, 20.0 - 0.5 * k});
      if (profiles) run.append_profiles(0.01 * k, {{0.5, 0.3, 0.0}, {-0.01, 0.02, 0.0}, {1e-4, 2e-4, 0.0}});
    }
    run.close();
  }
  std::ifstream in(dir / "run" / "small.h5", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::fill(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(io::kSealUserBlock), '\0');
  std::ofstream(dir / "run" / "unsealed.h5", std::ios::binary) << bytes;
  fmt::print("wrote 3 run-file seeds to {}\n", (dir / "run").string());
  return 0;
}
