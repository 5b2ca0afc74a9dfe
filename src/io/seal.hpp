// The seal of a closed HDF5 file: a plain-text integrity header in the file's 512-byte user block,
// shared by the checkpoint and the run file (one implementation):
//   "<magic>\n"                       e.g. "sievedem-checkpoint", "sievedem-run"
//   "format_version <n>\n"
//   "size <20 digits>\n"              the file's length in bytes
//   "fnv1a64 <16 hex digits>\n"       FNV-1a 64 of the whole file, taken with these 16 digits read as '0'
// then NUL bytes up to 512. HDF5 ignores the user block (h5py and h5dump read the file as usual).
//
// A file is sealed once it is closed; a file still being written (or whose writer was killed) has a
// user block of NUL bytes: its seal is absent, which a reader may accept (the run file) or not (the
// checkpoint, always sealed before it is renamed into place).
#pragma once

#include <cstdint>
#include <string>

#include "io/hdf5_util.hpp"

namespace sievedem::io {

struct SealFormat {
  const char* magic;  // first header line without '\n', also the format tag: "sievedem-checkpoint"
  const char* kind;   // in messages: "checkpoint", "run file"
  uint64_t version;   // the header's format_version
};

// The user block size a sealable file must be created with (H5Pset_userblock).
inline constexpr hsize_t kSealUserBlock = 512;

// FNV-1a 64 (Fowler, Noll, Vo), 64-bit variant; words are hashed little-endian whatever the host.
class Fnv1a64 {
 public:
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) hash_ = (hash_ ^ p[i]) * 1099511628211ULL;
  }
  void word(uint64_t value) {
    unsigned char le[8];
    for (int i = 0; i < 8; ++i) le[i] = static_cast<unsigned char>(value >> (8 * i));
    bytes(le, sizeof le);
  }
  void text(const std::string& s) {
    word(s.size());
    bytes(s.data(), s.size());
  }
  uint64_t value() const { return hash_; }

 private:
  uint64_t hash_ = 14695981039346656037ULL;
};

// Writes the header into the user block of the closed HDF5 file at path and fsyncs it. Throws IoError
// when the file has no HDF5 superblock right after a 512-byte user block.
void seal_file(const std::string& path, const SealFormat& format);

// Reads the whole regular file (IoError "<path>: cannot open <kind>: ...").
std::string read_whole_file(const std::string& path, const SealFormat& format);

// Checks a whole file image against its seal; returns normally only for an intact, sealed file.
// Throws IoError naming path and the fault: empty, not this format (an HDF5 file without the header
// is "an HDF5 file without the <kind> header"), truncated, header damaged, unknown format_version,
// size or checksum mismatch.
void verify_seal(const std::string& bytes, const std::string& path, const SealFormat& format);

enum class Seal {
  intact,    // sealed and the checksum matches
  absent,    // a NUL user block before the superblock (being written, or the writer was killed), or an
             // HDF5 file without a user block (written before run files were sealed)
};
// The same check streamed from disk, for files too large to hold in memory; an absent seal is
// returned, not refused. Any other fault throws as verify_seal does.
Seal verify_seal_of_file(const std::string& path, const SealFormat& format);

}  // namespace sievedem::io
