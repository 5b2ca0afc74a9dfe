// Scene files (TOML): what exists and how to run it. Every key is checked for type, unit range
// and consistency when the scene is read; unknown keys are refused with the nearest valid name.
#pragma once
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "integrate/integrator_settings.hpp"
#include "model/model.hpp"
#include "neighbor/rebuild_rule.hpp"
#include "run/simulation.hpp"

namespace sievedem {

struct OutputSettings {
  double interval = 0;             // s, diagnostics and series (dtout); 0 = duration/100
  double checkpoint_interval = 0;  // s (dtdump); 0 = none
  double snapshot_interval = 0;    // s; 0 = first and last only
  int zones = 0;                   // y-zones for depth profiles; 0 = none
  double zone_height = 0;          // m; 0 = one diameter
  int samples_per_interval = 50;   // profile samples per output interval
  std::string progress = "auto";   // auto | bar | lines | none
};

struct PourSettings {
  int count = 0;
  double diameter = 0;     // m
  int material = 0;
  uint64_t seed = 1;
  double aperture = 0;     // S2 while pouring, m (< diameter)
  double height = 0;       // m, top of the insertion region; 0 = from the count and a loose fraction
  double kinetic_energy_threshold = 0;  // J per particle; 0 = 1e-6·m g d
  double max_time = 0;     // s; 0 = 2 s
  double growth_time = 0;  // s, radius growth (Findrad); 0 = 0.02 s
};

// A scene: what a simulation is made of (SimulationSetup: path, model, particles, state, integrator,
// neighbour and watchdog settings; [watchdog] max_overlap and max_energy_rise fill the last) and
// the procedure and outputs that run it.
struct Scene : SimulationSetup {
  std::string text;        // scene TOML as run (after --set), for the output files
  OutputSettings output;
  double duration = 0;     // s
  std::optional<PourSettings> pour;
  bool shake = false;      // [run] procedure includes shaking
  std::string packing;     // [run] packing: a packing file to start the shake from
  std::optional<double> shake_aperture;  // S2 for shaking when the pour used another
  std::vector<std::string> notes;  // derived values worth printing (db2 from S2, dt and n, ...)
  // Where each key was given, for checks made after reading (the time step, the output intervals,
  // the periodic box, the floor motion): key path -> (file, or "--set key" for an override; line, 0
  // for none). Every key but those of [[particle]] entries.
  std::map<std::string, std::pair<std::string, int>> key_lines;
  std::map<std::string, double> motion_parameters;  // "sieve.motion.alpha", ".gamma" as given, for messages
};

// Limits on a scene's text, checked (with the strings and comments skipped) before the TOML parser
// sees it, so that no input can exhaust the parser's stack or time: a scene file (or a --set value)
// of at most kMaxSceneBytes, arrays and inline tables nested at most kMaxNesting deep, a key (or
// table header) of at most kMaxKeyParts dotted parts and kMaxKeyLength characters.
inline constexpr std::size_t kMaxSceneBytes = std::size_t(16) << 20;  // 16 MiB: ~200 000 [[particle]] tables
inline constexpr int kMaxNesting = 32;
inline constexpr int kMaxKeyParts = 32;
inline constexpr std::size_t kMaxKeyLength = 256;

// Refuses (SceneError naming `file`, the line and the limit) a text beyond the limits above.
void check_toml_limits(const std::string& text, const std::string& file, const std::string& key);
// Refuses (SceneError naming `file`, the line and the column) text that is not UTF-8 or holds control
// characters other than tab, LF and CR (TOML 1.0; toml11 3.7 reads past its buffer on invalid UTF-8).
void check_toml_text(const std::string& text, const std::string& file, const std::string& key);

// The text of a TOML file (scene or sweep): refused (SceneError naming path, `allowed` saying what
// is expected) unless a regular file of at most kMaxSceneBytes read without error; never opens a FIFO.
std::string read_toml_file(const std::string& path, const std::string& allowed);

// Reads and validates a scene; `sets` are "key.path=value" overrides (value in TOML syntax).
Scene load_scene(const std::string& path, const std::vector<std::string>& sets = {});
Scene parse_scene(const std::string& text, const std::string& name,
                  const std::vector<std::string>& sets = {});

// Resolves dt and n of a fixed step from the particles present (called again once a pour has
// created them). Throws SceneError when dt exceeds the stability bound.
void resolve_time_step(Scene& scene);

// Refuses (SceneError naming `source` and the particle id) a starting state with a centre outside the
// box on a bounded non-periodic axis, or spheres overlapping each other, a wall or a sieve bump by
// more than kMaxStartOverlap of the smaller diameter. For a packing installed into a scene.
void check_start(const Scene& scene, const std::string& source);

// The bytes a run of the scene with `particles` spheres will write (run.h5 snapshots and series,
// series.csv), estimated from the output intervals and the duration; and, when that exceeds
// kLargeOutputBytes, a warning naming the estimate and the key to change ("" otherwise).
inline constexpr double kLargeOutputBytes = 1e9;
double estimate_output_bytes(const Scene& scene, std::size_t particles);
std::string output_size_warning(const Scene& scene, std::size_t particles);

// A human-readable account of what the scene builds (for `sievedem info`).
std::string describe(const Scene& scene);

// The nearest of `valid` to `key` by edit distance, or "" when none is close.
std::string nearest_name(const std::string& key, const std::vector<std::string>& valid);

}  // namespace sievedem
