// libFuzzer target: read_checkpoint on arbitrary bytes written to a file. Every input must be read or
// refused with an IoError; any other exception, a crash or a sanitizer report is a finding.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <typeinfo>

#include "io/checkpoint.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/sievedem-fuzz-checkpoint-" + std::to_string(::getpid()) + ".h5";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  try {
    sievedem::io::read_checkpoint(path);
  } catch (const sievedem::io::IoError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "read_checkpoint threw a %s, not an IoError: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
  return 0;
}
