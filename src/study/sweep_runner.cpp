#include "study/sweep_runner.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <thread>

#include "io/folder_lock.hpp"
#include "io/text_output.hpp"
#include "study/case_result.hpp"
#include "study/replica_summary.hpp"
#include "study/sweep_index.hpp"

extern char** environ;

namespace sievedem::sweep {

namespace fs = std::filesystem;

namespace {

// What a case or pour was run with: its command line after the binary, with the sweep's output
// folder written as <out> (the folder may move), and the base scene's text. Recorded beside the
// results, so that a sweep run again into the same folder reuses a result only if it would be the
// same run, and refuses (rather than mixes in or overwrites) results of other settings.
constexpr const char* kRecipeFile = "sweep-recipe.txt";

std::string recipe_of(const std::vector<std::string>& cmd, const fs::path& out, const std::string& scene_text) {
  std::string r;
  const std::string prefix = out.string();
  for (std::size_t k = 1; k < cmd.size(); ++k) {
    std::string a = cmd[k];
    for (std::size_t at = a.find(prefix); at != std::string::npos; at = a.find(prefix, at + 5))
      a.replace(at, prefix.size(), "<out>");
    r += a + "\n";
  }
  return r + "--- base scene\n" + scene_text;
}

// A result folder that holds a result is reused only when its recipe is this run's.
void require_same_recipe(const fs::path& dir, const std::string& recipe, const char* what) {
  const std::string recorded = read_file_text((dir / kRecipeFile).string());
  if (recorded == recipe) return;
  throw std::runtime_error(fmt::format(
      "{}: this {} was run {} (recorded in {}): its result is not reused or overwritten; give the sweep a "
      "new -o folder, or remove {} to run it again",
      dir.string(), what, recorded.empty() ? "by an older sievedem that recorded no settings" : "with other settings",
      kRecipeFile, dir.string()));
}

// Waits (up to `patience`) until no process holds dir's lock: the cases of a sweep that was killed a
// moment ago are dying (PR_SET_PDEATHSIG) and release their folders as they go. The pid of a holder that
// stays is returned (0: the folder is free).
pid_t wait_for_free_folder(const fs::path& dir, std::chrono::milliseconds patience = std::chrono::seconds(10)) {
  const auto until = std::chrono::steady_clock::now() + patience;
  for (;;) {
    pid_t holder = 0;
    if (io::FolderLock::try_acquire(dir.string(), &holder)) return 0;  // released at once: the case takes it
    if (std::chrono::steady_clock::now() > until) return holder > 0 ? holder : -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

}  // namespace

std::vector<int> run_processes(const std::vector<std::vector<std::string>>& commands,
                               const std::vector<std::string>& logs, int jobs,
                               const std::function<void(std::size_t, int)>& on_exit, const volatile bool* stop,
                               const std::function<void(std::size_t)>& on_start, const std::function<void()>& on_idle) {
  std::vector<int> codes(commands.size(), -1);
  jobs = std::max(1, jobs);
  // The children's environment: ours without the MPI launcher's variables (a case is not an MPI rank).
  std::vector<std::string> env_store;
  for (char** e = environ; e && *e; ++e) {
    const std::string s = *e;
    if (s.rfind("OMPI_", 0) == 0 || s.rfind("PMIX_", 0) == 0 || s.rfind("PMI_", 0) == 0) continue;
    env_store.push_back(s);
  }
  std::vector<char*> envp;
  for (auto& s : env_store) envp.push_back(s.data());
  envp.push_back(nullptr);

  std::map<pid_t, std::size_t> running;
  std::size_t next = 0;
  bool stopping = false;
  while (next < commands.size() || !running.empty()) {
    if (stop && *stop && !stopping) {
      stopping = true;
      for (const auto& [pid, i] : running) ::kill(pid, SIGTERM);
    }
    while (!stopping && next < commands.size() && static_cast<int>(running.size()) < jobs) {
      const std::size_t i = next++;
      std::vector<std::string> args = commands[i];
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      const std::string log = i < logs.size() ? logs[i] : "/dev/null";
      const pid_t parent = ::getpid();
      // fork + exec (not posix_spawn): the child must die with this process. Only async-signal-safe
      // calls between fork and exec; everything they use is prepared above.
      const pid_t pid = ::fork();
      if (pid == 0) {
        // A sweep killed by SIGKILL takes its cases with it: a resumed sweep must not find them still
        // writing into the folders it starts them in again. getppid() after prctl closes the race
        // with a parent that died before the prctl.
        if (::prctl(PR_SET_PDEATHSIG, SIGKILL) != 0 || ::getppid() != parent) ::_exit(128 + SIGKILL);
        const int out = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int in = ::open("/dev/null", O_RDONLY);
        if (out < 0 || in < 0 || ::dup2(out, 1) < 0 || ::dup2(out, 2) < 0 || ::dup2(in, 0) < 0) ::_exit(127);
        if (out > 2) ::close(out);
        if (in > 2) ::close(in);
        ::execve(argv[0], argv.data(), envp.data());
        ::_exit(127);
      }
      if (pid < 0) {
        codes[i] = 127;
        if (on_exit) on_exit(i, 127);
        continue;
      }
      running.emplace(pid, i);
      if (on_start) on_start(i);
    }
    if (stopping && next < commands.size()) next = commands.size();  // the rest stay -1 (not run)
    if (running.empty()) break;
    bool reaped = false;
    for (auto it = running.begin(); it != running.end();) {
      int status = 0;
      const pid_t r = ::waitpid(it->first, &status, WNOHANG);
      if (r == it->first) {
        const int code = WIFEXITED(status) ? WEXITSTATUS(status) : (WIFSIGNALED(status) ? 128 + WTERMSIG(status) : 1);
        codes[it->second] = code;
        if (on_exit) on_exit(it->second, code);
        it = running.erase(it);
        reaped = true;
      } else {
        ++it;
      }
    }
    if (on_idle) on_idle();
    if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return codes;
}

std::string eta_text(std::size_t finished, std::size_t total, double wall_seconds, int jobs) {
  if (finished == 0 || finished >= total) return "";
  // Each of the remaining runs takes the mean of the finished ones; `jobs` of them run at once.
  const double t = wall_seconds / finished * static_cast<double>(total - finished) / std::max(1, jobs);
  if (t < 90) return fmt::format(", ~{:.0f} s left", t);
  if (t < 5400) return fmt::format(", ~{:.0f} min left", t / 60);
  return fmt::format(", ~{:.1f} h left", t / 3600);
}

namespace {

// Progress of one run_processes batch: start and finish lines with "k of K" and the estimate, and a
// heartbeat naming the running processes.
class BatchProgress {
 public:
  BatchProgress(const Options& opt, std::string what, std::vector<std::string> names)
      : opt_(opt), what_(std::move(what)), names_(std::move(names)), started_(names_.size()) {}
  void start(std::size_t k) {
    started_[k] = Clock::now();
    running_.push_back(k);
    say(fmt::format("{} {}: started ({} of {})", what_, names_[k], k + 1, names_.size()));
  }
  // The finish line's tail: "case k of K done, ~T left".
  std::string finish(std::size_t k) {
    running_.erase(std::remove(running_.begin(), running_.end(), k), running_.end());
    wall_ += seconds_since(started_[k]);
    ++finished_;
    return fmt::format("{} of {} {}s done{}", finished_, names_.size(), what_, eta());
  }
  void idle() {
    if (!opt_.progress || opt_.heartbeat_seconds <= 0 || running_.empty()) return;
    if (seconds_since(last_beat_) < opt_.heartbeat_seconds) return;
    last_beat_ = Clock::now();
    std::string list;
    for (std::size_t k : running_) list += fmt::format("{}{} ({:.0f} s)", list.empty() ? "" : ", ", names_[k], seconds_since(started_[k]));
    say(fmt::format("running {}: {}; {} of {} done{}", what_ + (running_.size() > 1 ? "s" : ""), list, finished_,
                    names_.size(), eta()));
  }

 private:
  using Clock = std::chrono::steady_clock;
  static double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
  std::string eta() const { return eta_text(finished_, names_.size(), wall_, opt_.jobs); }
  void say(const std::string& s) const {
    if (opt_.progress) opt_.progress(s);
  }
  const Options& opt_;
  std::string what_;
  std::vector<std::string> names_;
  std::vector<Clock::time_point> started_;
  std::vector<std::size_t> running_;
  std::size_t finished_ = 0;
  double wall_ = 0;
  Clock::time_point last_beat_ = Clock::now();
};

}  // namespace

Summary run(const Spec& spec, const Options& opt) {
  const auto t_start = std::chrono::steady_clock::now();
  auto log = [&](const std::string& s) {
    if (opt.log) opt.log(s);
  };
  // /proc/self/exe itself (not the path it links to): the children run this very image even when the
  // file has been rebuilt (replaced) while the sweep runs.
  const std::string binary = !opt.binary.empty() ? opt.binary
                             : opt.dry_run      ? fs::read_symlink("/proc/self/exe").string()
                                                : std::string("/proc/self/exe");
  const fs::path out = fs::absolute(opt.out);
  std::vector<PourJob> pours;
  const std::vector<Case> cases = expand(spec, &pours);
  // Every case's scene is read before any folder is made: bad input leaves nothing behind.
  validate(spec, cases, pours);
  Summary sum;
  sum.cases = static_cast<int>(cases.size());
  const bool mine_all = opt.ranks <= 1;
  auto mine = [&](std::size_t i) { return mine_all || static_cast<int>(i % opt.ranks) == opt.rank; };

  io::FolderLock sweep_lock;  // one sweep per folder (per rank set: ranks share the folder)
  if (!opt.dry_run) {
    fs::create_directories(out / "cases");
    if (opt.ranks <= 1) sweep_lock = io::FolderLock::acquire(out.string());
    if (opt.rank == 0) {
      const std::string text = read_file_text(spec.path);
      if (!text.empty()) write_file_atomically((out / "sweep.toml").string(), text);
    }
  }
  const std::vector<std::string> quiet = {"--no-plot", "--progress", "none"};
  const std::string scene_text = read_file_text(spec.scene);
  std::vector<std::string> packing_path(pours.size());
  for (std::size_t j = 0; j < pours.size(); ++j)
    packing_path[j] = (out / "packings" / pours[j].name / "packing.csv").string();
  auto pour_command = [&](std::size_t j) {
    std::vector<std::string> c = {binary, "pour", spec.scene, "-o", (out / "packings" / pours[j].name).string()};
    for (const auto& s : pours[j].sets) c.insert(c.end(), {"--set", s});
    c.insert(c.end(), quiet.begin(), quiet.end());
    c.insert(c.end(), opt.extra_args.begin(), opt.extra_args.end());
    return c;
  };
  auto case_command = [&](std::size_t i) {
    const Case& c = cases[i];
    std::vector<std::string> cmd = {binary, spec.command, spec.scene, "-o", (out / "cases" / c.name).string()};
    for (const auto& s : c.sets) cmd.insert(cmd.end(), {"--set", s});
    if (c.packing >= 0) {
      const std::string& p = packing_path[c.packing];
      if (spec.command == "shake") cmd.insert(cmd.end(), {"--from", p});
      else cmd.insert(cmd.end(), {"--set", "run.packing=\"" + p + "\""});
    }
    cmd.insert(cmd.end(), quiet.begin(), quiet.end());
    cmd.insert(cmd.end(), opt.extra_args.begin(), opt.extra_args.end());
    return cmd;
  };
  // 0. Results already in the folder are this sweep's own, or nothing runs (every rank checks all,
  // before any barrier, so that all refuse alike).
  for (std::size_t j = 0; j < pours.size(); ++j)
    if (fs::exists(packing_path[j]))
      require_same_recipe(out / "packings" / pours[j].name, recipe_of(pour_command(j), out, scene_text), "pour");
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const fs::path dir = out / "cases" / cases[i].name;
    if (case_complete(dir.string())) require_same_recipe(dir, recipe_of(case_command(i), out, scene_text), "case");
  }

  // 1. Shared packings, one pour per distinct value (round-robin over the ranks as well).
  {
    std::vector<std::vector<std::string>> cmds;
    std::vector<std::string> logs;
    std::vector<std::size_t> which;
    for (std::size_t j = 0; j < pours.size(); ++j) {
      if (fs::exists(packing_path[j]) || !mine(j)) continue;
      const fs::path tmp = out / "packings" / (pours[j].name + ".partial");
      std::vector<std::string> c = pour_command(j);
      const std::string recipe = recipe_of(c, out, scene_text);
      c[4] = tmp.string();  // poured into a partial folder, renamed when complete
      if (opt.dry_run) {
        std::string line;
        for (const auto& a : c) line += (line.empty() ? "" : " ") + a;
        log("pour: " + line);
        continue;
      }
      fs::create_directories(tmp);
      if (const pid_t holder = wait_for_free_folder(tmp)) {
        log(fmt::format("pour {}: not run: {} is in use by another sievedem (pid {})", pours[j].name, tmp.string(), holder));
        continue;
      }
      write_file_atomically((tmp / kRecipeFile).string(), recipe);
      cmds.push_back(c);
      logs.push_back((tmp / "sweep.log").string());
      which.push_back(j);
    }
    if (!cmds.empty()) {
      log(fmt::format("pouring {} packing(s), {} at a time", cmds.size(), opt.jobs));
      std::vector<std::string> names;
      for (std::size_t j : which) names.push_back(pours[j].name);
      BatchProgress progress(opt, "pour", names);
      run_processes(cmds, logs, opt.jobs, [&](std::size_t k, int code) {
        const std::string tail = progress.finish(k);
        const std::size_t j = which[k];
        const fs::path tmp = out / "packings" / (pours[j].name + ".partial");
        const fs::path dir = out / "packings" / pours[j].name;
        if (code == 0 && fs::exists(tmp / "packing.csv")) {
          std::error_code ec;
          fs::remove_all(dir, ec);
          fs::rename(tmp, dir);
          if (opt.progress) opt.progress(fmt::format("pour {}: done; {}", pours[j].name, tail));
        } else {
          log(fmt::format("pour {}: FAILED (exit {}; see {}/sweep.log)", pours[j].name, code, tmp.string()));
        }
      }, opt.stop, [&](std::size_t k) { progress.start(k); }, [&] { progress.idle(); });
    }
  }
  if (opt.barrier) opt.barrier();

  // 2. The cases of this rank that are not complete yet.
  {
    std::vector<std::vector<std::string>> cmds;
    std::vector<std::string> logs;
    std::vector<std::size_t> which;
    for (std::size_t i = 0; i < cases.size(); ++i) {
      if (!mine(i)) continue;
      const Case& c = cases[i];
      const fs::path dir = out / "cases" / c.name;
      if (case_complete(dir.string())) {  // checked above: run with the same settings
        ++sum.skipped;
        continue;
      }
      if (c.packing >= 0 && !opt.dry_run && !fs::exists(packing_path[c.packing])) {
        fs::create_directories(dir);
        write_file_atomically((dir / "sweep-exit").string(), "1\n");
        log(fmt::format("case {}: not run (its packing {} failed)", c.name, pours[c.packing].name));
        ++sum.failed;
        continue;
      }
      const std::vector<std::string> cmd = case_command(i);
      const std::string recipe = recipe_of(cmd, out, scene_text);
      if (opt.dry_run) {
        std::string line;
        for (const auto& a : cmd) line += (line.empty() ? "" : " ") + a;
        log(fmt::format("case {}: {}", c.name, line));
        continue;
      }
      fs::create_directories(dir);
      if (const pid_t holder = wait_for_free_folder(dir)) {
        log(fmt::format("case {}: not run: {} is in use by another sievedem (pid {})", c.name, dir.string(), holder));
        ++sum.failed;
        continue;
      }
      std::error_code ec;
      fs::remove(dir / "sweep-exit", ec);
      write_file_atomically((dir / kRecipeFile).string(), recipe);
      cmds.push_back(cmd);
      logs.push_back((dir / "sweep.log").string());
      which.push_back(i);
    }
    if (sum.skipped > 0) log(fmt::format("{} case(s) already complete, skipped", sum.skipped));
    if (!cmds.empty()) {
      log(fmt::format("running {} case(s), {} at a time{}", cmds.size(), opt.jobs,
                      opt.ranks > 1 ? fmt::format(" (rank {} of {})", opt.rank, opt.ranks) : std::string()));
      std::size_t done = 0;
      std::vector<std::string> names;
      for (std::size_t i : which) names.push_back(cases[i].name);
      BatchProgress progress(opt, "case", names);
      run_processes(cmds, logs, opt.jobs, [&](std::size_t k, int code) {
        const Case& c = cases[which[k]];
        const fs::path dir = out / "cases" / c.name;
        write_file_atomically((dir / "sweep-exit").string(), fmt::format("{}\n", code));
        ++done;
        const std::string tail = progress.finish(k);
        const bool ok = code == 0 && case_complete(dir.string());
        if (ok) ++sum.ran;
        else ++sum.failed;
        const std::string line =
            fmt::format("[{}/{}] {}: {}", done, cmds.size(), c.name,
                        ok                        ? "done; " + tail
                        : (opt.stop && *opt.stop) ? std::string("stopped (run the sweep again to resume)")
                                                  : fmt::format("FAILED (exit {}; see {}/sweep.log)", code, dir.string()));
        if (!ok) log(line);
        else if (opt.progress) opt.progress(line);
      }, opt.stop, [&](std::size_t k) { progress.start(k); }, [&] { progress.idle(); });
    }
  }
  if (opt.barrier) opt.barrier();

  // 3. The index, from what is on disk (every rank's cases), written by rank 0.
  if (opt.rank == 0 && !opt.dry_run) {
    std::vector<CaseResult> results;
    for (const Case& c : cases) results.push_back(analyse_case((out / "cases" / c.name).string()));
    write_index(out.string(), spec, cases, results);
    if (spec.replicas > 0) {
      write_cells(out.string(), spec, summarize_replicas(spec, cases, results));
      log(fmt::format("cells: {}/cells.csv (mean, sd, se and 95 % interval over {} replicas per cell)", out.string(),
                      spec.replicas));
    }
    int bad_cases = 0;
    for (const auto& r : results) bad_cases += r.status != "complete";
    sum.failed = bad_cases;
    log(fmt::format("index: {}/index.csv and {}/index.h5 ({} case(s), {} not complete)", out.string(), out.string(),
                    cases.size(), bad_cases));
  }
  sum.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return sum;
}

}  // namespace sievedem::sweep
