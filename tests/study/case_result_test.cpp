// study/case_result: a case folder's summary.json (read with nlohmann_json) and series.csv give its
// status and headline numbers; absent, interrupted and unreadable summaries are told apart.
#include "study/case_result.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "../cli/cli_test_util.hpp"

namespace sievedem::sweep {
namespace {

namespace fs = std::filesystem;

void write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

// m_t = 20 − 12 t sampled every 0.1 s up to t = 1, with mass_on_sieve = 2 kg per unit of m_t: the
// rate is 12 1/s (24 kg/s) and m_t halves at t = 10/12 s.
void write_linear_series(const fs::path& dir) {
  std::ofstream c(dir / "series.csv");
  c << "time [s],mass_holdup [1],mass_on_sieve [kg],mass_holdup_remaining [1]\n";
  for (int i = 0; i <= 10; ++i) {
    const double m = 20 - 12 * 0.1 * i;
    c << 0.1 * i << "," << m << "," << 2 * m << "," << m << "\n";
  }
}

TEST(SweepCaseResult, ReadsTheSummaryAndTheSeries) {
  testing_cli::TempDir tmp("case-result");
  const fs::path dir = tmp.path / "a";
  fs::create_directories(dir);
  write(dir / "summary.json",
        "{\n  \"wall_seconds\": 12.5,\n  \"mass_holdup_start\": 20,\n  \"mass_holdup_end\": 8,\n  \"dt\": 5e-06,\n"
        "  \"steps\": 200000,\n  \"simulated_seconds\": null,\n  \"interrupted\": \"no\"\n}\n");
  write_linear_series(dir);
  EXPECT_TRUE(case_complete(dir.string()));
  const CaseResult r = analyse_case(dir.string());
  EXPECT_EQ(r.status, "complete");
  EXPECT_EQ(r.exit_code, 0);  // complete and no sweep-exit: the run succeeded
  EXPECT_DOUBLE_EQ(r.wall_seconds, 12.5);
  EXPECT_DOUBLE_EQ(r.holdup_start, 20);
  EXPECT_DOUBLE_EQ(r.holdup_end, 8);
  EXPECT_DOUBLE_EQ(r.dt, 5e-6);
  EXPECT_DOUBLE_EQ(r.steps, 200000);
  EXPECT_TRUE(std::isnan(r.simulated_seconds));  // null: a value the run could not give
  EXPECT_NEAR(r.flow.rate, 12.0, 1e-9);
  EXPECT_NEAR(r.flow_kg_s, 24.0, 1e-9);
  EXPECT_NEAR(r.t_half, 10.0 / 12.0, 1e-9);
}

TEST(SweepCaseResult, MissingFailedInterruptedAndUnreadableSummaries) {
  testing_cli::TempDir tmp("case-status");
  const fs::path none = tmp.path / "none";
  EXPECT_FALSE(case_complete(none.string()));
  EXPECT_EQ(analyse_case(none.string()).status, "missing");
  EXPECT_EQ(analyse_case(none.string()).exit_code, -1);

  const fs::path failed = tmp.path / "failed";
  fs::create_directories(failed);
  write(failed / "sweep-exit", "3\n");
  EXPECT_EQ(analyse_case(failed.string()).status, "failed");
  EXPECT_EQ(analyse_case(failed.string()).exit_code, 3);

  const fs::path stopped = tmp.path / "stopped";
  fs::create_directories(stopped);
  write(stopped / "summary.json", "{\"interrupted\": \"yes\", \"mass_holdup_start\": 20}\n");
  write(stopped / "sweep-exit", "143\n");
  EXPECT_FALSE(case_complete(stopped.string()));
  const CaseResult s = analyse_case(stopped.string());
  EXPECT_EQ(s.status, "interrupted");
  EXPECT_EQ(s.exit_code, 143);
  EXPECT_DOUBLE_EQ(s.holdup_start, 20);

  // A summary cut short is not the run's (it writes the file whole): the case is not complete.
  const fs::path cut = tmp.path / "cut";
  fs::create_directories(cut);
  write(cut / "summary.json", "{\"wall_seconds\": 1.5, \"interrupted\": \"n");
  EXPECT_FALSE(case_complete(cut.string()));
  EXPECT_EQ(analyse_case(cut.string()).status, "missing");
}

}  // namespace
}  // namespace sievedem::sweep
