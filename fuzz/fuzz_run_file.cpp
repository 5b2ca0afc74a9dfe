// libFuzzer target: read_run_measurements (the run-file reader of `sievedem compare`) on arbitrary bytes
// written to a file. Every input must be read or refused with an IoError (a broken seal, a foreign or
// malformed file, missing or inconsistent datasets) or a std::runtime_error naming the file (data the
// comparison cannot use); any other exception, a crash or a sanitizer report is a finding.
// A sealed input (header "sievedem-run") is checked before HDF5 parses it, so its mutations mostly stop
// at the checksum; an unsealed one (a NUL user block, as a run still being written or killed leaves it,
// or no user block) goes to libhdf5 unchecked: that is where this target finds faults (libhdf5 1.10's
// own: fuzz/known/fuzz_run_file/, and scripts/ci-fuzz.sh on its allocation cap).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <typeinfo>

#include "io/hdf5_util.hpp"
#include "analysis/run_measurements.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/sievedem-fuzz-run-" + std::to_string(::getpid()) + ".h5";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  try {
    sievedem::read_run_measurements(path);
  } catch (const sievedem::io::IoError&) {
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).find(path) == std::string::npos) {
      std::fprintf(stderr, "read_run_measurements threw a %s not naming the file: %s\n", typeid(e).name(), e.what());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "read_run_measurements threw a %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
  return 0;
}
