#include "io/text_output.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace sievedem {

std::string read_file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

void write_file_atomically(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(fmt::format("{}: cannot create ({})", tmp, std::strerror(errno)));
  // Any failure (a short write on a full disk, fsync, close) removes the temporary: `path` keeps its
  // old contents or does not exist, never a truncated file.
  auto fail = [&](const char* what, int err, bool open) {
    if (open) ::close(fd);
    ::unlink(tmp.c_str());
    throw std::runtime_error(fmt::format("{}: {} failed ({})", tmp, what, std::strerror(err)));
  };
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t w = ::write(fd, content.data() + done, content.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) fail("write", errno, true);
    if (w == 0) fail("write", ENOSPC, true);
    done += static_cast<std::size_t>(w);
  }
  if (::fsync(fd) != 0) fail("fsync", errno, true);
  if (::close(fd) != 0) fail("close", errno, false);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    throw std::runtime_error(fmt::format("{}: rename failed ({})", path, std::strerror(err)));
  }
}

void write_final_csv(const std::string& path, const Particles& p, const State& s) {
  std::string out = "id,diameter,x,y,z,vx,vy,vz,wx,wy,wz\n";
  out += "# units: id 1, diameter m, x y z m, vx vy vz m/s, wx wy wz rad/s\n";
  const auto x = s.pos(), v = s.vel(), w = s.omega();
  for (std::size_t i = 0; i < s.size(); ++i)
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", p.id[i], 2 * p.radius[i], x(0, i), x(1, i), x(2, i), v(0, i),
                       v(1, i), v(2, i), w(0, i), w(1, i), w(2, i));
  write_file_atomically(path, out);
}

}  // namespace sievedem
