// One writer per output folder: an exclusive flock(2) on DIR/.sievedem.lock, held from the moment the
// command starts writing into DIR until the process ends (the kernel drops it when the process dies,
// however it dies). The file holds the holder's pid, for the refusal's message. The lock file itself
// stays in the folder (removing it would race with a writer that just opened it).
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>

#include "io/hdf5_util.hpp"  // IoError

namespace sievedem::io {

inline constexpr const char* kLockFileName = ".sievedem.lock";

class FolderLock {
 public:
  FolderLock() = default;
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;
  FolderLock(FolderLock&& other) noexcept;
  FolderLock& operator=(FolderLock&& other) noexcept;
  ~FolderLock();  // releases the lock

  // Locks the existing folder dir, or throws IoError "<dir>: in use by another sievedem (pid N) ...".
  static FolderLock acquire(const std::string& dir);
  // The lock, or nullopt when another process holds it (its pid in *holder, 0 when not known).
  static std::optional<FolderLock> try_acquire(const std::string& dir, pid_t* holder = nullptr);

  bool held() const { return fd_ >= 0; }
  void release();

 private:
  int fd_ = -1;
};

}  // namespace sievedem::io
