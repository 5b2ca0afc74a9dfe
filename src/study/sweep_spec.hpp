// Sweep files: a sweep file names a base scene and the scene keys to vary; it expands into cases (the
// cartesian product of its axes, "zip" axes varying together) and the pours they share. Each case is
// then run as its own `sievedem run` process into DIR/cases/<case>/ (study/sweep_runner.hpp), and an
// index of every case's parameters and headline results written (study/sweep_index.hpp).
//
// Sweep file (TOML):
//
//   scene = "thesis-sieve.toml"          # base scene, relative to the sweep file
//   name = "thesis-matrix"               # optional; default the file's stem
//   set = { "run.duration" = 0.5 }       # optional: overrides applied to every case (and pour)
//   command = "run"                      # optional: run (default) | shake
//
//   [[axis]]
//   key = "material.0.friction"          # any scene key, as a --set path
//   name = "mu"                          # short name for case folder names (default: the key)
//   values = [0.03, 0.8]                 # a list of TOML values, or
//   # range = { from = 0, to = 3, step = 1 }    (inclusive of `to` within 1e-9 of a step), or
//   # range = { from = 0.0, to = 1.0, count = 5 }   (count values, both ends included)
//   # zip = "label"                      # axes with the same label vary together (equal lengths)
//
//   replicas = 5                         # optional: every case over 5 independently poured packings
//   replica_seed = 1                     # optional: their pour.seed values are replica_seed + 0 … 4
//
//   [pour]                               # optional shared packings
//   by = ["material.0.friction"]         # axis keys: one pour per distinct combination of their values
//   set = { "pour.seed" = 3 }            # optional extra overrides for the pour only
//
// A pour runs once per distinct value into DIR/packings/<label>/packing.csv (run into a temporary
// folder and renamed when done); its cases get --set run.packing="<absolute path>". A case is complete
// when DIR/cases/<case>/summary.json exists (the run writes it last, atomically) and does not say the
// run was interrupted.
#pragma once

#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace sievedem::sweep {

// One value of an axis: its TOML text (what --set gets), its number (NaN when it is not a number) and
// a file-name-safe label.
struct AxisValue {
  std::string toml;
  double number = std::numeric_limits<double>::quiet_NaN();
  std::string label;
};

struct Axis {
  std::string key;    // scene key path, e.g. "sieve.motion.alpha"
  std::string name;   // short name for case names and index columns
  std::string zip;    // non-empty: varies together with the other axes of this label
  std::vector<AxisValue> values;
  bool replica = false;  // the replica axis `replicas` adds: pour.seed, last (fastest), one pour per value
};

struct PourStep {
  std::vector<std::string> by;    // axis keys selecting the packing
  std::vector<std::string> sets;  // extra key=value overrides for the pour
};

struct Spec {
  std::string path;                // the sweep file
  std::string scene;               // base scene, absolute
  std::string name;
  std::string command = "run";     // run | shake
  std::vector<std::string> sets;   // key=value overrides for every case
  std::vector<Axis> axes;
  bool has_pour = false;
  PourStep pour;
  int replicas = 0;                // 0: no replica axis; N: each case over N pours (seeds)
};

// The most replicas of one case: a replica is a whole pour and run, and 1000 already resolves a rate to
// 1/√1000 of its run-to-run spread.
inline constexpr int kMaxReplicas = 1000;

struct Case {
  int index = 0;
  std::string name;                            // folder name under DIR/cases/
  std::vector<std::pair<std::string, AxisValue>> params;  // axis name → value, in axis order
  std::vector<std::string> sets;               // every --set of this case (spec sets, then axes)
  int packing = -1;                            // index into the pour jobs, or -1
  std::string packing_name;                    // its folder under DIR/packings/, or empty
  int replica = -1;                            // 0 … replicas-1 with `replicas`, else -1
};

struct PourJob {
  std::string name;                // folder name under DIR/packings/
  std::vector<std::string> sets;   // spec sets, the `by` axis values, then pour.set
};

// The most cases one sweep may expand into (the product of its axes' lengths, a zip group counted once;
// also the most values of one axis). Beyond it the sweep file is refused before anything expands: a
// million-value range would take minutes and gigabytes before the first case ran.
inline constexpr int kMaxCases = 100000;

// Reads a sweep file; throws SceneError (exit 2) naming the file, the line where known, the key, the
// value found and what is allowed, on any error: unknown keys, a range with a non-finite from, to or
// step, a count or a product of the axes beyond kMaxCases.
Spec load_spec(const std::string& path);
Spec parse_spec(const std::string& text, const std::string& name, const std::string& base_dir);

// Renders a TOML value the way --set parses it back (floats keep a '.' or an exponent).
std::string format_number(double x);

// Cases in row-major order of the axes (the last axis, or zip group, varies fastest); the pour jobs
// they need come back in `pours` (one per distinct combination of the `by` values, first-use order).
std::vector<Case> expand(const Spec& spec, std::vector<PourJob>* pours = nullptr);

// Reads the base scene with every case's and every pour's overrides, as each case would, and throws
// SceneError naming the sweep file, the case (or pour) and the scene's own refusal (key, value, allowed
// range) for the first that is refused. run() calls it before it creates any folder.
void validate(const Spec& spec, const std::vector<Case>& cases, const std::vector<PourJob>& pours);

}  // namespace sievedem::sweep
