#include "cli/progress.hpp"

#include <fmt/format.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace sievedem::cli {

namespace {

// Columns of the terminal on stderr, else $COLUMNS, else 80 on a terminal that does not say, and
// no limit (0) when stderr is a file: a redrawn line longer than the terminal wraps, and every
// redraw then starts a new line; a file keeps the whole line.
int terminal_columns() {
  winsize ws{};
  if (::ioctl(STDERR_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0) return ws.ws_col;
  if (const char* c = std::getenv("COLUMNS")) {
    const int n = std::atoi(c);
    if (n > 0) return n;
  }
  return ::isatty(STDERR_FILENO) ? 80 : 0;
}

// Cut to at most `columns` characters (UTF-8 aware: a continuation byte does not count); < 1: whole.
std::string fit(const std::string& s, int columns) {
  if (columns < 1) return s;
  int seen = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if ((static_cast<unsigned char>(s[k]) & 0xC0) == 0x80) continue;
    if (++seen > columns) return s.substr(0, k);
  }
  return s;
}

}  // namespace

Progress::Progress(std::string label, std::string mode)
    : label_(std::move(label)), start_(std::chrono::steady_clock::now()) {
  if (mode == "none") quiet_ = true;
  else if (mode == "bar") bar_ = true;
  else if (mode == "auto") bar_ = ::isatty(STDERR_FILENO);
}

void Progress::update(double f, const std::string& detail) {
  if (quiet_) return;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  // f not finite: a phase whose end is not known in advance (a pour stops once settled): no
  // fraction, no estimate of the time left.
  const bool known = std::isfinite(f);
  const double eta = known && f > 1e-6 ? std::max(0.0, wall * (1 - f) / f) : 0;
  if (bar_) {
    std::string line;
    if (known) {
      const int width = 20, filled = static_cast<int>(std::lround(std::clamp(f, 0.0, 1.0) * width));
      line = fmt::format("{} [{}{}] {:3.0f}% {:.0f} s, ~{:.0f} s left  {}", label_, std::string(filled, '#'),
                         std::string(width - filled, '.'), 100 * f, wall, eta, detail);
    } else {
      line = fmt::format("{}  {:.0f} s  {}", label_, wall, detail);
    }
    fmt::print(stderr, "\r{}\033[K", fit(line, terminal_columns() - 1));
    std::fflush(stderr);
    return;
  }
  if (known) {
    const int decile = static_cast<int>(std::floor(f * 10 + 1e-9));
    if (decile > last_decile_) {
      last_decile_ = decile;
      fmt::print(stderr, "{}: {:3d}%  {:.0f} s elapsed, ~{:.0f} s left  {}\n", label_, decile * 10, wall, eta, detail);
    }
  } else if (wall >= next_line_s_) {
    next_line_s_ = wall + 5.0;
    fmt::print(stderr, "{}: {:.0f} s elapsed  {}\n", label_, wall, detail);
  }
}

void Progress::finish(const std::string& detail) {
  if (quiet_) return;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::string line = fmt::format("{}: done in {:.0f} s  {}", label_, wall, detail);
  if (bar_) fmt::print(stderr, "\r{}\033[K\n", fit(line, terminal_columns() - 1));
  else fmt::print(stderr, "{}\n", line);
}

}  // namespace sievedem::cli
