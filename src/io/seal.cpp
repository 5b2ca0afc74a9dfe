#include "io/seal.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <utility>
#include <algorithm>

namespace sievedem::io {

namespace {

constexpr std::size_t kSizeDigits = 20;
constexpr const char* kHashKey = "fnv1a64";
constexpr std::size_t kHashDigits = 16;
constexpr const char kHdf5Signature[] = "\x89HDF\r\n\x1a\n";
constexpr std::size_t kHdf5SignatureLength = 8;
// The sealed formats this build writes, to name the common mistake of giving one for the other.
constexpr const char* kKnownFormats[][2] = {{"sievedem-checkpoint", "checkpoint"}, {"sievedem-run", "run file"}};

std::string errno_text() { return std::strerror(errno); }

std::string magic_line(const SealFormat& f) { return std::string(f.magic) + '\n'; }

// The header text with the given size and hash, NUL-padded to the user block; *digits_at is where the
// hash digits start.
std::string make_header(const SealFormat& f, uint64_t size, uint64_t hash, std::size_t* digits_at) {
  const std::string head = fmt::format("{}format_version {}\nsize {:0{}d}\n{} ", magic_line(f), f.version, size,
                                       kSizeDigits, kHashKey);
  *digits_at = head.size();
  std::string header = fmt::format("{}{:0{}x}\n", head, hash, kHashDigits);
  header.resize(kSealUserBlock, '\0');
  return header;
}

// Hashes the header block (first kSealUserBlock bytes or fewer) with the digits read as '0'.
void hash_header(Fnv1a64& h, const char* block, std::size_t n, std::size_t digits_at) {
  h.bytes(block, digits_at);
  const std::string zeros(kHashDigits, '0');
  h.bytes(zeros.data(), zeros.size());
  h.bytes(block + digits_at + kHashDigits, n - digits_at - kHashDigits);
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

bool has_hdf5_signature_at(const std::string& bytes, std::size_t at) {
  return bytes.size() >= at + kHdf5SignatureLength &&
         bytes.compare(at, kHdf5SignatureLength, kHdf5Signature, kHdf5SignatureLength) == 0;
}

// An HDF5 file without our header. It is not parsed: HDF5 is not hardened against damaged files (a
// flipped byte can make it ask for a 512 GiB allocation), so only the raw bytes are searched for
// another sealed format's tag, to name the common mistake.
[[noreturn]] void refuse_foreign_hdf5(const std::string& bytes, const std::string& path, const SealFormat& f) {
  std::string hint;
  for (const auto& known : kKnownFormats)
    if (std::strcmp(known[0], f.magic) != 0 && bytes.find(known[0]) != std::string::npos)
      hint = fmt::format(" (it looks like a sievedem {}, format '{}')", known[1], known[0]);
  throw IoError(fmt::format("{}: not a sievedem {}: an HDF5 file without the {} header{}", path, f.kind, f.kind, hint));
}

struct Header {
  uint64_t size = 0, hash = 0;
  std::size_t digits_at = 0;
};

// Checks the start of the file (head: its first kSealUserBlock bytes, or all of a shorter file;
// file_size: its length) and parses the header. Refuses everything but a well-formed header.
Header parse_header(const std::string& head, uint64_t file_size, const std::string& path, const SealFormat& f) {
  const std::string magic = magic_line(f);
  if (head.size() < magic.size() && !head.empty() && magic.compare(0, head.size(), head) == 0)
    throw IoError(fmt::format("{}: {} truncated: {} bytes, shorter than its {}-byte header", path, f.kind, file_size,
                              kSealUserBlock));
  if (head.compare(0, magic.size(), magic) != 0) {
    if (has_hdf5_signature_at(head, 0)) refuse_foreign_hdf5(head, path, f);
    if (head.empty()) throw IoError(fmt::format("{}: not a sievedem {}: the file is empty", path, f.kind));
    for (const auto& known : kKnownFormats)
      if (std::strcmp(known[0], f.magic) != 0 && head.compare(0, std::strlen(known[0]), known[0]) == 0)
        throw IoError(fmt::format("{}: not a sievedem {}: it is a sievedem {} (format '{}')", path, f.kind,
                                  known[1], known[0]));
    throw IoError(fmt::format("{}: not a sievedem {}: it does not start with \"{}\"", path, f.kind, f.magic));
  }
  if (file_size < kSealUserBlock)
    throw IoError(fmt::format("{}: {} truncated: {} bytes, shorter than its {}-byte header", path, f.kind, file_size,
                              kSealUserBlock));
  std::size_t pos = magic.size();
  uint64_t version = 0;
  Header h;
  if (!parse_field(head, pos, "format_version", 10, 0, version))
    throw IoError(fmt::format("{}: {} header damaged: no format_version line", path, f.kind));
  if (version != f.version)
    throw IoError(fmt::format("{}: {} format_version {} is not known to this build, which reads {}", path, f.kind,
                              version, f.version));
  if (!parse_field(head, pos, "size", 10, kSizeDigits, h.size))
    throw IoError(fmt::format("{}: {} header damaged: no size line", path, f.kind));
  h.digits_at = pos + std::strlen(kHashKey) + 1;
  if (!parse_field(head, pos, kHashKey, 16, kHashDigits, h.hash))
    throw IoError(fmt::format("{}: {} header damaged: no {} line", path, f.kind, kHashKey));
  if (file_size < h.size)
    throw IoError(fmt::format("{}: {} truncated: {} bytes of the {} written", path, f.kind, file_size, h.size));
  if (file_size > h.size)
    throw IoError(fmt::format("{}: {} damaged: {} bytes, but {} were written", path, f.kind, file_size, h.size));
  return h;
}

void check_hash(uint64_t actual, const Header& h, const std::string& path, const SealFormat& f) {
  if (actual != h.hash)
    throw IoError(fmt::format("{}: {} damaged: file checksum {:016x} does not match the recorded {:016x} (broken seal)",
                              path, f.kind, actual, h.hash));
}

class Fd {
 public:
  Fd(const std::string& path, int flags) : fd_(::open(path.c_str(), flags | O_CLOEXEC)) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(Fd&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  Fd& operator=(Fd&&) = delete;
  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

// Opens a regular file for reading; *size gets its length.
Fd open_regular(const std::string& path, const SealFormat& f, uint64_t* size) {
  Fd fd(path, O_RDONLY);
  if (fd.get() < 0) throw IoError(fmt::format("{}: cannot open {}: {}", path, f.kind, errno_text()));
  struct stat info {};
  if (::fstat(fd.get(), &info) != 0 || !S_ISREG(info.st_mode))
    throw IoError(fmt::format("{}: cannot read {}: not a regular file", path, f.kind));
  *size = static_cast<uint64_t>(info.st_size);
  return fd;
}

// Reads up to n bytes at the current offset (fewer only at the end of the file).
std::size_t read_some(int fd, char* buffer, std::size_t n, const std::string& path, const SealFormat& f) {
  std::size_t got = 0;
  while (got < n) {
    const ssize_t r = ::read(fd, buffer + got, n - got);
    if (r == 0) break;
    if (r < 0) {
      if (errno == EINTR) continue;
      throw IoError(fmt::format("{}: cannot read {}: {}", path, f.kind, errno_text()));
    }
    got += static_cast<std::size_t>(r);
  }
  return got;
}

// Hashes the file from the end of the user block to its end, streamed (a run file may be larger
// than memory); returns the file's size as read.
uint64_t hash_after_user_block(int fd, Fnv1a64& hash, const std::string& path, const SealFormat& f) {
  if (::lseek(fd, static_cast<off_t>(kSealUserBlock), SEEK_SET) < 0)
    throw IoError(fmt::format("{}: cannot read {}: {}", path, f.kind, errno_text()));
  char buffer[1 << 16];
  uint64_t total = kSealUserBlock;
  for (;;) {
    const std::size_t n = read_some(fd, buffer, sizeof buffer, path, f);
    hash.bytes(buffer, n);
    total += n;
    if (n < sizeof buffer) break;
  }
  return total;
}

}  // namespace

std::string read_whole_file(const std::string& path, const SealFormat& f) {
  uint64_t size = 0;
  Fd fd = open_regular(path, f, &size);
  std::string bytes;
  bytes.reserve(static_cast<std::size_t>(size));
  char buffer[1 << 16];
  for (;;) {
    const std::size_t n = read_some(fd.get(), buffer, sizeof buffer, path, f);
    bytes.append(buffer, n);
    if (n < sizeof buffer) break;
  }
  return bytes;
}

void verify_seal(const std::string& bytes, const std::string& path, const SealFormat& f) {
  const Header h = parse_header(bytes.substr(0, kSealUserBlock), bytes.size(), path, f);
  Fnv1a64 hash;
  hash_header(hash, bytes.data(), kSealUserBlock, h.digits_at);
  hash.bytes(bytes.data() + kSealUserBlock, bytes.size() - kSealUserBlock);
  check_hash(hash.value(), h, path, f);
}

Seal verify_seal_of_file(const std::string& path, const SealFormat& f) {
  uint64_t size = 0;
  Fd fd = open_regular(path, f, &size);
  std::string head(kSealUserBlock + kHdf5SignatureLength, '\0');
  head.resize(read_some(fd.get(), head.data(), head.size(), path, f));
  if (has_hdf5_signature_at(head, 0)) return Seal::absent;  // no user block: written before files were sealed
  if (head.size() >= kSealUserBlock && head.find_first_not_of('\0') >= kSealUserBlock) {
    if (has_hdf5_signature_at(head, kSealUserBlock)) return Seal::absent;
    throw IoError(fmt::format("{}: not a sievedem {}: an empty user block without an HDF5 file after it", path,
                              f.kind));
  }
  head.resize(std::min<std::size_t>(head.size(), kSealUserBlock));
  const Header h = parse_header(head, size, path, f);
  Fnv1a64 hash;
  hash_header(hash, head.data(), head.size(), h.digits_at);
  const uint64_t total = hash_after_user_block(fd.get(), hash, path, f);
  if (total != h.size)  // the file changed under us
    throw IoError(fmt::format("{}: {} damaged: {} bytes read, but {} were written", path, f.kind, total, h.size));
  check_hash(hash.value(), h, path, f);
  return Seal::intact;
}

void seal_file(const std::string& path, const SealFormat& f) {
  // Streamed, not read whole: a run file may be larger than memory.
  uint64_t size = 0;
  Fd in = open_regular(path, f, &size);
  std::string head(kSealUserBlock + kHdf5SignatureLength, '\0');
  head.resize(read_some(in.get(), head.data(), head.size(), path, f));
  if (!has_hdf5_signature_at(head, kSealUserBlock))
    throw IoError(fmt::format("{}: cannot seal: no HDF5 superblock after a {}-byte user block", path, kSealUserBlock));
  std::size_t digits_at = 0;
  std::string header = make_header(f, size, 0, &digits_at);
  Fnv1a64 hash;
  hash_header(hash, header.data(), kSealUserBlock, digits_at);
  const uint64_t total = hash_after_user_block(in.get(), hash, path, f);
  if (total != size) throw IoError(fmt::format("{}: cannot seal: the file changed while it was read", path));
  header = make_header(f, size, hash.value(), &digits_at);

  Fd fd(path, O_WRONLY);
  if (fd.get() < 0) throw IoError(fmt::format("{}: cannot open to seal: {}", path, errno_text()));
  if (::pwrite(fd.get(), header.data(), header.size(), 0) != static_cast<ssize_t>(header.size()))
    throw IoError(fmt::format("{}: cannot write header: {}", path, errno_text()));
  if (::fsync(fd.get()) != 0) throw IoError(fmt::format("{}: cannot fsync: {}", path, errno_text()));
  if (::close(fd.release()) != 0) throw IoError(fmt::format("{}: cannot close: {}", path, errno_text()));
}

}  // namespace sievedem::io
