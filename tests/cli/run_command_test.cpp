// `sievedem run | pour | shake | restart` as a process (issue 12): a full disk is exit 1 with the
// reason, never a crash; a second writer into a locked folder is refused by name; SIGTERM/SIGINT stop
// a pour without leaving a packing; a new run into an old folder leaves none of the old run's results.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>

#include "cli_test_util.hpp"
#include "io/checkpoint.hpp"

namespace sievedem {
namespace {

using namespace testing_cli;

const std::string kThesis = source("scenes/thesis-sieve.toml");
const std::string kQuiet = " --no-plot --progress none";

// ---------------------------------------------------------------------------------------------------
// Item 3: disk full.

TEST(RunCommandDiskFull, TheIssuesRunExitsOneNamingTheReasonNotACrash) {
  TempDir tmp("full");
  SmallDisk disk(tmp.path / "disk", "700k");
  if (!disk.ok) GTEST_SKIP() << "cannot mount a tmpfs here (needs root): the disk-full case is not tried";
  const Result r = run_cli("run '" + kThesis + "' -o '" + (disk.path / "o").string() +
                               "' --set run.duration=0.15 --set output.checkpoint_interval=0.005" + kQuiet,
                           tmp.path);
  EXPECT_EQ(r.rc, 1) << r.err;  // was 139: SIGSEGV in H5F__close_cb from H5_term_library at exit
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
  for (const auto& e : fs::directory_iterator(disk.path / "o"))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << "left " << e.path();
}

TEST(RunCommandDiskFull, TheLastGoodCheckpointStaysReadable) {
  TempDir tmp("full2");
  // Room for the run file and one checkpoint (313 kB) but not for a second beside it.
  SmallDisk disk(tmp.path / "disk", "900k");
  if (!disk.ok) GTEST_SKIP() << "cannot mount a tmpfs here (needs root)";
  const fs::path out = disk.path / "o";
  const Result r = run_cli("run '" + kThesis + "' -o '" + out.string() +
                               "' --set run.duration=0.15 --set output.checkpoint_interval=0.005"
                               " --set output.snapshot_interval=0.0 --set output.zones=0" + kQuiet,
                           tmp.path);
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  ASSERT_TRUE(fs::exists(out / "checkpoint.h5")) << r.err;
  const io::Checkpoint c = io::read_checkpoint((out / "checkpoint.h5").string());
  EXPECT_GT(c.scalar.at("time"), 0.0);
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << "left " << e.path();
}

// ---------------------------------------------------------------------------------------------------
// Item 4: one writer per output folder.

// The pid written in DIR/.sievedem.lock, 0 while there is none.
pid_t lock_holder(const fs::path& dir) {
  const std::string s = slurp(dir / ".sievedem.lock");
  return s.empty() ? 0 : static_cast<pid_t>(std::stol(s));
}

TEST(RunCommandLock, ASecondRunIntoTheSameFolderIsRefusedNamingTheFolderAndThePid) {
  TempDir tmp("lock");
  const fs::path out = tmp.path / "o";
  Background first({"shake", kThesis, "--from", source("scenes/thesis-sieve-packing.csv"), "-o", out.string(),
                    "--set", "run.duration=2.0", "--set", "output.checkpoint_interval=0.0", "--no-plot", "--progress", "none"},
                   tmp.path / "first.log");
  ASSERT_TRUE(wait_for([&] { return lock_holder(out) == first.pid || !process_alive(first.pid); })) << slurp(tmp.path / "first.log");
  ASSERT_EQ(lock_holder(out), first.pid) << slurp(tmp.path / "first.log");
  const Result second = run_cli("shake '" + kThesis + "' --from '" + source("scenes/thesis-sieve-packing.csv") + "' -o '" +
                                    out.string() + "' --set run.duration=0.01" + kQuiet,
                                tmp.path);
  EXPECT_EQ(second.rc, 1) << second.err;  // was 0: both wrote series.csv
  EXPECT_NE(second.err.find(out.string() + ": in use by another sievedem (pid " + std::to_string(first.pid)),
            std::string::npos)
      << second.err;
  ::kill(first.pid, SIGTERM);
  EXPECT_EQ(first.wait(), 1) << slurp(tmp.path / "first.log");
  // The first run's series is whole: every row has the header's number of fields.
  std::istringstream rows(slurp(out / "series.csv"));
  std::string line;
  ASSERT_TRUE(std::getline(rows, line));
  const auto fields = std::count(line.begin(), line.end(), ',');
  int n = 0;
  while (std::getline(rows, line)) {
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), fields) << "row " << n << ": " << line;
    ++n;
  }
  EXPECT_GT(n, 0);
}

