// The command line's first contact (issue 17 items 2 and 6): `theory fit` reads a run's series.csv
// with its defaults, a wrong column is bad input (exit 2); `--version`; a word that names no command.
#include <gtest/gtest.h>

#include "cli_test_util.hpp"

namespace sievedem::testing_cli {
namespace {

TEST(CommandLine, TheoryFitReadsARunsSeriesWithItsDefaultColumns) {
  TempDir tmp("fit-defaults");
  const fs::path out = tmp.path / "o";
  Result r = run_cli("run '" + source("scenes/thesis-sieve.toml") + "' -o '" + out.string() +
                         "' --set run.duration=0.02 --set output.interval=0.002 --progress none --no-plot",
                     tmp.path);
  ASSERT_EQ(r.rc, 0) << r.err;
  // The defaults were "time" and "m_t", which no file this program writes has.
  r = run_cli("theory fit '" + (out / "series.csv").string() + "' --law standish", tmp.path);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("mass_holdup_remaining [1] vs time [s]"), std::string::npos) << r.out;
  // A column the file lacks is bad input: exit 2 (it was 1), naming the file, line and columns.
  r = run_cli("theory fit '" + (out / "series.csv").string() + "' --law standish --y m_t", tmp.path);
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("series.csv:1: no column 'm_t'"), std::string::npos) << r.err;
}

TEST(CommandLine, VersionAndAnUnknownCommand) {
  TempDir tmp("version");
  Result r = run_cli("--version", tmp.path);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.out.rfind("sievedem ", 0), 0u) << r.out;
  // "A subcommand is required" answered a misspelt command, as if none had been given.
  r = run_cli("bogus", tmp.path);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("'bogus' is not a sievedem command"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("run, pour, shake, restart"), std::string::npos) << r.err;
  // No command at all, and the same one level down: `theory` alone or misspelt listed nothing.
  r = run_cli("", tmp.path);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("sievedem needs a command: run, pour"), std::string::npos) << r.err;
  r = run_cli("theory", tmp.path);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("sievedem theory needs a command: vibration, table-3.1, flux, tstar, fit"), std::string::npos)
      << r.err;
  r = run_cli("theory tsar", tmp.path);
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("'tsar' is not a sievedem theory command; the commands: vibration"), std::string::npos) << r.err;
  // What still reaches CLI11: options, and the leaf commands' own arguments.
  r = run_cli("theory --help", tmp.path);
  EXPECT_EQ(r.rc, 0) << r.err;
  r = run_cli("theory tstar --s2 0.0108", tmp.path);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("r[1]"), std::string::npos) << r.out;  // dimensionless is [1], not [-]
}

// The help shows defaults (always_capture_default) but not where there is none: a required option
// read "--T FLOAT=0 REQUIRED", the unset sentinels "--r FLOAT=0" and "--zone INT:NONNEGATIVE=-1",
// an empty list "--set TEXT=[]".
TEST(CommandLine, HelpShowsOnlyRealDefaults) {
  TempDir tmp("help-defaults");
  Result r = run_cli("theory flux --help", tmp.path);
  ASSERT_EQ(r.rc, 0) << r.err;
  for (const char* shown_before : {"--T FLOAT=0", "--nu FLOAT=0", "--r FLOAT=0", "--delta FLOAT=0", "--s2 FLOAT=0"})
    EXPECT_EQ(r.out.find(shown_before), std::string::npos) << shown_before << "\n" << r.out;
  EXPECT_NE(r.out.find("--sigma FLOAT=0.01"), std::string::npos) << r.out;  // a real default stays
  EXPECT_NE(r.out.find("--pitch FLOAT=0.01"), std::string::npos) << r.out;
  r = run_cli("compare --help", tmp.path);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.out.find("=-1"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--window INT:POSITIVE=5"), std::string::npos) << r.out;
  r = run_cli("run --help", tmp.path);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.out.find("=[]"), std::string::npos) << r.out;
  // and the options still work as before
  r = run_cli("theory flux --T 0.01 --nu 0.5 --s2 0.0108 --vamp 0,0.38,0", tmp.path);
  EXPECT_EQ(r.rc, 0) << r.err;
  r = run_cli("theory vibration --alpha 0.5 --vn2 3 --gamma 30", tmp.path);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("122.10"), std::string::npos) << r.out;  // Table 3.1's frequency
}

}  // namespace
}  // namespace sievedem::testing_cli
