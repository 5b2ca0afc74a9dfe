// `sievedem sweep`: a sweep end to end through the command (validation before any folder, a 2-case
// sweep with resume and the recipe check, one writer per folder, cases that die with their sweep).
#include <gtest/gtest.h>

#include <signal.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "cli_test_util.hpp"
#include "io/folder_lock.hpp"

namespace sievedem {
namespace {

namespace fs = std::filesystem;
namespace t = testing_cli;

// Every case's scene is read before any case runs or any folder is made: the second case's bad value
// is refused (exit 2) naming the sweep file, the case and the key, and the output folder stays as it was.
TEST(SweepCommand, EveryCaseIsValidatedBeforeAnyFolderIsMade) {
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

TEST(SweepCommand, TwoCaseSweepRunsAndResumes) {
  const std::string bin = SIEVEDEM_BINARY;
  t::TempDir tmp("sweep2");
  const std::string out = tmp.path.string();
  const std::string sweep = std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/sweeps/ci-two-case.toml";
  const std::string cmd = "\"" + bin + "\" sweep \"" + sweep + "\" -j 2 -o \"" + out + "\" > \"" + out + "/log\" 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << t::slurp(out + "/log");
  const std::string csv = t::slurp(out + "/index.csv");
  EXPECT_NE(csv.find("vn2-1.0,complete"), std::string::npos) << csv;
  EXPECT_NE(csv.find("vn2-3.0,complete"), std::string::npos) << csv;
  // A killed sweep resumes: remove one case's summary, run again, only that case reruns.
  fs::remove(out + "/cases/vn2-3.0/summary.json");
  ASSERT_EQ(std::system(cmd.c_str()), 0) << t::slurp(out + "/log");
  const std::string log = t::slurp(out + "/log");
  EXPECT_NE(log.find("1 case(s) already complete, skipped"), std::string::npos) << log;
  EXPECT_NE(log.find("vn2-3.0: done"), std::string::npos) << log;
  // Run again with other settings into the same folder: refused by name, nothing rerun or changed.
  const std::string before = t::slurp(out + "/cases/vn2-1.0/summary.json");
  const std::string other = "\"" + bin + "\" sweep \"" + sweep + "\" -j 2 -o \"" + out +
                            "\" --set run.duration=0.003 > \"" + out + "/log2\" 2>&1";
  EXPECT_NE(std::system(other.c_str()), 0);
  const std::string log2 = t::slurp(out + "/log2");
  EXPECT_NE(log2.find("was run with other settings (recorded in sweep-recipe.txt)"), std::string::npos) << log2;
  EXPECT_EQ(t::slurp(out + "/cases/vn2-1.0/summary.json"), before);
  // And the same settings again reuse everything.
  ASSERT_EQ(std::system(cmd.c_str()), 0) << t::slurp(out + "/log");
  EXPECT_NE(t::slurp(out + "/log").find("2 case(s) already complete, skipped"), std::string::npos) << t::slurp(out + "/log");
}

// Issue 17 item 4: a sweep shows its progress: each case's start and finish with the overall "k of K
// done, ~T left" (from the finished cases' wall time), and a heartbeat naming the running cases;
// --progress none keeps to failures and the summary.
TEST(SweepCommand, ShowsEachCaseAndTheOverallProgressAndNoneIsQuiet) {
  const std::string bin = SIEVEDEM_BINARY;
  t::TempDir tmp("sweep-progress");
  const std::string out = tmp.path.string();
  const std::string sweep = std::string(SIEVEDEM_SOURCE_DIR) + "/scenes/sweeps/ci-two-case.toml";
  // One at a time: the second case's start comes after the first's finish, which gives the estimate.
  const std::string cmd = "\"" + bin + "\" sweep \"" + sweep + "\" -j 1 --heartbeat 0.05 -o \"" + out + "/a\" > \"" + out +
                          "/log\" 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << t::slurp(out + "/log");
  const std::string log = t::slurp(out + "/log");
  EXPECT_NE(log.find("case vn2-1.0: started (1 of 2)"), std::string::npos) << log;
  EXPECT_NE(log.find("case vn2-3.0: started (2 of 2)"), std::string::npos) << log;
  EXPECT_NE(log.find("vn2-1.0: done; 1 of 2 cases done, ~"), std::string::npos) << log;
  EXPECT_NE(log.find("s left"), std::string::npos) << log;
  EXPECT_NE(log.find("running case: vn2-"), std::string::npos) << log;  // the heartbeat (every 0.05 s)
  EXPECT_NE(log.find("vn2-3.0: done; 2 of 2 cases done"), std::string::npos) << log;
  const std::string quiet = "\"" + bin + "\" sweep \"" + sweep + "\" -j 1 --progress none -o \"" + out + "/b\" > \"" + out +
                            "/log-none\" 2>&1";
  ASSERT_EQ(std::system(quiet.c_str()), 0) << t::slurp(out + "/log-none");
  const std::string none = t::slurp(out + "/log-none");
  EXPECT_EQ(none.find("started"), std::string::npos) << none;
  EXPECT_EQ(none.find("running case"), std::string::npos) << none;
  EXPECT_EQ(none.find(": done"), std::string::npos) << none;
  EXPECT_NE(none.find("sweep ci-two-case: 2 case(s)"), std::string::npos) << none;  // the summary stays
}

// A sweep folder has one writer, and a sweep killed by SIGKILL takes its running
// cases with it (they held their folders, which a resumed sweep would start them in again).
TEST(SweepCommand, ASecondSweepIsRefusedAndAKilledSweepsCasesDieWithIt) {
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
  // The case dies with it: a resumed sweep would start it again in the folder it still writes.
  EXPECT_TRUE(t::wait_for([&] { return bool(io::FolderLock::try_acquire(case_dir.string())); }, std::chrono::seconds(5)))
      << "case pid " << child << " still holds " << case_dir;
  // Gone or a zombie. The kernel drops a dying process's flock (exit_files) before it turns it
  // into a zombie (exit_notify): on a loaded machine the stat can still say R for a moment.
  std::string stat;
  EXPECT_TRUE(t::wait_for([&] {
    stat = t::slurp("/proc/" + std::to_string(child) + "/stat");
    return stat.empty() || stat.find(") Z ") != std::string::npos;
  }, std::chrono::seconds(5)))
      << stat;
}

}  // namespace
}  // namespace sievedem