// ---------------------------------------------------------------------------------------------------
// Item 10: SIGTERM and SIGINT stop a pour as they stop a run (before: the pour ran to its end, exit 0).

TEST(RunCommandSignals, APourStopsOnSigtermOrSigintAndWritesNoPacking) {
  TempDir tmp("pour-signal");
  for (const int sig : {SIGTERM, SIGINT}) {
    const fs::path out = tmp.path / ("o" + std::to_string(sig));
    Background pour({"pour", kThesis, "-o", out.string(), "--no-plot", "--progress", "none"}, tmp.path / "pour.log");
    ASSERT_TRUE(wait_for([&] { return lock_holder(out) == pour.pid || !process_alive(pour.pid); }));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // into the growth or the settling
    ::kill(pour.pid, sig);
    const auto sent = std::chrono::steady_clock::now();
    const int rc = pour.wait(std::chrono::seconds(60));
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
    const std::string log = slurp(tmp.path / "pour.log");
    EXPECT_EQ(rc, 1) << "signal " << sig << ": " << log;
    EXPECT_LT(seconds, 5.0) << "signal " << sig;
    EXPECT_NE(log.find("error: stopped by a signal during the pour"), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(out / "packing.csv")) << "a half-poured packing was written";
    for (const auto& e : fs::directory_iterator(out))
      EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << "left " << e.path();
  }
}

// ---------------------------------------------------------------------------------------------------
// Item 11: a new run into an old folder leaves none of the old run's results (and no temporaries).

const std::string kTwo = source("scenes/two-sphere.toml");

void plant(const fs::path& dir, const std::string& name, const std::string& text) {
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
}

TEST(RunCommandOutputFolder, ANewRunRemovesTheOldRunsResultsAndTemporariesAndNothingElse) {
  TempDir tmp("clean");
  const fs::path out = tmp.path / "o";
  for (const char* n : {"checkpoint.h5", "final.csv", "summary.json", "fault-snapshot.csv", "checkpoint.h5.tmp.4242",
                        "final.csv.tmp.77", "profiles_long_term.csv", "holdup.png"})
    plant(out, n, "another run's\n");
  plant(out, "notes.txt", "mine\n");
  plant(out, "checkpoint.h5.tmp.x", "not a pid: not ours\n");
  plant(out, "old.csv", "mine\n");
  // A fault before this run's first checkpoint: the message must not name the old run's checkpoint.
  const Result r = run_cli("run '" + kTwo + "' -o '" + out.string() +
                               "' --set 'particle.0.velocity=[50.0, 0.0, 0.0]' --set 'particle.1.velocity=[-50.0, 0.0, 0.0]'" +
                               kQuiet,
                           tmp.path);
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("overlap"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("no checkpoint yet"), std::string::npos) << r.err;  // was: "last good checkpoint .../checkpoint.h5"
  EXPECT_EQ(r.err.find("last good checkpoint"), std::string::npos) << r.err;
  for (const char* n : {"checkpoint.h5", "final.csv", "summary.json", "checkpoint.h5.tmp.4242", "final.csv.tmp.77",
                        "profiles_long_term.csv", "holdup.png"})
    EXPECT_FALSE(fs::exists(out / n)) << n << " of the other run is still there";
  EXPECT_NE(slurp(out / "fault-snapshot.json").find("\"fault\": \"overlap"), std::string::npos);  // this run's
  EXPECT_EQ(slurp(out / "notes.txt"), "mine\n");
  EXPECT_EQ(slurp(out / "old.csv"), "mine\n");
  EXPECT_TRUE(fs::exists(out / "checkpoint.h5.tmp.x"));
  EXPECT_NE(r.out.find("removed an earlier run's checkpoint.h5"), std::string::npos) << r.out;
}

