// Parameter sweeps: sweep-file parsing and expansion, the headline analysis of a case, the index, the
// process pool, and (when this binary has the subcommand) a 2-case sweep end to end with resume.
#include <gtest/gtest.h>

#include <hdf5.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../cli/cli_test_util.hpp"
#include "io/folder_lock.hpp"
#include "core/errors.hpp"
#include "procedure/sweep.hpp"

namespace sievedem::sweep {
namespace {

namespace fs = std::filesystem;

std::string temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sievedem_sweep_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

TEST(SweepSpec, CartesianProductRowMajorWithRangesAndNames) {
  const Spec s = parse_spec(R"(
scene = "base.toml"
set = { "run.duration" = 0.5 }
[[axis]]
key = "material.0.friction"
name = "mu"
values = [0.03, 0.8]
[[axis]]
key = "sieve.motion.vn2"
range = { from = 0, to = 3, step = 1 }
[[axis]]
key = "sieve.motion.alpha"
range = { from = 0.25, to = 1.0, count = 4 }
[[axis]]
key = "neighbor.rule"
values = ["safe", "thesis"]
)", "/x/s.toml", "/x");
  EXPECT_EQ(s.scene, "/x/base.toml");
  EXPECT_EQ(s.name, "s");
  ASSERT_EQ(s.axes.size(), 4u);
  EXPECT_EQ(s.axes[1].name, "vn2");
  ASSERT_EQ(s.axes[1].values.size(), 4u);
  EXPECT_EQ(s.axes[1].values[3].toml, "3");  // integer range stays integer
  ASSERT_EQ(s.axes[2].values.size(), 4u);
  EXPECT_EQ(s.axes[2].values[1].toml, "0.5");
  EXPECT_EQ(s.axes[2].values[3].toml, "1.0");
  EXPECT_EQ(s.axes[3].values[1].toml, "\"thesis\"");
  EXPECT_EQ(s.axes[3].values[1].label, "thesis");

  const auto cases = expand(s);
  ASSERT_EQ(cases.size(), 2u * 4 * 4 * 2);
  EXPECT_EQ(cases[0].name, "mu-0.03_vn2-0_alpha-0.25_rule-safe");
  EXPECT_EQ(cases[1].name, "mu-0.03_vn2-0_alpha-0.25_rule-thesis");  // last axis fastest
  EXPECT_EQ(cases.back().name, "mu-0.8_vn2-3_alpha-1.0_rule-thesis");
  ASSERT_EQ(cases[1].sets.size(), 5u);
  EXPECT_EQ(cases[1].sets[0], "run.duration=0.5");
  EXPECT_EQ(cases[1].sets[1], "material.0.friction=0.03");
  EXPECT_EQ(cases[1].sets[4], "neighbor.rule=\"thesis\"");
  EXPECT_EQ(cases[1].packing, -1);
}

TEST(SweepSpec, ZipAxesVaryTogetherAndPoursAreShared) {
  const Spec s = parse_spec(R"(
scene = "/abs/base.toml"
[[axis]]
key = "material.0.friction"
name = "mu"
values = [0.03, 0.8]
[[axis]]
key = "integrator.steps_per_collision"
name = "n"
values = [10, 20, 40]
zip = "dt"
[[axis]]
key = "output.interval"
values = [0.01, 0.02, 0.04]
zip = "dt"
[pour]
by = ["mu"]
set = { "pour.seed" = 7 }
)", "s.toml", "/elsewhere");
  EXPECT_EQ(s.scene, "/abs/base.toml");
  std::vector<PourJob> pours;
  const auto cases = expand(s, &pours);
  ASSERT_EQ(cases.size(), 6u);
  EXPECT_EQ(cases[2].name, "mu-0.03_n-40_interval-0.04");
  ASSERT_EQ(pours.size(), 2u);
  EXPECT_EQ(pours[0].name, "mu-0.03");
  EXPECT_EQ(pours[1].name, "mu-0.8");
  EXPECT_EQ(pours[1].sets.back(), "pour.seed=7");
  EXPECT_EQ(pours[1].sets.front(), "material.0.friction=0.8");
  EXPECT_EQ(cases[0].packing, 0);
  EXPECT_EQ(cases[5].packing, 1);
  EXPECT_EQ(cases[5].packing_name, "mu-0.8");
}

TEST(SweepSpec, RefusesMistakes) {
  auto parse = [](const std::string& t) { return parse_spec("scene = \"b.toml\"\n" + t, "s.toml", "/"); };
  EXPECT_THROW(parse("[[axis]]\nkey = \"a\"\n"), SceneError);                          // no values
  EXPECT_THROW(parse("[[axis]]\nkey = \"a\"\nvalues = [1]\nrange = {from=0, to=1, step=1}\n"), SceneError);
  EXPECT_THROW(parse("[[axis]]\nkey = \"a\"\nvalue = [1]\n"), SceneError);           // unknown key
  EXPECT_THROW(parse("[[axis]]\nkey = \"a\"\nvalues = [1, 2]\nzip = \"z\"\n[[axis]]\nkey = \"b\"\nvalues = [1]\nzip = \"z\"\n"),
               SceneError);                                                           // zip lengths
  EXPECT_THROW(parse("[[axis]]\nkey = \"a\"\nrange = {from=0, to=1, step=-1}\n"), SceneError);
  EXPECT_THROW(parse("[[axis]]\nkey = \"a\"\nvalues = [1]\n[pour]\nby = [\"nope\"]\n"), SceneError);
  EXPECT_THROW(parse_spec("name = \"x\"\n", "s.toml", "/"), SceneError);              // no scene
  EXPECT_THROW(parse("axes = 1\n"), SceneError);
}

// Item 8 of issue 12: ranges and products bounded, non-finite ends and steps refused, each naming the
// file, the line, the key and the allowed range (before: a billion-value range ran for ever, two 1e6
// axes ended in std::bad_alloc, step = nan gave 0 cases and exit 0).
TEST(SweepSpec, RangesAndProductsAreBoundedAndMustBeFinite) {
  auto refusal = [](const std::string& axes) -> std::string {
    try {
      (void)parse_spec("scene = \"b.toml\"\n" + axes, "s.toml", "/");
    } catch (const SceneError& e) {
      EXPECT_EQ(e.file(), "s.toml");
      return e.what();
    }
    ADD_FAILURE() << "accepted: " << axes;
    return "";
  };
  std::string m = refusal("[[axis]]\nkey = \"a\"\nrange = {from = 0.0, to = 1.0, count = 1000000000}\n");
  EXPECT_NE(m.find("s.toml:4: axis[0].range.count: 1000000000; allowed: an integer, 1 <= count <= 100000"), std::string::npos) << m;
  m = refusal("[[axis]]\nkey = \"a\"\nrange = {from = 0.0, to = 1.0, step = 1e-9}\n");
  EXPECT_NE(m.find("values from 0.0 to 1.0 in steps of 1e-09; allowed: 1 <= values <= 100000"),
            std::string::npos) << m;
  m = refusal("[[axis]]\nkey = \"a\"\nrange = {from = 0.0, to = 1.0, count = 100000}\n"
              "[[axis]]\nkey = \"b\"\nrange = {from = 0.0, to = 1.0, count = 100000}\n");
  EXPECT_NE(m.find("s.toml: axis: 10000000000 cases = axis[0] a (100000) x axis[1] b (100000); allowed: at most 100000 cases"),
            std::string::npos) << m;
  for (const char* r : {"from = 0.0, to = 1.0, step = nan", "from = 0.0, to = 1.0, step = inf", "from = nan, to = 1.0, count = 3",
                        "from = 0.0, to = -inf, count = 3"}) {
    m = refusal(std::string("[[axis]]\nkey = \"a\"\nrange = {") + r + "}\n");
    EXPECT_NE(m.find("; allowed: a finite number"), std::string::npos) << r << ": " << m;
  }
  m = refusal("[[axis]]\nkey = \"a\"\nrange = {from = 0.0, to = 1.0, step = 0.0}\n");
  EXPECT_NE(m.find("axis[0].range.step: 0.0; allowed:"), std::string::npos) << m;
  // A zip group counts once; exactly the maximum is allowed.
  const Spec ok = parse_spec("scene = \"b\"\n[[axis]]\nkey = \"a\"\nrange = {from = 0, to = 99999, step = 1}\nzip = \"z\"\n"
                             "[[axis]]\nkey = \"b\"\nrange = {from = 0.0, to = 1.0, count = 100000}\nzip = \"z\"\n",
                             "s", "/");
  EXPECT_EQ(ok.axes[0].values.size(), 100000u);
  EXPECT_EQ(ok.axes[1].values.size(), 100000u);
}

// Every case's scene is read before any case runs or any folder is made: the second case's bad value
// is refused (exit 2) naming the sweep file, the case and the key, and the output folder stays as it was.
TEST(SweepCommand, EveryCaseIsValidatedBeforeAnyFolderIsMade) {
  namespace t = testing_cli;
  t::TempDir tmp("sweepvalid");
  const std::string sweep = (tmp.path / "bad.toml").string();
  std::ofstream(sweep) << "scene = \"" << SIEVEDEM_SOURCE_DIR << "/scenes/thesis-sieve.toml\"\n"
                       << "[[axis]]\nkey = \"material.0.restitution\"\nname = \"e\"\nvalues = [0.9, 1.5]\n";
  const fs::path out = tmp.path / "out";
  t::Result r = t::run_cli("sweep '" + sweep + "' -o '" + out.string() + "'", tmp.path);
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find(sweep + ": case e-1.5: --set material.0.restitution: material[0].restitution: 1.5; allowed: 0 < value <= 1"),
            std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out)) << "the sweep made its folder (and the first case's) before refusing";
  // Into an existing sweep folder: nothing changes.
  fs::create_directories(out / "cases" / "e-0.9");
  std::ofstream(out / "cases" / "e-0.9" / "summary.json") << "{}\n";
  r = t::run_cli("sweep '" + sweep + "' -o '" + out.string() + "'", tmp.path);
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_EQ(t::slurp(out / "cases" / "e-0.9" / "summary.json"), "{}\n");
  EXPECT_FALSE(fs::exists(out / "cases" / "e-1.5"));
  // Unbounded and non-finite ranges are refused at once, exit 2.
  for (const char* range : {"{from = 0.0, to = 1.0, count = 1000000000}", "{from = 0.0, to = 1.0, step = nan}"}) {
    std::ofstream(sweep) << "scene = \"" << SIEVEDEM_SOURCE_DIR << "/scenes/thesis-sieve.toml\"\n"
                         << "[[axis]]\nkey = \"sieve.motion.alpha\"\nrange = " << range << "\n";
    r = t::run_cli("sweep '" + sweep + "' -o '" + (tmp.path / "out2").string() + "'", tmp.path);
    EXPECT_EQ(r.rc, 2) << range << ": " << r.err;
    EXPECT_NE(r.err.find(sweep + ":4: axis[0].range"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(tmp.path / "out2"));
  }
}

TEST(SweepSpec, NumbersRoundTripAsTomlFloats) {
  EXPECT_EQ(format_number(3.0), "3.0");
  EXPECT_EQ(format_number(0.0108), "0.0108");
  EXPECT_EQ(format_number(1.77e-6), "1.77e-06");
  // 0.1 + 2·0.1 would print 0.30000000000000004 without the 12-digit rounding of ranges.
  const Spec s = parse_spec("scene = \"b\"\n[[axis]]\nkey = \"a\"\nrange = {from = 0.1, to = 0.3, step = 0.1}\n", "s", "/");
  ASSERT_EQ(s.axes[0].values.size(), 3u);
  EXPECT_EQ(s.axes[0].values[2].toml, "0.3");
}

TEST(SweepAnalysis, LinearRegionRateIsTheSlopeUntilTheHoldUpHalves) {
  // m = 20 − 10 t until t = 1.5, then flat at 5: m reaches 10 = m(0)/2 at t = 1; the run's own drop is
  // 15, half of it (m = 12.5) reached at t = 0.75.
  std::vector<double> t, m;
  for (int i = 0; i <= 200; ++i) {
    t.push_back(0.01 * i);
    m.push_back(t.back() < 1.5 ? 20 - 10 * t.back() : 5);
  }
  const FlowFit f = linear_region_rate(t, m);
  EXPECT_NEAR(f.rate, 10.0, 1e-9);
  EXPECT_DOUBLE_EQ(f.t0, 0.0);
  EXPECT_NEAR(f.t1, 1.0, 1e-12);
  EXPECT_EQ(f.samples, 101);
  const FlowFit h = half_drop_rate(t, m);
  EXPECT_NEAR(h.rate, 10.0, 1e-9);
  EXPECT_NEAR(h.t1, 0.75, 1e-12);
  EXPECT_EQ(h.samples, 76);
  EXPECT_NEAR(time_to_fraction(t, m, 0.5), 1.0, 1e-9);
  EXPECT_NEAR(time_to_fraction(t, m, 0.75), 0.5, 1e-9);
  EXPECT_TRUE(std::isnan(time_to_fraction(t, m, 0.2)));
  // A short run that never halves: the slope over the whole run.
  const FlowFit s = linear_region_rate({0, 1, 2, 3}, {20, 19, 18, 17});
  EXPECT_NEAR(s.rate, 1.0, 1e-12);
  EXPECT_EQ(s.samples, 4);
  // No drop: rate 0 over the whole series; one sample: NaN.
  const FlowFit z = linear_region_rate({0, 1, 2}, {5, 5, 5});
  EXPECT_EQ(z.rate, 0.0);
  EXPECT_EQ(z.samples, 3);
  EXPECT_TRUE(std::isnan(linear_region_rate({0}, {5}).rate));
}

TEST(SweepAnalysis, ReadsACaseAndWritesTheIndex) {
  const std::string out = temp_dir("index");
  const std::string dir = out + "/cases/a";
  fs::create_directories(dir);
  {
    std::ofstream s(dir + "/summary.json");
    s << "{\n  \"wall_seconds\": 12.5,\n  \"mass_holdup_start\": 20,\n  \"mass_holdup_end\": 8,\n  \"dt\": 5e-06,\n"
         "  \"interrupted\": \"no\"\n}\n";
    std::ofstream c(dir + "/series.csv");
    c << "time [s],mass_holdup [1],mass_on_sieve [kg],mass_holdup_remaining [1]\n";
    for (int i = 0; i <= 10; ++i) c << 0.1 * i << "," << 20 - 12 * 0.1 * i << "," << 2 * (20 - 12 * 0.1 * i) << "," << 20 - 12 * 0.1 * i << "\n";
  }
  EXPECT_TRUE(case_complete(dir));
  EXPECT_FALSE(case_complete(out + "/cases/b"));
  const CaseResult r = analyse_case(dir);
  EXPECT_EQ(r.status, "complete");
  EXPECT_DOUBLE_EQ(r.wall_seconds, 12.5);
  EXPECT_NEAR(r.flow.rate, 12.0, 1e-9);
  EXPECT_NEAR(r.flow_kg_s, 24.0, 1e-9);
  EXPECT_NEAR(r.t_half, 10.0 / 12.0, 1e-9);
  EXPECT_EQ(analyse_case(out + "/cases/b").status, "missing");

  Spec s = parse_spec("scene = \"b\"\n[[axis]]\nkey = \"x.y\"\nvalues = [\"a\", \"b\"]\n", "s", "/");
  const auto cases = expand(s);
  write_index(out, s, cases, {r, analyse_case(out + "/cases/b")});
  const std::string csv = slurp(out + "/index.csv");
  EXPECT_NE(csv.find("index [1],name,status,y,packing,holdup_start [1]"), std::string::npos);
  EXPECT_NE(csv.find("0,y-a,complete,\"\"\"a\"\"\""), std::string::npos);
  EXPECT_NE(csv.find("1,y-b,missing"), std::string::npos);
  const hid_t f = H5Fopen((out + "/index.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t d = H5Dopen2(f, "cases/flow_rate", H5P_DEFAULT);
  ASSERT_GE(d, 0);
  double v[2];
  H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
  EXPECT_NEAR(v[0], 12.0, 1e-9);
  EXPECT_TRUE(std::isnan(v[1]));
  H5Dclose(d);
  H5Fclose(f);
  fs::remove_all(out);
}

// A full disk while the index is written: an error, the old index stays, no temporary is left.
TEST(SweepAnalysis, AnIndexTheDiskCannotHoldLeavesTheOldOne) {
  namespace t = testing_cli;
  t::TempDir tmp("indexfull");
  t::SmallDisk disk(tmp.path / "disk", "64k");
  if (!disk.ok) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  const std::string out = disk.path.string();
  Spec small = parse_spec("scene = \"b\"\n[[axis]]\nkey = \"x.y\"\nvalues = [1, 2]\n", "s", "/");
  write_index(out, small, expand(small), std::vector<CaseResult>(2));
  const std::string before = slurp(out + "/index.csv");
  Spec big = parse_spec("scene = \"b\"\n[[axis]]\nkey = \"x.y\"\nrange = {from = 0, to = 4999, step = 1}\n", "s", "/");
  EXPECT_ANY_THROW(write_index(out, big, expand(big), std::vector<CaseResult>(5000)));
  EXPECT_EQ(slurp(out + "/index.csv"), before);
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "left " << e.path();
}

TEST(SweepProcesses, RunsAtMostJobsAtATimeAndReportsExitCodes) {
  const std::string out = temp_dir("procs");
  std::vector<std::vector<std::string>> cmds;
  std::vector<std::string> logs;
  for (int i = 0; i < 5; ++i) {
    cmds.push_back({"/bin/sh", "-c", "echo $$ > " + out + "/" + std::to_string(i) + ".pid; sleep 0.1; exit " + std::to_string(i)});
    logs.push_back(out + "/" + std::to_string(i) + ".log");
  }
  cmds.push_back({"/nonexistent/program"});
  logs.push_back(out + "/x.log");
  int calls = 0;
  const auto codes = run_processes(cmds, logs, 2, [&](std::size_t, int) { ++calls; });
  ASSERT_EQ(codes.size(), 6u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(codes[i], i);
  EXPECT_EQ(codes[5], 127);
  EXPECT_EQ(calls, 6);
  fs::remove_all(out);
}

TEST(SweepCommand, TwoCaseSweepRunsAndResumes) {
  const std::string bin = SIEVEDEM_BINARY;
  if (std::system(("\"" + bin + "\" sweep --help > /dev/null 2>&1").c_str()) != 0)
    GTEST_SKIP() << "this sievedem has no `sweep` subcommand registered yet";
  const std::string out = temp_dir("cli");
  const std::string sweep = std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/sweeps/ci-two-case.toml";
  const std::string cmd = "\"" + bin + "\" sweep \"" + sweep + "\" -j 2 -o \"" + out + "\" > \"" + out + "/log\" 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(out + "/log");
  const std::string csv = slurp(out + "/index.csv");
  EXPECT_NE(csv.find("vn2-1.0,complete"), std::string::npos) << csv;
  EXPECT_NE(csv.find("vn2-3.0,complete"), std::string::npos) << csv;
  // A killed sweep resumes: remove one case's summary, run again, only that case reruns.
  fs::remove(out + "/cases/vn2-3.0/summary.json");
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(out + "/log");
  const std::string log = slurp(out + "/log");
  EXPECT_NE(log.find("1 case(s) already complete, skipped"), std::string::npos) << log;
  EXPECT_NE(log.find("vn2-3.0: done"), std::string::npos) << log;
  // Run again with other settings into the same folder: refused by name, nothing rerun or changed.
  const std::string before = slurp(out + "/cases/vn2-1.0/summary.json");
  const std::string other = "\"" + bin + "\" sweep \"" + sweep + "\" -j 2 -o \"" + out +
                            "\" --set run.duration=0.003 > \"" + out + "/log2\" 2>&1";
  EXPECT_NE(std::system(other.c_str()), 0);
  const std::string log2 = slurp(out + "/log2");
  EXPECT_NE(log2.find("was run with other settings (recorded in sweep-recipe.txt)"), std::string::npos) << log2;
  EXPECT_EQ(slurp(out + "/cases/vn2-1.0/summary.json"), before);
  // And the same settings again reuse everything.
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(out + "/log");
  EXPECT_NE(slurp(out + "/log").find("2 case(s) already complete, skipped"), std::string::npos) << slurp(out + "/log");
  fs::remove_all(out);
}

// Item 4 of issue 12: a sweep folder has one writer, and a sweep killed by SIGKILL takes its running
// cases with it (they held their folders, which a resumed sweep would start them in again).
TEST(SweepCommand, ASecondSweepIsRefusedAndAKilledSweepsCasesDieWithIt) {
  namespace t = testing_cli;
  t::TempDir tmp("sweeplock");
  const fs::path out = tmp.path / "sweep";
  const std::string sweep = std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/sweeps/ci-two-case.toml";
  t::Background parent({"sweep", sweep, "-j", "1", "-o", out.string(), "--set", "run.duration=5.0"}, tmp.path / "parent.log");
  const fs::path case_dir = out / "cases" / "vn2-1.0";
  pid_t child = 0;
  ASSERT_TRUE(t::wait_for([&] {
    const std::string s = t::slurp(case_dir / io::kLockFileName);
    child = s.empty() ? 0 : static_cast<pid_t>(std::stol(s));
    return (child > 0 && child != parent.pid) || !t::process_alive(parent.pid);
  })) << t::slurp(tmp.path / "parent.log");
  ASSERT_GT(child, 0) << t::slurp(tmp.path / "parent.log");
  ASSERT_TRUE(t::process_alive(child));
  EXPECT_FALSE(io::FolderLock::try_acquire(case_dir.string()));  // the case holds its own folder

  const t::Result second = t::run_cli("sweep '" + sweep + "' -j 1 -o '" + out.string() + "' --set run.duration=5.0", tmp.path);
  EXPECT_EQ(second.rc, 1) << second.err;
  EXPECT_NE(second.err.find(out.string() + ": in use by another sievedem (pid " + std::to_string(parent.pid)),
            std::string::npos)
      << second.err;

  ::kill(parent.pid, SIGKILL);
  EXPECT_EQ(parent.wait(), 128 + SIGKILL);
  // The case dies with it (was: it ran on, holding and writing its folder).
  EXPECT_TRUE(t::wait_for([&] { return bool(io::FolderLock::try_acquire(case_dir.string())); }, std::chrono::seconds(5)))
      << "case pid " << child << " still holds " << case_dir;
  const std::string stat = t::slurp("/proc/" + std::to_string(child) + "/stat");
  EXPECT_TRUE(stat.empty() || stat.find(") Z ") != std::string::npos) << stat;
}

}  // namespace
}  // namespace sievedem::sweep
