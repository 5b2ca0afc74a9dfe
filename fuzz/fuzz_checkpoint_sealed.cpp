// libFuzzer target: read_checkpoint on arbitrary bytes behind a valid integrity header. The input is the
// file after its 512-byte user block (an HDF5 image); the target seals it as write_checkpoint does, so
// the HDF5 parser and the schema and content-checksum checks run on it. Every input must be read or
// refused with an IoError. A finding here needs a sealed file with malformed HDF5 inside: a writer bug
// or a forged header, not damage (damage fails the checksum first).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <typeinfo>

#include "io/checkpoint.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/sievedem-fuzz-sealed-" + std::to_string(::getpid()) + ".h5";
  static const char kSignature[] = "\x89HDF\r\n\x1a\n";
  if (size < 8 || std::string(reinterpret_cast<const char*>(data), 8) != std::string(kSignature, 8)) return 0;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  const std::string block(sievedem::io::detail::kCheckpointUserBlock, '\0');
  std::fwrite(block.data(), 1, block.size(), f);
  if (std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  try {
    sievedem::io::detail::seal_checkpoint_file(path);
    sievedem::io::read_checkpoint(path);
  } catch (const sievedem::io::IoError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "read_checkpoint threw a %s, not an IoError: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
  return 0;
}
