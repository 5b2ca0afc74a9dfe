// The progress display: a line cut to the terminal's width, no time-left estimate for a phase of
// unknown length, never a negative estimate, and "done in" at the end.
#include "cli/progress.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>

namespace sievedem::cli {
namespace {

// Visible characters of the last redrawn line of a bar's output ("\r" starts one; "\033[K" ends it).
std::size_t last_line_width(const std::string& out) {
  const std::size_t r = out.rfind('\r');
  std::string line = out.substr(r == std::string::npos ? 0 : r + 1);
  const std::size_t esc = line.find("\033[K");
  if (esc != std::string::npos) line.resize(esc);
  std::size_t n = 0;
  for (unsigned char c : line) n += (c & 0xC0) != 0x80;
  return n;
}

TEST(Progress, ABarFitsTheTerminalWidth) {
  ::setenv("COLUMNS", "50", 1);  // stderr is not a terminal here: the width comes from COLUMNS
  Progress p("shake", "bar");
  ::testing::internal::CaptureStderr();
  p.update(0.5, "t = 1.0000 s, m_t = 19.54, N_on = 597, and a long tail that would wrap in 50 columns");
  const std::string out = ::testing::internal::GetCapturedStderr();
  ::unsetenv("COLUMNS");
  EXPECT_LE(last_line_width(out), 49u) << out;
  EXPECT_NE(out.find("shake ["), std::string::npos) << out;
}

TEST(Progress, APhaseOfUnknownLengthShowsNoEstimateAndTheEndSaysDone) {
  Progress p("pour: settling", "lines");
  ::testing::internal::CaptureStderr();
  p.update(std::nan(""), "t = 0.105 of at most 2 s");
  p.finish();
  const std::string out = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(out.find("left"), std::string::npos) << out;
  EXPECT_EQ(out.find("nan"), std::string::npos) << out;
  EXPECT_NE(out.find("pour: settling: 0 s elapsed  t = 0.105 of at most 2 s"), std::string::npos) << out;
  EXPECT_NE(out.find("pour: settling: done in"), std::string::npos) << out;
  EXPECT_EQ(out.find("-0"), std::string::npos) << out;
}

}  // namespace
}  // namespace sievedem::cli
