#include "io/checkpoint.hpp"

#include "io/seal.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <fmt/ranges.h>  // fmt::join (moved here in fmt 11)
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <set>

namespace sievedem::io {

namespace {

constexpr const char* kFormat = "sievedem-checkpoint";
// 2: the Walton–Braun history's t_star holds τ* = T*/(μN) (1 held T* in newtons, which a version-2
// reader would take for τ*), and the run file's profile and snapshot counts are recorded.
// 3: the monitor's zone sums hold the kinetic and contact stress tensors (6 components each per
// zone, diagnose/zone_profiles.hpp): a version-2 monitor has fewer values and is refused.
constexpr uint64_t kFormatVersion = 3;
constexpr const char* kChecksumAttribute = "content_fnv1a64";
constexpr const char* kSections[] = {"real", "integer", "text", "scalar"};

constexpr SealFormat kSeal{kFormat, "checkpoint", kFormatVersion};

uint64_t bits_of(double x) {
  uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  return bits;
}

std::string errno_text() { return std::strerror(errno); }

// Opens the bytes as an HDF5 file in memory (core driver, no backing store). The image gets a name below
// the regular file at path, where nothing can exist: the core driver refuses a name that exists on disk.
File open_image(const std::string& bytes, const std::string& path) {
  silence_hdf5_errors();
  PropertyList access(check(H5Pcreate(H5P_FILE_ACCESS), "H5Pcreate", path));
  check(H5Pset_fapl_core(access.get(), 1 << 16, false), "H5Pset_fapl_core", path);
  // H5Pset_file_image copies the buffer; it does not write through the pointer.
  check(H5Pset_file_image(access.get(), const_cast<char*>(bytes.data()), bytes.size()), "H5Pset_file_image",
        path);
  const std::string image_name = path + "/memory-image";
  return File(check(H5Fopen(image_name.c_str(), H5F_ACC_RDONLY, access.get()), "H5Fopen", path));
}

void check_names(const Checkpoint& cp, const std::string& path) {
  auto each = [&](const auto& section, const char* what) {
    for (const auto& entry : section) check_link_name(entry.first, what, path);
  };
  each(cp.real, "checkpoint real name");
  each(cp.integer, "checkpoint integer name");
  each(cp.text, "checkpoint text name");
  each(cp.scalar, "checkpoint scalar name");
  for (const auto& [name, value] : cp.text)
    if (value.find('\0') != std::string::npos)
      throw IoError(fmt::format("{}: checkpoint text '{}' contains a NUL character", path, name));
}

void write_contents(hid_t file, const Checkpoint& cp, const std::string& path) {
  write_string_attribute(file, "format", kFormat, path);
  write_int64_attribute(file, "format_version", static_cast<int64_t>(kFormatVersion), path);
  write_uint64_attribute(file, kChecksumAttribute, content_checksum(cp), path);
  Group real = create_group(file, "real", path);
  for (const auto& [name, values] : cp.real)
    write_double_array(real.get(), name, {values.size()}, values.data(), path);
  Group integer = create_group(file, "integer", path);
  for (const auto& [name, values] : cp.integer)
    write_int64_array(integer.get(), name, {values.size()}, values.data(), path);
  Group text = create_group(file, "text", path);
  for (const auto& [name, value] : cp.text) write_string_dataset(text.get(), name, value, path);
  Group scalar = create_group(file, "scalar", path);
  for (const auto& [name, value] : cp.scalar) write_double_array(scalar.get(), name, {}, &value, path);
}

void require_rank(const std::vector<hsize_t>& dims, std::size_t rank, const char* section,
                  const std::string& name, const std::string& path) {
  if (dims.size() != rank)
    throw IoError(fmt::format("{}: checkpoint dataset /{}/{} has rank {}, expected {}", path, section, name,
                              dims.size(), rank));
}

Checkpoint read_contents(hid_t file, const std::string& path) {
  const std::string format = read_string_attribute(file, "format", path);
  if (format != kFormat)
    throw IoError(
        fmt::format("{}: not a sievedem checkpoint: format is '{}', expected '{}'", path, format, kFormat));
  const int64_t version = read_int64_attribute(file, "format_version", path);
  if (version != static_cast<int64_t>(kFormatVersion))
    throw IoError(fmt::format("{}: checkpoint format_version {} is not known to this build, which reads {}",
                              path, version, kFormatVersion));
  const std::vector<std::string> root = link_names(file, path);
  const std::set<std::string> expected(std::begin(kSections), std::end(kSections));
  if (std::set<std::string>(root.begin(), root.end()) != expected)
    throw IoError(fmt::format("{}: checkpoint root holds [{}], expected exactly real, integer, text, scalar",
                              path, fmt::join(root, ", ")));

  Checkpoint cp;
  std::vector<hsize_t> dims;
  Group real = open_group(file, "real", path);
  for (const std::string& name : link_names(real.get(), path)) {
    cp.real[name] = read_double_array(real.get(), name, path, &dims);
    require_rank(dims, 1, "real", name, path);
  }
  Group integer = open_group(file, "integer", path);
  for (const std::string& name : link_names(integer.get(), path)) {
    cp.integer[name] = read_int64_array(integer.get(), name, path, &dims);
    require_rank(dims, 1, "integer", name, path);
  }
  Group text = open_group(file, "text", path);
  for (const std::string& name : link_names(text.get(), path))
    cp.text[name] = read_string_dataset(text.get(), name, path);
  Group scalar = open_group(file, "scalar", path);
  for (const std::string& name : link_names(scalar.get(), path)) {
    const std::vector<double> value = read_double_array(scalar.get(), name, path, &dims);
    require_rank(dims, 0, "scalar", name, path);
    if (value.size() != 1)
      throw IoError(fmt::format("{}: checkpoint dataset /scalar/{} holds {} values, expected 1", path, name,
                                value.size()));
    cp.scalar[name] = value[0];
  }

  const uint64_t stored = read_uint64_attribute(file, kChecksumAttribute, path);
  const uint64_t actual = content_checksum(cp);
  if (stored != actual)
    throw IoError(
        fmt::format("{}: checkpoint damaged: content checksum {:016x} does not match the recorded {:016x}",
                    path, actual, stored));
  return cp;
}

void fsync_directory_of(const std::string& path) {
  std::string dir = std::filesystem::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;  // the rename is done; only its durability across a power cut is left to the OS
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

bool Checkpoint::operator==(const Checkpoint& other) const {
  auto same_doubles = [](const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
  };
  if (real.size() != other.real.size() || integer != other.integer || text != other.text ||
      scalar.size() != other.scalar.size())
    return false;
  for (auto a = real.begin(), b = other.real.begin(); a != real.end(); ++a, ++b)
    if (a->first != b->first || !same_doubles(a->second, b->second)) return false;
  for (auto a = scalar.begin(), b = other.scalar.begin(); a != scalar.end(); ++a, ++b)
    if (a->first != b->first || bits_of(a->second) != bits_of(b->second)) return false;
  return true;
}

uint64_t content_checksum(const Checkpoint& cp) {
  Fnv1a64 h;
  h.text("real");
  h.word(cp.real.size());
  for (const auto& [name, values] : cp.real) {
    h.text(name);
    h.word(values.size());
    for (double x : values) h.word(bits_of(x));
  }
  h.text("integer");
  h.word(cp.integer.size());
  for (const auto& [name, values] : cp.integer) {
    h.text(name);
    h.word(values.size());
    for (int64_t x : values) h.word(static_cast<uint64_t>(x));
  }
  h.text("text");
  h.word(cp.text.size());
  for (const auto& [name, value] : cp.text) {
    h.text(name);
    h.text(value);
  }
  h.text("scalar");
  h.word(cp.scalar.size());
  for (const auto& [name, value] : cp.scalar) {
    h.text(name);
    h.word(1);
    h.word(bits_of(value));
  }
  return h.value();
}

void detail::seal_checkpoint_file(const std::string& path) { seal_file(path, kSeal); }

void write_checkpoint(const std::string& path, const Checkpoint& checkpoint) {
  silence_hdf5_errors();
  check_names(checkpoint, path);
  const std::string temp = fmt::format("{}.tmp.{}", path, ::getpid());
  bool created = false;
  try {
    PropertyList create(check(H5Pcreate(H5P_FILE_CREATE), "H5Pcreate", temp));
    check(H5Pset_userblock(create.get(), detail::kCheckpointUserBlock), "H5Pset_userblock", temp);
    File file = create_file(temp, create.get(), H5P_DEFAULT);
    created = true;
    write_contents(file.get(), checkpoint, temp);
    check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "H5Fflush", temp);
    file.close("H5Fclose", temp);
    detail::seal_checkpoint_file(temp);
    if (std::rename(temp.c_str(), path.c_str()) != 0)
      throw IoError(fmt::format("{}: cannot rename {} over it: {}", path, temp, errno_text()));
  } catch (...) {
    if (created) std::remove(temp.c_str());
    throw;
  }
  fsync_directory_of(path);
}

Checkpoint read_checkpoint(const std::string& path) {
  const std::string bytes = read_whole_file(path, kSeal);
  verify_seal(bytes, path, kSeal);
  // Parse exactly the bytes that were verified, from memory: the file may not change under us.
  File file = open_image(bytes, path);
  return read_contents(file.get(), path);
}

}  // namespace sievedem::io
