#include "io/checkpoint.hpp"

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
constexpr int64_t kFormatVersion = 1;
constexpr const char* kChecksumAttribute = "content_fnv1a64";
constexpr const char* kSections[] = {"real", "integer", "text", "scalar"};

// The integrity header's fixed layout (see checkpoint.hpp).
constexpr const char* kMagicLine = "sievedem-checkpoint\n";
constexpr std::size_t kSizeDigits = 20;
constexpr const char* kHashKey = "fnv1a64";
constexpr std::size_t kHashDigits = 16;
constexpr const char kHdf5Signature[] = "\x89HDF\r\n\x1a\n";
constexpr std::size_t kHdf5SignatureLength = 8;

// FNV-1a 64 (Fowler, Noll, Vo): offset basis and prime of the 64-bit variant.
constexpr uint64_t kFnvOffset = 14695981039346656037ULL;
constexpr uint64_t kFnvPrime = 1099511628211ULL;

class Fnv1a64 {
 public:
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) hash_ = (hash_ ^ p[i]) * kFnvPrime;
  }
  // An 8-byte word, little-endian whatever the host.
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
  uint64_t hash_ = kFnvOffset;
};

uint64_t bits_of(double x) {
  uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  return bits;
}

std::string errno_text() { return std::strerror(errno); }

// The header text with the given size and hash, NUL-padded to the user block; *digits_at is where the
// hash digits start.
std::string make_header(uint64_t size, uint64_t hash, std::size_t* digits_at) {
  const std::string head = fmt::format("{}format_version {}\nsize {:0{}d}\n{} ", kMagicLine, kFormatVersion,
                                       size, kSizeDigits, kHashKey);
  *digits_at = head.size();
  std::string header = fmt::format("{}{:0{}x}\n", head, hash, kHashDigits);
  header.resize(detail::kCheckpointUserBlock, '\0');
  return header;
}

uint64_t file_hash(const std::string& bytes, std::size_t digits_at) {
  Fnv1a64 h;
  h.bytes(bytes.data(), digits_at);
  const std::string zeros(kHashDigits, '0');
  h.bytes(zeros.data(), zeros.size());
  h.bytes(bytes.data() + digits_at + kHashDigits, bytes.size() - digits_at - kHashDigits);
  return h.value();
}

std::string read_whole_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError(fmt::format("{}: cannot open checkpoint: {}", path, errno_text()));
  struct stat info {};
  if (::fstat(fd, &info) != 0 || !S_ISREG(info.st_mode)) {
    ::close(fd);
    throw IoError(fmt::format("{}: cannot read checkpoint: not a regular file", path));
  }
  std::string bytes;
  bytes.reserve(static_cast<std::size_t>(info.st_size));
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = errno_text();
      ::close(fd);
      throw IoError(fmt::format("{}: cannot read checkpoint: {}", path, why));
    }
    bytes.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return bytes;
}

// Parses "<key> <digits>\n" at pos, advancing pos; false if the text does not match.
bool parse_field(const std::string& text, std::size_t& pos, const char* key, int base, std::size_t width,
                 uint64_t& value) {
  const std::string prefix = std::string(key) + ' ';
  if (text.compare(pos, prefix.size(), prefix) != 0) return false;
  std::size_t end = text.find('\n', pos + prefix.size());
  if (end == std::string::npos || end == pos + prefix.size()) return false;
  const std::string digits = text.substr(pos + prefix.size(), end - pos - prefix.size());
  if (width != 0 && digits.size() != width) return false;
  const char* allowed = base == 10 ? "0123456789" : "0123456789abcdef";  // as written: one spelling per value
  if (digits.find_first_not_of(allowed) != std::string::npos) return false;
  errno = 0;
  value = std::strtoull(digits.c_str(), nullptr, base);
  if (errno != 0) return false;
  pos = end + 1;
  return true;
}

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

// An HDF5 file without our header. It is not parsed: HDF5 is not hardened against damaged files (a
// flipped byte can make it ask for a 512 GiB allocation), so only the raw bytes are searched for the
// run file's format tag, to name the common mistake.
[[noreturn]] void refuse_foreign_hdf5(const std::string& bytes, const std::string& path) {
  const bool run_file = bytes.find("sievedem-run") != std::string::npos;
  throw IoError(fmt::format("{}: not a sievedem checkpoint: an HDF5 file without the checkpoint header{}",
                            path,
                            run_file ? " (it looks like a sievedem run file, format 'sievedem-run')" : ""));
}

