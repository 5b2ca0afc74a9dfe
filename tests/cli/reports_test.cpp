// A newcomer's first hour (issue 17 items 3, 5 and 8), on the command as a process: a run reports
// only what its scene builds (no hold-up, flow, p_w or passages without a sieve), `info` says what
// `run` will do with the dt it will use, a sweep file given as a scene is named as one, and run.h5
// and summary.json say which program, command, time and host wrote them and from which scene.
#include <gtest/gtest.h>
#include <unistd.h>

#include <ctime>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>

#include "cli_test_util.hpp"
#include "io/hdf5_util.hpp"
#include "io/provenance.hpp"
#include "io/run_file.hpp"

namespace sievedem::testing_cli {
namespace {

const std::string kQuiet = " --progress none";

nlohmann::json summary(const fs::path& dir) { return nlohmann::json::parse(slurp(dir / "summary.json")); }

// Each line of `text` once (the issue's `info` printed its "sieve:" line twice).
void expect_no_repeated_line(const std::string& text) {
  std::istringstream in(text);
  std::set<std::string> seen;
  for (std::string line; std::getline(in, line);) EXPECT_TRUE(seen.insert(line).second) << "twice: " << line << "\n" << text;
}

// ---------------------------------------------------------------------------------------------------
// Item 3: only what a scene builds is reported.

TEST(Reports, TwoSpheresInFreeSpaceReportNoHoldUpNoSieveAndNoPlot) {
  TempDir tmp("report-two");
  const fs::path out = tmp.path / "o";
  // Plotting on: holdup.png was drawn for two spheres.
  const Result r = run_cli("run '" + source("scenes/two-sphere.toml") + "' -o '" + out.string() + "'" + kQuiet, tmp.path);
  ASSERT_EQ(r.rc, 0) << r.err;
  for (const char* absent : {"hold-up", "m_t", "passed the sieve", "flow [kg/s]", "p_w", "shake", "plot:"})
    EXPECT_EQ(r.out.find(absent), std::string::npos) << absent << " in\n" << r.out;
  EXPECT_NE(r.out.find("energies:"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out / "holdup.png"));
  for (const char* kept : {"run.h5", "series.csv", "final.csv", "summary.json"}) EXPECT_TRUE(fs::exists(out / kept)) << kept;
  const auto s = summary(out);
  EXPECT_EQ(s["procedure"], "run");  // was "shake"
  EXPECT_FALSE(s.contains("mass_holdup_start"));
  EXPECT_FALSE(s.contains("mass_holdup_end"));
  // series.csv (and run.h5's /series, the same columns): no hold-up and no floor in free space.
  const std::string series = slurp(out / "series.csv");
  EXPECT_EQ(series.substr(0, series.find('\n')),
            "time [s],kinetic_energy [J],rotational_energy [J],elastic_energy [J],particles_remaining [1]");
}

TEST(Reports, APlaneFloorReportsItsProfilesAndNoSieveFlow) {
  TempDir tmp("report-floor");
  const fs::path out = tmp.path / "o";
  // Case 1 (plane floor) cut short: a pour of 12 spheres (a column that falls within 0.05 s).
  const Result r = run_cli("run '" + source("scenes/thesis-case1-profiles.toml") + "' -o '" + out.string() +
                               "' --set pour.count=12 --set pour.max_time=0.05 --set run.duration=0.01"
                               " --set output.interval=0.002 --no-plot" + kQuiet,
                           tmp.path);
  ASSERT_EQ(r.rc, 0) << r.err;
  // The issue: p_w = -0.0408 and a flow of -1.51 kg/s throughout, 0 of N passed the sieve.
  for (const char* absent : {"hold-up", "passed the sieve", "flow [kg/s]", "p_w"})
    EXPECT_EQ(r.out.find(absent), std::string::npos) << absent << " in\n" << r.out;
  EXPECT_NE(r.out.find("vibrate: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("profiles_long_term.csv"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out / "profiles_long_term.csv"));
  const auto s = summary(out);
  EXPECT_EQ(s["procedure"], "pour_and_vibrate");  // was "pour_and_shake"
  EXPECT_FALSE(s.contains("mass_holdup_start"));
  // The floor's columns, no sieve's.
  const std::string series = slurp(out / "series.csv"), head = series.substr(0, series.find('\n'));
  EXPECT_NE(head.find("floor_y [m]"), std::string::npos) << head;
  EXPECT_NE(head.find("floor_collision_frequency [1/s]"), std::string::npos) << head;
  for (const char* absent : {"mass_holdup", "particles_on_sieve", "mass_flow_rate", "weight_passing", "mass_on_sieve"})
    EXPECT_EQ(head.find(absent), std::string::npos) << absent << " in " << head;
}

TEST(Reports, ASieveRunKeepsItsHoldUpTableAndPassages) {
  TempDir tmp("report-sieve");
  const fs::path out = tmp.path / "o";
  const Result r = run_cli("run '" + source("scenes/thesis-sieve.toml") + "' -o '" + out.string() +
                               "' --set run.duration=0.01 --set output.interval=0.002 --no-plot" + kQuiet,
                           tmp.path);
  ASSERT_EQ(r.rc, 0) << r.err;
  for (const char* present : {"mass hold-up m_t(t):", "flow [kg/s]", "p_w [1]", "particles passed the sieve", "shake: "})
    EXPECT_NE(r.out.find(present), std::string::npos) << present << " not in\n" << r.out;
  const auto s = summary(out);
  EXPECT_EQ(s["procedure"], "shake");
  EXPECT_TRUE(s.contains("mass_holdup_start"));
  const std::string series = slurp(out / "series.csv");
  EXPECT_NE(series.substr(0, series.find('\n')).find("mass_holdup_remaining [1]"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------------
// Item 5: `info` says what `run` does.

TEST(Info, TheDefaultSceneShakesFromItsPackingWithTheDtTheRunUses) {
  TempDir tmp("info-default");
  const Result r = run_cli("info '" + source("scenes/thesis-sieve.toml") + "'", tmp.path);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(r.out.find("pour then shake"), std::string::npos) << r.out;  // it has run.packing: no pour
  EXPECT_NE(r.out.find("procedure: shake from packing " + source("scenes/thesis-sieve-packing.csv")), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("particles: 611 from the packing"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stability bound: dt < "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("accuracy bound: "), std::string::npos) << r.out;
  // The dt the run prints ("shake: N steps of dt = X s") is the one info gives.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.out, m, std::regex("time step: dt = ([0-9.e+-]+) s"))) << r.out;
  const std::string info_dt = m[1];
  const fs::path out = tmp.path / "o";
  const Result run = run_cli("run '" + source("scenes/thesis-sieve.toml") + "' -o '" + out.string() +
                                 "' --set run.duration=0.002 --set output.interval=0.001 --no-plot" + kQuiet,
                             tmp.path);
  ASSERT_EQ(run.rc, 0) << run.err;
  ASSERT_TRUE(std::regex_search(run.out, m, std::regex("steps of dt = ([0-9.e+-]+) s"))) << run.out;
  // The run prints dt to 4 significant digits: equal to within half a unit of the 4th.
  EXPECT_NEAR(std::stod(info_dt), std::stod(m[1].str()), 5e-4 * std::stod(info_dt)) << r.out << run.out;
  expect_no_repeated_line(r.out);
  EXPECT_EQ(r.out.find("gives bump diameter"), std::string::npos) << r.out;  // the sieve line says it
}

TEST(Info, APourSceneSaysPourThenItsPhaseAndGivesDtBeforeThePour) {
  TempDir tmp("info-pour");
  Result r = run_cli("info '" + source("scenes/thesis-sieve.toml") + "' --set 'run.packing=\"\"'", tmp.path);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("procedure: pour then shake"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("time step: dt = "), std::string::npos) << r.out;  // was "dt fixed once the pour ..."
  EXPECT_NE(r.out.find("stability bound: dt < "), std::string::npos) << r.out;
  expect_no_repeated_line(r.out);
  r = run_cli("info '" + source("scenes/thesis-case1-profiles.toml") + "'", tmp.path);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("procedure: pour then vibrate"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("time step: dt = "), std::string::npos) << r.out;
  r = run_cli("info '" + source("scenes/two-sphere.toml") + "'", tmp.path);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(r.out.find("procedure: run,"), std::string::npos) << r.out;
}

TEST(Info, ASweepFileGivenAsASceneIsNamedWithTheSweepCommand) {
  TempDir tmp("info-sweep");
  const std::string sweep = source("scenes/sweeps/thesis-matrix.toml");
  for (const std::string cmd : {"info", "run"}) {
    const Result r = run_cli(cmd + " '" + sweep + "'" + (cmd == "run" ? " -o '" + (tmp.path / "o").string() + "'" : ""),
                             tmp.path);
    EXPECT_EQ(r.rc, 2) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("is a sweep file"), std::string::npos) << r.err;  // was "axis: unknown key"
    EXPECT_NE(r.err.find("sievedem sweep " + sweep + " -o DIR"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(tmp.path / "o"));
  }
  // No sweep file is left among the scenes (the issue found thesis-matrix.toml there).
  for (const auto& e : fs::directory_iterator(source("scenes")))
    if (e.path().extension() == ".toml") {
      const Result r = run_cli("info '" + e.path().string() + "'", tmp.path);
      EXPECT_EQ(r.rc, 0) << e.path() << ": " << r.err;
    }
}

// Every scene and sweep file the README and the thesis study's README name is there (the sweep file
// moved to scenes/sweeps/), and the README's main job names its output folder, so that running it
// twice replaces its own results rather than meeting the refusal of an occupied out/<scene>.
TEST(Info, TheFilesTheReadmesNameExistAndTheMainJobNamesItsFolder) {
  for (const char* readme : {"README.md", "verification/thesis/README.md"}) {
    const std::string text = slurp(source(readme));
    const std::regex path(R"(scenes/[A-Za-z0-9_./-]+\.toml)");
    int found = 0;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), path); it != std::sregex_iterator(); ++it, ++found)
      EXPECT_TRUE(fs::exists(source(it->str()))) << readme << " names " << it->str();
    EXPECT_GT(found, 0) << readme;
  }
  const std::string job = slurp(source("scripts/run-default.sh"));
  EXPECT_TRUE(std::regex_search(job, std::regex(R"(sievedem run scenes/thesis-sieve\.toml -o out/thesis-sieve)"))) << job;
}

// ---------------------------------------------------------------------------------------------------
// Item 8: provenance in run.h5 and summary.json.

TEST(Provenance, RunH5AndSummaryJsonSayWhoWroteThemFromWhichScene) {
  TempDir tmp("provenance");
  const fs::path out = tmp.path / "o";
  const std::string scene = source("scenes/thesis-sieve.toml");
  const std::time_t before = std::time(nullptr);
  const Result r = run_cli("run '" + scene + "' -o '" + out.string() +
                               "' --set run.duration=0.004 --set output.interval=0.002 --no-plot" + kQuiet,
                           tmp.path);
  const std::time_t after = std::time(nullptr);
  ASSERT_EQ(r.rc, 0) << r.err;
  char host[256] = {};
  ASSERT_EQ(::gethostname(host, sizeof host - 1), 0);
  const Result version = run_cli("--version", tmp.path);
  const std::string expected_command = std::string(SIEVEDEM_BINARY) + " run " + scene + " -o " + out.string() +
                                       " --set run.duration=0.004 --set output.interval=0.002 --no-plot --progress none";
  // The commit: `git describe` of the source tree, an object the repository has (or "unknown" only
  // where the source tree has no git).
  auto check_commit = [&](const std::string& commit) {
    ASSERT_FALSE(commit.empty());
    const bool git = std::system(("git -C '" + source("") + "' rev-parse HEAD > /dev/null 2>&1").c_str()) == 0;
    if (!git) {
      EXPECT_EQ(commit, "unknown");
      return;
    }
    std::string hash = commit.substr(0, commit.find("-dirty"));
    if (const auto g = hash.rfind("-g"); g != std::string::npos) hash = hash.substr(g + 2);  // tag-N-gHASH
    EXPECT_EQ(std::system(("git -C '" + source("") + "' cat-file -e '" + hash + "^{commit}' 2>/dev/null").c_str()), 0)
        << commit;
  };
  auto check_time = [&](const std::string& iso) {
    std::tm tm{};
    ASSERT_NE(strptime(iso.c_str(), "%Y-%m-%dT%H:%M:%SZ", &tm), nullptr) << iso;
    const std::time_t t = timegm(&tm);
    EXPECT_GE(t, before) << iso;
    EXPECT_LE(t, after) << iso;
  };

  const auto s = summary(out);
  ASSERT_TRUE(s.contains("provenance")) << s.dump(2);
  const auto& p = s["provenance"];
  EXPECT_EQ("sievedem " + p["version"].get<std::string>() + "\n", version.out);
  check_commit(p["commit"]);
  // The build the command and these tests were built in (one CMake configuration).
  EXPECT_FALSE(p["compiler"].get<std::string>().empty());
  EXPECT_EQ(p["compiler"], io::build_provenance().compiler);
  EXPECT_EQ(p["build_type"], io::build_provenance().build_type);
  EXPECT_FALSE(p["target"].get<std::string>().empty());
  EXPECT_EQ(p["target"], io::build_provenance().target);
  EXPECT_EQ(p["commit"], io::build_provenance().commit);
  EXPECT_EQ(p["command_line"], expected_command);
  check_time(p["started_utc"]);
  EXPECT_EQ(p["host"], host);
  EXPECT_EQ(p["scene_file"], scene);

  bool sealed = false;
  const io::File f = io::open_run_file((out / "run.h5").string(), &sealed);
  EXPECT_TRUE(sealed);
  const io::Group g = io::open_group(f.get(), "provenance", "run.h5");
  for (const char* key : {"version", "commit", "build_type", "compiler", "target", "command_line", "started_utc", "host",
                          "scene_file"})
    EXPECT_EQ(io::read_string_attribute(g.get(), key, "run.h5"), p[key].get<std::string>()) << key;
  EXPECT_EQ(io::read_string_dataset(g.get(), "scene_as_given", "run.h5"), slurp(scene));  // byte for byte
  const std::string resolved = io::read_string_dataset(g.get(), "scene_resolved", "run.h5");
  EXPECT_NE(resolved.find(source("scenes/thesis-sieve-packing.csv")), std::string::npos) << resolved;  // absolute
  EXPECT_NE(resolved.find("duration = 0.004"), std::string::npos) << resolved;                          // the --set
}

}  // namespace
}  // namespace sievedem::testing_cli
