// `sievedem run | pour | shake | restart`: carry out a scene's procedure and write its outputs:
//   DIR/packing.csv (pour), DIR/run.h5 + run.h5.xdmf, DIR/series.csv, DIR/final.csv,
//   DIR/summary.json, DIR/checkpoint.h5 (every output.checkpoint_interval and on SIGINT/SIGTERM),
//   DIR/profiles_long_term.csv (with zones), DIR/holdup.png (plot, when Python is there).
#pragma once
#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "io/provenance.hpp"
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
  // Written to run.h5 /provenance and summary.json "provenance"; the run fills in scene_resolved
  // (and, for a restart, scene_file and scene_as_given from the checkpoint).
  io::Provenance provenance;
};

struct RunReport {
  std::string text;  // printed at the end (tables)
  bool interrupted = false;
};

RunReport run_scene(const Scene& scene, const RunOptions& options);

// The scene as `run` starts its shake from run.packing: the packing (its path relative to the scene
// file, made absolute in the result) read and installed as the run does, so dt and n are resolved
// for its spheres. A scene without run.packing, or one that pours, comes back unchanged. Throws
// SceneError as the run would.
Scene with_run_packing(const Scene& scene);

// The scene as run, as TOML: its text after --set with run.packing (or `packing`, when given: the
// packing a shake starts from) made absolute.
std::string resolved_scene_text(const Scene& scene, const std::string& packing = "");

// What a scene builds decides what a run reports (issue 17 item 3). With a sieve: the hold-up table
// (m_t, N_on, flow, p_w), the passages, holdup.png and the hold-up in summary.json. Without one (a
// plane floor, free space): none of these, an energy table instead; depth profiles wherever there
// are zones.
struct ReportKind {
  bool sieve = false;   // a sieve mesh
  bool floor = false;   // a plane floor and no sieve
  std::string phase;    // shaking_phase(): the progress words and summary.json's procedure
};
ReportKind report_kind(const Scene& scene);

// The printed hold-up table: every 20th of the rows and the last; its flow column (kg/s) is the
// negated least-squares slope of the remaining hold-up mass kg_per_holdup·m_t,remaining over the
// rows between printed rows (run_scene.cpp). kg_per_holdup = ρ_p·σ·A.
struct SeriesRow;
std::string holdup_table(const std::vector<SeriesRow>& rows, double kg_per_holdup);
RunReport restart_run(const std::string& checkpoint, const RunOptions& options);

}  // namespace sievedem
