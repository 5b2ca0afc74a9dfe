#include "cli/progress.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace sievedem::cli {

Progress::Progress(std::string label, std::string mode)
    : label_(std::move(label)), start_(std::chrono::steady_clock::now()) {
  if (mode == "none") quiet_ = true;
  else if (mode == "bar") bar_ = true;
  else if (mode == "auto") bar_ = ::isatty(STDERR_FILENO);
}

void Progress::update(double f, const std::string& detail) {
  if (quiet_) return;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double eta = f > 1e-6 ? wall * (1 - f) / f : 0;
  if (bar_) {
    const int width = 30, filled = static_cast<int>(std::lround(f * width));
    fmt::print(stderr, "\r{} [{}{}] {:5.1f}%  {:.0f} s, ~{:.0f} s left  {}\033[K", label_, std::string(filled, '#'),
               std::string(width - filled, '.'), 100 * f, wall, eta, detail);
    std::fflush(stderr);
  } else {
    const int decile = static_cast<int>(std::floor(f * 10 + 1e-9));
    if (decile > last_decile_) {
      last_decile_ = decile;
      fmt::print(stderr, "{}: {:3d}%  {:.0f} s elapsed, ~{:.0f} s left  {}\n", label_, decile * 10, wall, eta, detail);
    }
  }
}

void Progress::finish(const std::string& detail) {
  if (quiet_) return;
  update(1.0, detail);
  if (bar_) fmt::print(stderr, "\n");
}

}  // namespace sievedem::cli
