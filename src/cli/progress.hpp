// Progress display: a redrawn bar on a terminal (cut to its width), a line every 10 % otherwise; a
// phase of unknown length (fraction NaN) shows the elapsed time and its detail only.
#pragma once
#include <chrono>
#include <string>

namespace sievedem::cli {

class Progress {
 public:
  Progress(std::string label, std::string mode);  // mode: auto | bar | lines | none
  void update(double fraction, const std::string& detail = "");
  void finish(const std::string& detail = "");

 private:
  std::string label_;
  bool bar_ = false, quiet_ = false;
  int last_decile_ = -1;
  double next_line_s_ = 0;  // lines mode, unknown length: the next line after this wall time
  std::chrono::steady_clock::time_point start_;
};

}  // namespace sievedem::cli
