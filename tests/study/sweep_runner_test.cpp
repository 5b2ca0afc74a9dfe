// study/sweep_runner: the process pool (how many children run at once, their exit codes). The whole
// sweep, with resume and the folder locks, is run through the command in tests/cli/sweep_command_test.cpp.
#include "study/sweep_runner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "../cli/cli_test_util.hpp"

namespace sievedem::sweep {
namespace {

namespace fs = std::filesystem;
namespace t = testing_cli;

// The most intervals [start, end] open at one instant: +1 at each start, −1 at each end, an end
// counted before a start at the same instant (one child finished, then the next began).
int max_overlap(const std::vector<std::pair<long long, long long>>& intervals) {
  std::vector<std::pair<long long, int>> events;
  for (const auto& [a, b] : intervals) events.push_back({a, +1}), events.push_back({b, -1});
  std::sort(events.begin(), events.end());
  int open = 0, most = 0;
  for (const auto& e : events) most = std::max(most, open += e.second);
  return most;
}

// Each child records its start and end (ns since the epoch) around a sleep; the most children alive at
// once must be `jobs`: never more, and as many whenever enough are waiting.
TEST(SweepProcesses, RunsAtMostJobsAtATimeAndReportsExitCodes) {
  t::TempDir tmp("procs");
  const int n = 6;
  for (int jobs : {1, 2, 3}) {
    const fs::path dir = tmp.path / std::to_string(jobs);
    fs::create_directories(dir);
    std::vector<std::vector<std::string>> cmds;
    std::vector<std::string> logs;
    for (int i = 0; i < n; ++i) {
      const std::string stem = (dir / std::to_string(i)).string();
      cmds.push_back({"/bin/sh", "-c",
                      "date +%s%N > " + stem + ".start; sleep 0.3; date +%s%N > " + stem + ".end; exit " +
                          std::to_string(i)});
      logs.push_back(stem + ".log");
    }
    cmds.push_back({"/nonexistent/program"});
    logs.push_back((dir / "x.log").string());
    int calls = 0;
    const auto codes = run_processes(cmds, logs, jobs, [&](std::size_t, int) { ++calls; });
    ASSERT_EQ(codes.size(), static_cast<std::size_t>(n + 1));
    for (int i = 0; i < n; ++i) EXPECT_EQ(codes[i], i) << t::slurp(logs[i]);
    EXPECT_EQ(codes[n], 127);
    EXPECT_EQ(calls, n + 1);

    std::vector<std::pair<long long, long long>> alive;
    for (int i = 0; i < n; ++i) {
      const std::string stem = (dir / std::to_string(i)).string();
      alive.push_back({std::stoll(t::slurp(stem + ".start")), std::stoll(t::slurp(stem + ".end"))});
    }
    EXPECT_EQ(max_overlap(alive), jobs) << "children alive at once with jobs = " << jobs;
  }
}

}  // namespace
}  // namespace sievedem::sweep
