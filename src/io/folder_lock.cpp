#include "io/folder_lock.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <chrono>
#include <cstring>
#include <thread>
#include <utility>

namespace sievedem::io {

namespace {

std::string lock_path(const std::string& dir) { return dir + "/" + kLockFileName; }

// The pid the holder wrote (it writes it right after taking the lock: wait a moment for it).
pid_t read_holder(int fd) {
  for (int attempt = 0; attempt < 20; ++attempt) {
    char buffer[32] = {};
    const ssize_t n = ::pread(fd, buffer, sizeof buffer - 1, 0);
    if (n > 0) {
      const long pid = std::strtol(buffer, nullptr, 10);
      if (pid > 0) return static_cast<pid_t>(pid);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return 0;
}

}  // namespace

FolderLock::FolderLock(FolderLock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}

FolderLock& FolderLock::operator=(FolderLock&& other) noexcept {
  if (this != &other) {
    release();
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

FolderLock::~FolderLock() { release(); }

void FolderLock::release() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor drops the flock
  fd_ = -1;
}

std::optional<FolderLock> FolderLock::try_acquire(const std::string& dir, pid_t* holder) {
  const std::string path = lock_path(dir);
  // O_CLOEXEC: the plot script and other children do not inherit (and so do not hold) the lock.
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError(fmt::format("{}: cannot create the folder's lock file: {}", path, std::strerror(errno)));
  int rc;
  do rc = ::flock(fd, LOCK_EX | LOCK_NB);
  while (rc != 0 && errno == EINTR);
  if (rc != 0) {
    const int err = errno;
    if (err != EWOULDBLOCK) {
      ::close(fd);
      throw IoError(fmt::format("{}: cannot lock: {}", path, std::strerror(err)));
    }
    if (holder) *holder = read_holder(fd);
    ::close(fd);
    return std::nullopt;
  }
  const std::string pid = fmt::format("{}\n", ::getpid());
  if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    const int err = errno;
    ::close(fd);
    throw IoError(fmt::format("{}: cannot write: {}", path, std::strerror(err)));
  }
  FolderLock lock;
  lock.fd_ = fd;
  return lock;
}

FolderLock FolderLock::acquire(const std::string& dir) {
  pid_t holder = 0;
  std::optional<FolderLock> lock = try_acquire(dir, &holder);
  if (!lock)
    throw IoError(fmt::format("{}: in use by another sievedem ({}, which holds {}): one writer per folder; wait for "
                              "it to end or choose another -o folder",
                              dir, holder > 0 ? fmt::format("pid {}", holder) : std::string("pid not known"),
                              lock_path(dir)));
  return std::move(*lock);
}

}  // namespace sievedem::io
