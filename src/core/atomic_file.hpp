// Writing a whole file so that a reader sees the old contents or the new, never part of them.
#pragma once
#include <string>

namespace sievedem {

// Writes `content` to `path` through a temporary beside it (path.tmp.<pid>, the same folder, so the
// rename cannot cross a file system), fsyncs it, closes it and renames it over path. Any failure
// (create, a short write on a full disk, fsync, close, rename) removes the temporary and throws
// std::runtime_error naming the file and the errno text; path keeps its old contents (or stays
// absent).
void write_file_atomically(const std::string& path, const std::string& content);

}  // namespace sievedem
