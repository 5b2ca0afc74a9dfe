// Snapshots as a LAMMPS text dump (the `dump custom` format that OVITO reads and LAMMPS's read_dump
// reads back), in SI units (m, m/s; LAMMPS `units si`):
//
//   ITEM: TIMESTEP                 the integrator's step count at the snapshot
//   <step>
//   ITEM: NUMBER OF ATOMS
//   <N>
//   ITEM: BOX BOUNDS pp ff pp      p: a periodic axis of the cell, f: a fixed (non-periodic) one
//   <xlo> <xhi>                    periodic: the cell; non-periodic: the cell's bounds if it has a length
//   <ylo> <yhi>                    there, widened to hold every sphere whole (x ± radius)
//   <zlo> <zhi>
//   ITEM: ATOMS id type x y z vx vy vz radius
//   <one line per particle>        id = sievedem's id + 1, type = material index + 1 (LAMMPS counts
//                                  both from 1: read_dump refuses an atom id 0)
//
// Each number in the shortest form that reads back to the same double. A frame is written whole to a
// temporary file and renamed (per snapshot), or appended in one write (single file), so a reader sees
// whole frames only, save after a full disk.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace sievedem::io {

struct DumpFrame {
  int64_t step = 0;
  std::array<double, 3> lo{}, hi{};          // m, the computational cell
  std::array<bool, 3> periodic{};
  const std::vector<int64_t>* id = nullptr;  // N
  const std::vector<int>* material = nullptr;  // N, material index >= 0; written as type = material + 1
  const double* position = nullptr;          // N*3, m
  const double* velocity = nullptr;          // N*3, m/s
  const std::vector<double>* radius = nullptr;  // N, m
};

// The text of one frame. Throws IoError when sizes disagree or a material index is negative.
std::string format_dump_frame(const DumpFrame& frame);

enum class DumpMode { none, single, per_snapshot };
// "none" | "single" | "per_snapshot"; throws IoError otherwise.
DumpMode parse_dump_mode(const std::string& text);

class LammpsDump {
 public:
  // single: frames go to dir/dump.lammpstrj, created empty;
  // per_snapshot: frame k to dir/dump/NNNNNN.lammpstrj, the folder created and emptied of earlier
  // frames. A restart writes the frames of the snapshots it carries over again (RunFile history).
  LammpsDump(const std::string& dir, DumpMode mode);
  void write(const DumpFrame& frame);
  // The file frame k went to (single: the one file).
  std::string path_of(std::size_t k) const;
  std::size_t frames() const { return next_; }

 private:
  std::string dir_;
  DumpMode mode_;
  std::size_t next_ = 0;
};

}  // namespace sievedem::io
