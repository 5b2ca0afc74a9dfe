// Parameter sweeps: a sweep file names a base scene and the scene keys to vary; the sweep expands them
// into cases (the cartesian product of its axes, "zip" axes varying together), runs each case as its own
// `sievedem run` process into DIR/cases/<case>/, skips the cases already complete there (so a killed
// sweep resumes), and writes one index of every case's parameters and headline results
// (DIR/index.csv and DIR/index.h5).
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
//   [pour]                               # optional shared packings
//   by = ["material.0.friction"]         # axis keys: one pour per distinct combination of their values
//   set = { "pour.seed" = 3 }            # optional extra overrides for the pour only
//
// A pour runs once per distinct value into DIR/packings/<label>/packing.csv (run into a temporary
// folder and renamed when done); its cases get --set run.packing="<absolute path>". A case is complete
// when DIR/cases/<case>/summary.json exists (the run writes it last, atomically) and does not say the
// run was interrupted.
#pragma once

#include <cmath>
#include <functional>
#include <limits>
#include <string>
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
};

struct Case {
  int index = 0;
  std::string name;                            // folder name under DIR/cases/
  std::vector<std::pair<std::string, AxisValue>> params;  // axis name → value, in axis order
  std::vector<std::string> sets;               // every --set of this case (spec sets, then axes)
  int packing = -1;                            // index into the pour jobs, or -1
  std::string packing_name;                    // its folder under DIR/packings/, or empty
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

// Headline numbers of one finished case, from its summary.json and series.csv.
struct FlowFit {
  double rate = std::numeric_limits<double>::quiet_NaN();  // −d m_t/dt over the window, 1/s
  double t0 = std::numeric_limits<double>::quiet_NaN();    // window, s
  double t1 = std::numeric_limits<double>::quiet_NaN();
  int samples = 0;
};

// The flow rate of the first, nearly linear region (the thesis's hold-up falling from m_t to m_t/2,
// Figure A3.4d): the least-squares slope of the remaining hold-up m(t) (series column
// mass_holdup_remaining) against t over the samples from the first one (t0) to the first sample at
// which m ≤ m(t0)/2, both included (at least two samples), or over the whole series when m never falls
// that far (then it is the mean sieving rate of a short run); rate = −slope. With no drop at all the
// rate is 0; with fewer than 2 samples it is NaN.
FlowFit linear_region_rate(const std::vector<double>& t, const std::vector<double>& m);

// The same slope over the first half of the run's own drop: up to the first sample at which m has fallen
// by half of m(t0) − m(t_end). Equal to linear_region_rate for a run that empties the sieve; in a short
// run it is dominated by the first moments (the spheres resting in the apertures drop when the mesh
// opens from the pouring aperture to S2).
FlowFit half_drop_rate(const std::vector<double>& t, const std::vector<double>& m);

// First time at which m(t) ≤ fraction·m(t0), interpolated linearly between samples; NaN if never.
double time_to_fraction(const std::vector<double>& t, const std::vector<double>& m, double fraction);

struct CaseResult {
  std::string status = "missing";   // complete | failed | interrupted | missing
  int exit_code = -1;               // of the last attempt, -1 when not known
  double holdup_start = std::numeric_limits<double>::quiet_NaN();
  double holdup_end = std::numeric_limits<double>::quiet_NaN();
  FlowFit flow;                     // on the m_t scale, 1/s (linear_region_rate)
  double flow_half_drop = std::numeric_limits<double>::quiet_NaN();  // half_drop_rate, 1/s
  double flow_kg_s = std::numeric_limits<double>::quiet_NaN();  // the same rate in kg/s
  double t_half = std::numeric_limits<double>::quiet_NaN();     // s, hold-up halved
  double wall_seconds = std::numeric_limits<double>::quiet_NaN();
  double simulated_seconds = std::numeric_limits<double>::quiet_NaN();
  double steps = std::numeric_limits<double>::quiet_NaN();
  double dt = std::numeric_limits<double>::quiet_NaN();
};

// True when dir/summary.json exists and does not report an interrupted run.
bool case_complete(const std::string& dir);
CaseResult analyse_case(const std::string& dir);

// DIR/index.csv and DIR/index.h5 (group /cases, one dataset per column).
void write_index(const std::string& out, const Spec& spec, const std::vector<Case>& cases,
                 const std::vector<CaseResult>& results);

struct Options {
  std::string out;                  // DIR
  std::string binary;               // the sievedem executable (default /proc/self/exe)
  int jobs = 1;                     // concurrent processes on this rank
  int rank = 0, ranks = 1;          // cases i with i % ranks == rank run here
  bool dry_run = false;             // print the commands, run nothing
  std::vector<std::string> extra_args;  // appended to every case's command line
  std::function<void()> barrier;    // called after this rank's cases, before rank 0 writes the index
  std::function<void(const std::string&)> log;  // progress lines
  const volatile bool* stop = nullptr;          // set by a signal: start no new process
};

struct Summary {
  int cases = 0, skipped = 0, ran = 0, failed = 0;
  double wall_seconds = 0;
};

// Validates every case (validate()), then runs the pours then the cases of this rank, `jobs` at a time;
// rank 0 then writes the index.
Summary run(const Spec& spec, const Options& opt);

// Runs the argument vectors (argv[0] the program), at most `jobs` at a time, each with stdout and
// stderr to its log file; returns the exit codes (128+signal when killed; 127 when it cannot start).
std::vector<int> run_processes(const std::vector<std::vector<std::string>>& commands,
                               const std::vector<std::string>& logs, int jobs,
                               const std::function<void(std::size_t, int)>& on_exit = {},
                               const volatile bool* stop = nullptr);

}  // namespace sievedem::sweep
