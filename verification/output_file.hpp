// The verification programs' output files: the folder given by --out is created if missing, and a
// file that cannot be opened ends the program with exit 2 and its path, instead of a table silently
// not written behind a "wrote …" line and exit 0.
#pragma once
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

namespace sievedem::verification {

inline std::ofstream open_output(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  std::ofstream f(path);
  if (!f) {
    std::fprintf(stderr, "error: cannot write %s%s%s (give --out a folder that can be written)\n", path.c_str(),
                 ec ? ": " : "", ec ? ec.message().c_str() : "");
    std::exit(2);
  }
  return f;
}

}  // namespace sievedem::verification
