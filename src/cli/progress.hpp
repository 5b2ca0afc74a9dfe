// Progress display: a redrawn bar on a terminal, a line every 10 % otherwise.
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
  std::chrono::steady_clock::time_point start_;
};

}  // namespace sievedem::cli