// Checks the raw bytes against the integrity header; returns normally only for an intact file.
void verify_integrity(const std::string& bytes, const std::string& path) {
  const std::size_t magic_length = std::strlen(kMagicLine);
  if (bytes.size() < magic_length && std::string(kMagicLine).compare(0, bytes.size(), bytes) == 0 &&
      !bytes.empty())
    throw IoError(fmt::format("{}: checkpoint truncated: {} bytes, shorter than its {}-byte header", path,
                              bytes.size(), detail::kCheckpointUserBlock));
  if (bytes.compare(0, magic_length, kMagicLine) != 0) {
    if (bytes.size() >= kHdf5SignatureLength &&
        bytes.compare(0, kHdf5SignatureLength, kHdf5Signature, kHdf5SignatureLength) == 0)
      refuse_foreign_hdf5(bytes, path);
    if (bytes.empty()) throw IoError(fmt::format("{}: not a sievedem checkpoint: the file is empty", path));
    throw IoError(
        fmt::format("{}: not a sievedem checkpoint: it does not start with \"sievedem-checkpoint\"", path));
  }
  if (bytes.size() < detail::kCheckpointUserBlock)
    throw IoError(fmt::format("{}: checkpoint truncated: {} bytes, shorter than its {}-byte header", path,
                              bytes.size(), detail::kCheckpointUserBlock));
  const std::string header = bytes.substr(0, detail::kCheckpointUserBlock);
  std::size_t pos = magic_length;
  uint64_t version = 0, size = 0, hash = 0;
  if (!parse_field(header, pos, "format_version", 10, 0, version))
    throw IoError(fmt::format("{}: checkpoint header damaged: no format_version line", path));
  if (version != static_cast<uint64_t>(kFormatVersion))
    throw IoError(fmt::format("{}: checkpoint format_version {} is not known to this build, which reads {}",
                              path, version, kFormatVersion));
  if (!parse_field(header, pos, "size", 10, kSizeDigits, size))
    throw IoError(fmt::format("{}: checkpoint header damaged: no size line", path));
  const std::size_t digits_at = pos + std::strlen(kHashKey) + 1;
  if (!parse_field(header, pos, kHashKey, 16, kHashDigits, hash))
    throw IoError(fmt::format("{}: checkpoint header damaged: no {} line", path, kHashKey));
  if (bytes.size() < size)
    throw IoError(
        fmt::format("{}: checkpoint truncated: {} bytes of the {} written", path, bytes.size(), size));
  if (bytes.size() > size)
    throw IoError(
        fmt::format("{}: checkpoint damaged: {} bytes, but {} were written", path, bytes.size(), size));
  const uint64_t actual = file_hash(bytes, digits_at);
  if (actual != hash)
    throw IoError(
        fmt::format("{}: checkpoint damaged: file checksum {:016x} does not match the recorded {:016x}", path,
                    actual, hash));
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
  write_int64_attribute(file, "format_version", kFormatVersion, path);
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
  if (version != kFormatVersion)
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

void detail::seal_checkpoint_file(const std::string& path) {
  std::string bytes = read_whole_file(path);
  if (bytes.size() < kCheckpointUserBlock + kHdf5SignatureLength ||
      bytes.compare(kCheckpointUserBlock, kHdf5SignatureLength, kHdf5Signature, kHdf5SignatureLength) != 0)
    throw IoError(fmt::format("{}: cannot seal: no HDF5 superblock after a {}-byte user block", path,
                              kCheckpointUserBlock));
  std::size_t digits_at = 0;
  std::string header = make_header(bytes.size(), 0, &digits_at);
  bytes.replace(0, header.size(), header);
  header = make_header(bytes.size(), file_hash(bytes, digits_at), &digits_at);

  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) throw IoError(fmt::format("{}: cannot open to seal: {}", path, errno_text()));
  auto fail = [&](const char* what) {
    const std::string why = errno_text();
    ::close(fd);
    throw IoError(fmt::format("{}: cannot {}: {}", path, what, why));
  };
  if (::pwrite(fd, header.data(), header.size(), 0) != static_cast<ssize_t>(header.size()))
    fail("write header");
  if (::fsync(fd) != 0) fail("fsync");
  if (::close(fd) != 0) throw IoError(fmt::format("{}: cannot close: {}", path, errno_text()));
}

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
  const std::string bytes = read_whole_file(path);
  verify_integrity(bytes, path);
  // Parse exactly the bytes that were verified, from memory: the file may not change under us.
  File file = open_image(bytes, path);
  return read_contents(file.get(), path);
}

}  // namespace sievedem::io
