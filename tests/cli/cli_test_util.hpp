// Helpers for the tests that drive the `sievedem` command (SIEVEDEM_BINARY): run it and collect the
// exit code and stderr, start it in the background, mount a small tmpfs (a full disk).
#pragma once

#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace sievedem::testing_cli {

namespace fs = std::filesystem;

inline std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

inline std::string source(const std::string& rel) { return std::string(SIEVEDEM_SOURCE_DIR) + "/" + rel; }

// A fresh folder under the temporary directory, removed by the destructor.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name) {
    path = fs::temp_directory_path() / ("sievedem-cli-" + name + "-" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

struct Result {
  int rc = -1;      // exit code, or 128 + signal
  std::string err;  // stderr
  std::string out;  // stdout
};

inline int decode(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return -1;
}

// Runs `sievedem ARGS` (ARGS is shell text) and waits.
inline Result run_cli(const std::string& args, const fs::path& dir) {
  const fs::path err = dir / "cli-stderr.txt", out = dir / "cli-stdout.txt";
  const std::string cmd =
      "'" + std::string(SIEVEDEM_BINARY) + "' " + args + " > '" + out.string() + "' 2> '" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  // system() runs /bin/sh -c: a child killed by a signal comes back as the shell's exit code 128 + n.
  return {decode(status), slurp(err), slurp(out)};
}

// `sievedem` started in the background with stdout and stderr to `log`.
struct Background {
  pid_t pid = -1;
  Background(const std::vector<std::string>& args, const fs::path& log) {
    std::vector<std::string> a = {SIEVEDEM_BINARY};
    a.insert(a.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    const std::string log_path = log.string();
    pid = ::fork();
    if (pid == 0) {
      FILE* f = std::freopen(log_path.c_str(), "w", stdout);
      if (f) ::dup2(::fileno(stdout), 2);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
  }
  // Exit code (128 + signal when killed), or -1 when it has not ended within `timeout`.
  int wait(std::chrono::duration<double> timeout = std::chrono::seconds(120)) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < until) {
      int status = 0;
      const pid_t r = ::waitpid(pid, &status, WNOHANG);
      if (r == pid) {
        pid = -1;
        return decode(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1;
  }
  ~Background() {
    if (pid > 0) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
};

// Waits until `done()` or the timeout; returns done().
template <class F>
bool wait_for(F done, std::chrono::duration<double> timeout = std::chrono::seconds(60)) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

inline bool process_alive(pid_t pid) { return pid > 0 && ::kill(pid, 0) == 0; }

// A tmpfs of `size` (e.g. "700k") mounted on a fresh folder: a disk that fills. Unmounted by the
// destructor. `ok` is false where mounting is impossible (not root, no CAP_SYS_ADMIN): skip then.
struct SmallDisk {
  fs::path path;
  bool ok = false;
  SmallDisk(const fs::path& where, const std::string& size) : path(where) {
    fs::create_directories(path);
    ok = ::mount("tmpfs", path.c_str(), "tmpfs", 0, ("size=" + size).c_str()) == 0;
  }
  ~SmallDisk() {
    if (ok) ::umount2(path.c_str(), MNT_DETACH);
  }
};

}  // namespace sievedem::testing_cli