TEST(RunCommandOutputFolder, InputsInTheFolderAreKeptAndARestartIntoItsOwnFolderContinues) {
  TempDir tmp("clean-restart");
  const fs::path out = tmp.path / "o";
  // output.interval set: a restart may then lengthen the run (with it unset, the interval is duration/100,
  // which shapes the checkpointed diagnostics, and a new run.duration is refused).
  Result r = run_cli("run '" + kTwo + "' -o '" + out.string() +
                         "' --set output.checkpoint_interval=0.0001 --set output.interval=0.00001" + kQuiet,
                     tmp.path);
  ASSERT_EQ(r.rc, 0) << r.err;
  ASSERT_TRUE(fs::exists(out / "checkpoint.h5"));
  plant(out, "checkpoint.h5.tmp.999999", "left by a kill\n");
  // The run's own folder: the checkpoint it starts from, run.h5 and series.csv stay; the temporary goes.
  r = run_cli("restart '" + (out / "checkpoint.h5").string() + "' -o '" + out.string() + "' --set run.duration=0.0004" + kQuiet,
              tmp.path);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "run.h5"));
  EXPECT_TRUE(fs::exists(out / "checkpoint.h5"));
  EXPECT_FALSE(fs::exists(out / "checkpoint.h5.tmp.999999"));
  EXPECT_EQ(r.out.find("removed an earlier run's checkpoint.h5,"), std::string::npos) << r.out;
  // A restart into another folder clears the temporaries a kill left beside its checkpoint, nothing else.
  plant(out, "checkpoint.h5.tmp.888888", "left by a kill\n");
  r = run_cli("restart '" + (out / "checkpoint.h5").string() + "' -o '" + (tmp.path / "o2").string() +
                  "' --set run.duration=0.0005" + kQuiet,
              tmp.path);
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_FALSE(fs::exists(out / "checkpoint.h5.tmp.888888"));
  EXPECT_TRUE(fs::exists(out / "checkpoint.h5"));
  EXPECT_TRUE(fs::exists(out / "run.h5"));
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  // A shake from a packing inside its own output folder, named like a result, keeps that packing (the
  // spheres collide at 100 m/s: the run faults before it could rewrite final.csv).
  const std::string packing =
      "id,diameter,x,y,z,vx,vy,vz,wx,wy,wz\n0,0.01,-0.00501,0,0,50,0,0,0,0,0\n1,0.01,0.00501,0,0,-50,0,0,0,0,0\n";
  plant(out, "final.csv", packing);
  r = run_cli("shake '" + kTwo + "' --from '" + (out / "final.csv").string() + "' -o '" + out.string() + "'" + kQuiet, tmp.path);
  EXPECT_EQ(r.rc, 1) << r.err;
  EXPECT_NE(r.err.find("overlap"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(out / "final.csv"), packing);
  EXPECT_FALSE(fs::exists(out / "checkpoint.h5"));  // the earlier run's; this one writes none
}

