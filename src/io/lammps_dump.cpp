#include "io/lammps_dump.hpp"

#include <fmt/format.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/atomic_file.hpp"
#include "io/hdf5_util.hpp"  // IoError

namespace sievedem::io {

namespace {

constexpr int kFrameDigits = 6;  // dump/000000.lammpstrj ...: names sort in time order

void append_to_file(const std::string& path, const std::string& text) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError(fmt::format("{}: cannot open for appending: {}", path, std::strerror(errno)));
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t w = ::write(fd, text.data() + done, text.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      const int err = w < 0 ? errno : ENOSPC;
      ::close(fd);
      throw IoError(fmt::format("{}: cannot write a dump frame: {}", path, std::strerror(err)));
    }
    done += static_cast<std::size_t>(w);
  }
  if (::close(fd) != 0) throw IoError(fmt::format("{}: cannot close: {}", path, std::strerror(errno)));
}

}  // namespace

std::string format_dump_frame(const DumpFrame& f) {
  if (f.id == nullptr || f.material == nullptr || f.radius == nullptr)
    throw IoError("dump frame without ids, materials or radii");
  const std::size_t n = f.id->size();
  if (f.material->size() != n || f.radius->size() != n)
    throw IoError(fmt::format("dump frame has {} ids, {} materials and {} radii", n, f.material->size(),
                              f.radius->size()));
  if (n > 0 && (f.position == nullptr || f.velocity == nullptr))
    throw IoError(fmt::format("dump frame of {} particles without positions or velocities", n));
  // Non-periodic axes: the cell if it has a length there, widened to every sphere (read_dump drops an
  // atom outside a fixed boundary).
  std::array<double, 3> lo = f.lo, hi = f.hi;
  for (int k = 0; k < 3; ++k) {
    if (f.periodic[k]) continue;
    bool first = !(hi[k] > lo[k]);
    for (std::size_t i = 0; i < n; ++i) {
      const double a = f.position[3 * i + k] - (*f.radius)[i], b = f.position[3 * i + k] + (*f.radius)[i];
      if (first) {
        lo[k] = a;
        hi[k] = b;
        first = false;
      }
      lo[k] = std::min(lo[k], a);
      hi[k] = std::max(hi[k], b);
    }
    if (first) hi[k] = lo[k] + 1;  // no particles and no cell length: any box with volume
  }
  // LAMMPS ids and types count from 1 (read_dump: "One or more atom IDs is zero"): both + 1.
  std::string s = fmt::format("ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS {} {} {}\n", f.step, n,
                              f.periodic[0] ? "pp" : "ff", f.periodic[1] ? "pp" : "ff", f.periodic[2] ? "pp" : "ff");
  for (int k = 0; k < 3; ++k) s += fmt::format("{} {}\n", lo[k], hi[k]);
  s += "ITEM: ATOMS id type x y z vx vy vz radius\n";
  for (std::size_t i = 0; i < n; ++i) {
    const int material = (*f.material)[i];
    if (material < 0) throw IoError(fmt::format("dump frame: particle {} has material {} < 0", (*f.id)[i], material));
    const double* x = f.position + 3 * i;
    const double* v = f.velocity + 3 * i;
    s += fmt::format("{} {} {} {} {} {} {} {} {}\n", (*f.id)[i] + 1, material + 1, x[0], x[1], x[2], v[0], v[1], v[2],
                     (*f.radius)[i]);
  }
  return s;
}

DumpMode parse_dump_mode(const std::string& text) {
  if (text == "none") return DumpMode::none;
  if (text == "single") return DumpMode::single;
  if (text == "per_snapshot") return DumpMode::per_snapshot;
  throw IoError(fmt::format("dump mode '{}' is not one of none, single, per_snapshot", text));
}

LammpsDump::LammpsDump(const std::string& dir, DumpMode mode) : dir_(dir), mode_(mode) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (mode_ == DumpMode::single) {
    try {
      write_file_atomically(path_of(0), "");
    } catch (const std::runtime_error& e) {
      throw IoError(e.what());
    }
  }
  if (mode_ == DumpMode::per_snapshot) {
    const fs::path folder = fs::path(dir_) / "dump";
    if (!fs::create_directories(folder, ec) && ec)
      throw IoError(fmt::format("{}: cannot create the folder: {}", folder.string(), ec.message()));
    // An earlier run's frames past this run's last would read as this run's.
    for (const auto& entry : fs::directory_iterator(folder))
      if (entry.path().extension() == ".lammpstrj" && !fs::remove(entry.path(), ec) && ec)
        throw IoError(fmt::format("{}: cannot remove an earlier frame: {}", entry.path().string(), ec.message()));
  }
}

std::string LammpsDump::path_of(std::size_t k) const {
  if (mode_ == DumpMode::single) return dir_ + "/dump.lammpstrj";
  return fmt::format("{}/dump/{:0{}d}.lammpstrj", dir_, k, kFrameDigits);
}

void LammpsDump::write(const DumpFrame& frame) {
  if (mode_ == DumpMode::none) return;
  const std::string text = format_dump_frame(frame);
  if (mode_ == DumpMode::single) {
    append_to_file(path_of(0), text);
  } else {
    try {
      write_file_atomically(path_of(next_), text);
    } catch (const std::runtime_error& e) {
      throw IoError(e.what());
    }
  }
  ++next_;
}

}  // namespace sievedem::io
