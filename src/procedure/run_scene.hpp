// `sievedem run | pour | shake | restart`: carry out a scene's procedure and write its outputs:
//   DIR/packing.csv (pour), DIR/run.h5 + run.h5.xdmf, DIR/series.csv, DIR/final.csv,
//   DIR/summary.json, DIR/checkpoint.h5 (every output.checkpoint_interval and on SIGINT/SIGTERM),
//   DIR/profiles_long_term.csv (with zones), DIR/holdup.png (plot, when Python is there).
#pragma once
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "scene/scene.hpp"

namespace sievedem {

struct RunOptions {
  std::string output_dir;
  std::function<void()> prepare_output;  // creates the folder; called only once input is valid
  // phase label, fraction done (negative: a new phase starts; NaN: a phase of unknown length), detail
  std::function<void(const std::string&, double, const std::string&)> progress;
  std::string packing;             // start the shake from this packing (overrides the scene)
  bool pour_only = false;          // `sievedem pour`
  bool shake_only = false;         // `sievedem shake`
  std::vector<std::string> restart_sets;  // `sievedem restart --set run.duration=...`
  const std::atomic<bool>* stop = nullptr;  // set by SIGINT/SIGTERM
  bool plot = true;
};

struct RunReport {
  std::string text;  // printed at the end (tables)
  bool interrupted = false;
};

RunReport run_scene(const Scene& scene, const RunOptions& options);

// The printed hold-up table: every 20th of the rows and the last; its flow column (kg/s) is the
// negated least-squares slope of the remaining hold-up mass kg_per_holdup·m_t,remaining over the
// rows between printed rows (run_scene.cpp). kg_per_holdup = ρ_p·σ·A.
struct SeriesRow;
std::string holdup_table(const std::vector<SeriesRow>& rows, double kg_per_holdup);
RunReport restart_run(const std::string& checkpoint, const RunOptions& options);

}  // namespace sievedem