// Issue 17 item 6: restart's -o defaults to the checkpoint's folder (its help said so and the
// command refused it), and a checkpoint at the end of its run says that no step is left to run.
TEST(RunCommandRestart, ContinuesInTheCheckpointsFolderAndSaysWhenTheRunIsComplete) {
  TempDir tmp("restart-default");
  const fs::path out = tmp.path / "o";
  Result r = run_cli("run '" + kTwo + "' -o '" + out.string() +
                         "' --set output.checkpoint_interval=0.0001 --set output.interval=0.00001" + kQuiet,
                     tmp.path);
  ASSERT_EQ(r.rc, 0) << r.err;
  r = run_cli("restart '" + (out / "checkpoint.h5").string() + "' --set run.duration=0.0004" + kQuiet, tmp.path);
  ASSERT_EQ(r.rc, 0) << r.err;
  const std::string json = slurp(out / "summary.json");
  const std::size_t at = json.find("\"simulated_seconds\":");
  ASSERT_NE(at, std::string::npos) << json;
  // The run reached the new duration, to within a step (dt = t_c/100 = 1.34e-6 s).
  EXPECT_NEAR(std::stod(json.substr(at + 20)), 0.0004, 1.4e-6) << json;
  EXPECT_EQ(r.out.find("end of the run"), std::string::npos) << r.out;
  // Issue 17 item 6: restarting the finished run without a longer duration is refused (exit 2, was 0
  // with 0 steps run and every output rewritten), naming the command that extends it; the outputs stay.
  const std::string summary = slurp(out / "summary.json"), series = slurp(out / "series.csv");
  const auto h5_time = fs::last_write_time(out / "run.h5");
  r = run_cli("restart '" + (out / "checkpoint.h5").string() + "'" + kQuiet, tmp.path);
  EXPECT_EQ(r.rc, 2) << r.err << r.out;
  EXPECT_NE(r.err.find("the checkpoint is at the end of its run"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sievedem restart " + (out / "checkpoint.h5").string() + " --set run.duration=T with T > 0.0004"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(slurp(out / "summary.json"), summary);
  EXPECT_EQ(slurp(out / "series.csv"), series);
  EXPECT_EQ(fs::last_write_time(out / "run.h5"), h5_time);
  // The same duration given again is no extension either.
  r = run_cli("restart '" + (out / "checkpoint.h5").string() + "' --set run.duration=0.0004" + kQuiet, tmp.path);
  EXPECT_EQ(r.rc, 2) << r.err;
  // A run killed after its last checkpoint but before summary.json (written last) is not finished:
  // its restart completes the outputs from that checkpoint (the crash test's SIGKILL finds this window).
  fs::remove(out / "summary.json");
  r = run_cli("restart '" + (out / "checkpoint.h5").string() + "'" + kQuiet, tmp.path);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_EQ(slurp(out / "series.csv"), series);
}

// Issue 17 item 6: without -o a run goes to out/<scene name>, shared by every run of the scene; one
// that holds an earlier run's results is refused (exit 2, was silently replaced) naming the folder,
// -o and --overwrite; --overwrite replaces them, and an explicit -o is asked for.
TEST(RunCommandOutputFolder, TheDefaultFolderIsNotOverwrittenUnlessAsked) {
  TempDir tmp("default-folder");
  const std::string cd = "cd '" + tmp.path.string() + "' && ";
  const fs::path out = tmp.path / "out" / "two-sphere";
  auto run_here = [&](const std::string& args) {
    const std::string cmd = cd + "'" + std::string(SIEVEDEM_BINARY) + "' " + args + " > cli-stdout.txt 2> cli-stderr.txt";
    const int status = std::system(cmd.c_str());
    return Result{decode(status), slurp(tmp.path / "cli-stderr.txt"), slurp(tmp.path / "cli-stdout.txt")};
  };
  Result r = run_here("run '" + kTwo + "'" + kQuiet);
  ASSERT_EQ(r.rc, 0) << r.err;
  ASSERT_TRUE(fs::exists(out / "summary.json"));
  const std::string summary = slurp(out / "summary.json");
  r = run_here("run '" + kTwo + "' --set run.duration=0.0002" + kQuiet);
  EXPECT_EQ(r.rc, 2) << r.err;
  EXPECT_NE(r.err.find("out/two-sphere already holds a run"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("-o DIR"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--overwrite"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(out / "summary.json"), summary);
  r = run_here("run '" + kTwo + "' --set run.duration=0.0002 --overwrite" + kQuiet);
  EXPECT_EQ(r.rc, 0) << r.err;
  EXPECT_NE(slurp(out / "summary.json"), summary);
  r = run_here("run '" + kTwo + "' -o out/two-sphere" + kQuiet);
  EXPECT_EQ(r.rc, 0) << r.err;
}

}  // namespace
}  // namespace sievedem
