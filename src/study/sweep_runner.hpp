// Running a sweep: the pours and then the cases of a sweep as `sievedem` child processes, `jobs` at a
// time on this rank (cases i with i % ranks == rank, the MPI spread), into DIR/packings/<pour>/ and
// DIR/cases/<case>/; complete cases (study/case_result) are skipped, so that a killed sweep resumes,
// but only when they were run with the same settings (recorded in each folder's sweep-recipe.txt).
// Rank 0 then writes the index (study/sweep_index).
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "study/sweep_spec.hpp"

namespace sievedem::sweep {

struct Options {
  std::string out;                  // DIR
  std::string binary;               // the sievedem executable (default /proc/self/exe)
  int jobs = 1;                     // concurrent processes on this rank
  int rank = 0, ranks = 1;          // cases i with i % ranks == rank run here
  bool dry_run = false;             // print the commands, run nothing
  std::vector<std::string> extra_args;  // appended to every case's command line
  std::function<void()> barrier;    // called after this rank's cases, before rank 0 writes the index
  std::function<void(const std::string&)> log;  // what happened: pours and cases that failed, the index
  // Progress lines (none when unset): a line per pour and case start and finish with the overall
  // "case k of K, ~T left" (T from the finished cases' mean wall time), and every heartbeat_seconds
  // a line naming the running processes and how long each has run.
  std::function<void(const std::string&)> progress;
  double heartbeat_seconds = 30;
  const volatile bool* stop = nullptr;          // set by a signal: start no new process
};

// "~T left" of a sweep: the remaining processes at the finished ones' mean wall time, `jobs` at a
// time; "" before any has finished (no estimate).
std::string eta_text(std::size_t finished, std::size_t total, double wall_seconds, int jobs);

struct Summary {
  int cases = 0, skipped = 0, ran = 0, failed = 0;
  double wall_seconds = 0;
};

// Validates every case (validate()), then runs the pours then the cases of this rank, `jobs` at a time;
// rank 0 then writes the index.
Summary run(const Spec& spec, const Options& opt);

// Runs the argument vectors (argv[0] the program), at most `jobs` at a time, each with stdout and
// stderr to its log file; returns the exit codes (128+signal when killed; 127 when it cannot start).
// on_start(i) is called when command i starts, on_idle() between polls (every 20 ms or so).
std::vector<int> run_processes(const std::vector<std::vector<std::string>>& commands,
                               const std::vector<std::string>& logs, int jobs,
                               const std::function<void(std::size_t, int)>& on_exit = {},
                               const volatile bool* stop = nullptr,
                               const std::function<void(std::size_t)>& on_start = {},
                               const std::function<void()>& on_idle = {});

}  // namespace sievedem::sweep
