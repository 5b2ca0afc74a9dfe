// A checkpoint: named arrays and strings, written atomically and read back bit for bit or not at all.
//
// File layout (HDF5, readable by h5py):
//   user block (first 512 bytes)  integrity header (the seal, io/seal.hpp), plain text:
//                                   "sievedem-checkpoint\n"
//                                   "format_version 3\n"
//                                   "size <20 digits>\n"          the file's length in bytes
//                                   "fnv1a64 <16 hex digits>\n"    FNV-1a 64 of the whole file, taken with
//                                                                  these 16 digits read as '0'
//                                 then NUL bytes up to 512.
//   /                             attributes format = "sievedem-checkpoint", format_version = 3,
//                                 content_fnv1a64 (uint64, see content_checksum)
//   /real/<name>                  1-D H5T_IEEE_F64LE
//   /integer/<name>               1-D H5T_STD_I64LE
//   /text/<name>                  scalar fixed-length UTF-8 string
//   /scalar/<name>                scalar H5T_IEEE_F64LE
//
// read_checkpoint checks the integrity header over the raw bytes before HDF5 parses any of them, so a
// truncated, overwritten or bit-flipped file is refused with an IoError and never reaches the HDF5
// parser; the content checksum then checks the values HDF5 decoded.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "io/hdf5_util.hpp"

namespace sievedem::io {

struct Checkpoint {
  std::map<std::string, std::vector<double>> real;      // e.g. "state", "diameter", contact history fields
  std::map<std::string, std::vector<int64_t>> integer;  // e.g. "id", "pair_i", "pair_j", "flags"
  std::map<std::string, std::string> text;              // e.g. "scene", "rng" (no NUL characters)
  std::map<std::string, double> scalar;                 // e.g. "time", "step"

  bool operator==(const Checkpoint& other) const;  // bitwise on the doubles: NaN == NaN, 0.0 != -0.0
  bool operator!=(const Checkpoint& other) const { return !(*this == other); }
};

// Writes path + ".tmp.<pid>", flushes and closes it, writes the integrity header, fsyncs, then renames it
// over path (and fsyncs the directory). On any failure the temporary is removed, an existing file at path
// is left as it was, and IoError is thrown. Names must be valid HDF5 names (non-empty, no '/', not ".").
void write_checkpoint(const std::string& path, const Checkpoint& checkpoint);

// Reads a checkpoint written by write_checkpoint. Throws IoError naming the file and the fault: missing or
// unreadable, not a checkpoint, truncated, damaged (integrity or content checksum), unknown format_version,
// or an object or type the schema does not allow.
Checkpoint read_checkpoint(const std::string& path);

// FNV-1a 64 over the checkpoint's contents in a defined order: for each section real, integer, text,
// scalar: the section name, its entry count, then per entry (in byte order of name) the name length, the
// name, the element count and the elements as little-endian 8-byte words (the bytes, for text). Counts
// and lengths are little-endian uint64.
uint64_t content_checksum(const Checkpoint& checkpoint);

namespace detail {
// Writes the integrity header into the 512-byte user block of the closed HDF5 file at path and fsyncs it.
// write_checkpoint uses it; tests use it to build well-sealed files that break the schema.
void seal_checkpoint_file(const std::string& path);
// The user block size a sealable file must be created with (H5Pset_userblock).
inline constexpr hsize_t kCheckpointUserBlock = 512;  // = kSealUserBlock (io/seal.hpp)
}  // namespace detail

}  // namespace sievedem::io
