// One run's HDF5 output file (SI units; every dataset holding a quantity has a string attribute `unit`):
//
//   /                      attributes format = "sievedem-run", format_version = 1
//   /scene                 the scene TOML text (scalar string)
//   /series/<name>         one 1-D extendible double dataset per column, all the same length
//   /profiles/zone_lower   y-zone bounds [m], n_zones each (only once define_profiles was called)
//   /profiles/zone_upper
//   /profiles/time         1-D extendible [s]
//   /profiles/<field>      2-D extendible, n_outputs × n_zones
//   /snapshots/<k>         k = 000000, 000001, ...; attributes time and unit = "s" (the unit of time);
//                          step (int64, the integrator's step count; -1 unknown); datasets
//                          position, velocity, angular_velocity (N×3), diameter (N), id and material
//                          (N, int64); where the scene has a sieve or floor: bumps/position (M×3),
//                          bumps/diameter (M), the bumps where they are at that time (they move with
//                          the floor), and floor/position (4×3), the corners of the floor plane over
//                          the cell (a quad, moving likewise)
//   /passage/id            1-D extendible int64, one row per particle that passed the sieve
//   /passage/time          1-D extendible [s]
//   /passage/velocity      n×3 extendible [m/s]
//   /classes, /partition   (a pour with a size distribution, issue 18) one 1-D double dataset per
//                          column of classes.csv / partition.csv, each with its unit; written by write_table
//   /provenance            attributes version, commit, build_type, compiler, command_line,
//                          started_utc, host, scene_file (strings); datasets scene_as_given (the scene
//                          file's text byte for byte) and scene_resolved (overrides applied, paths
//                          absolute); written by write_provenance. A restarted run writes its own:
//                          this group is the part of the file that differs from an uninterrupted run.
//
// and the XDMF 3 sidecar <stem>.xdmf next to it, rewritten (atomically) after each snapshot: three
// temporal collections that refer to the snapshot datasets, so ParaView opens the snapshots as three
// blocks: "particles" (Polyvertex, attributes diameter, velocity, angular_velocity, id), "bumps"
// (Polyvertex, attribute diameter) and "floor" (one Quadrilateral). Diameters, not radii: ParaView's
// Sphere glyph has radius 0.5, so "Scale Array = diameter" draws the spheres to size.
//
// A run killed between flushes leaves a file readable up to the last flush(); write_snapshot flushes.
// The writer takes no HDF5 file lock, so a reader (h5py, scripts/plot_run.py) may open a running run.
//
// The file is sealed as the checkpoint is (io/seal.hpp: magic "sievedem-run", size and FNV-1a 64 of the
// whole file in the 512-byte user block) when close() has written its last byte. A run still being
// written, or killed, has no seal (a NUL user block): open_run_file reads it and says the seal is absent;
// a broken seal (any byte changed, the file cut or extended after close) is refused by name.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "io/hdf5_util.hpp"
#include "io/provenance.hpp"
#include "io/seal.hpp"

namespace sievedem::io {

// One column of a time series, or one profile field: a valid HDF5 name (no '/') and its SI unit
// ("1" for a dimensionless quantity).
struct Column {
  std::string name;
  std::string unit;
};

// The run file's seal: header magic (= the / attribute `format`) and version.
inline constexpr SealFormat kRunFileSeal{"sievedem-run", "run file", 1};

// Opens a run file read-only (no file lock) once its seal is checked: an intact seal, or none (a run
// still being written or killed, or a file written before run files were sealed: *sealed = false). A
// broken seal throws IoError naming the file.
File open_run_file(const std::string& path, bool* sealed);

// What a snapshot holds besides the particles' state: the integrator's step count, the particles'
// materials, and the sieve or floor where it is at that time, for the viewers (empty: none).
struct SnapshotScene {
  int64_t step = -1;                  // -1: not known
  std::vector<int> material;          // N, or empty
  std::vector<double> bump_position;  // M*3 (x0, y0, z0, x1, ...), m
  std::vector<double> bump_diameter;  // M, m
  std::vector<double> floor_corners;  // 4*3 (a quad, corners in order around it) or empty, m
};

// What a restart carries over from the run file of the run it continues: the first profile rows and
// snapshots, bit for bit.
struct RunFileHistory {
  std::string path;                               // where it was read ("" when nothing was needed)
  bool sealed = false;                            // its seal was intact (false: absent, a killed run)
  std::vector<double> zone_lower, zone_upper;     // m
  std::vector<std::string> profile_fields;        // in file order
  std::vector<double> profile_time;               // s, one per row
  std::vector<std::vector<double>> profiles;      // [field] rows × zones, row-major
  struct Snapshot {
    double time;
    std::vector<int64_t> id;
    std::vector<double> position, velocity, angular_velocity, radius;  // radius = diameter / 2 (exact)
    SnapshotScene scene;
  };
  std::vector<Snapshot> snapshots;
};

// Reads the first profile_rows profile rows (with fields `fields`, when profile_rows > 0) and the first
// `snapshots` snapshots of the run file at path, after checking its seal. series_time: the times of the
// series rows the continued run had written; the file's /series/time must begin with them bit for bit
// (else it is another run's file). Throws IoError naming the file and what is missing or different.
RunFileHistory read_run_history(const std::string& path, const std::vector<double>& series_time,
                                const std::vector<Column>& fields, std::size_t profile_rows,
                                std::size_t snapshots);

class RunFile {
 public:
  // Creates (truncating) the file at path and writes /scene and the empty /series, /snapshots and
  // /passage layout. Throws IoError on a bad or duplicate column name or any HDF5 failure.
  RunFile(const std::string& path, const std::string& scene_text, std::vector<Column> series_columns);
  RunFile(RunFile&&) noexcept = default;
  RunFile& operator=(RunFile&&) noexcept = default;
  // Closes the file (and brings the XDMF sidecar up to date); a failure here cannot be reported:
  // call close() to see it.
  ~RunFile();

  // Writes /provenance (once per file; a second call throws IoError).
  void write_provenance(const Provenance& provenance);

  // One row: one value per series column, in the order they were declared.
  void append_series(const std::vector<double>& row);

  // Writes the zone bounds (lower[i] < upper[i], in m) and creates one 2-D dataset per field. Once per file.
  void define_profiles(const std::vector<double>& zone_lower, const std::vector<double>& zone_upper,
                       std::vector<Column> profile_fields);
  // One output at time t: per_field_values[f][zone], fields in define_profiles order.
  void append_profiles(double t, const std::vector<std::vector<double>>& per_field_values);

  // Writes /snapshots/<k> for the N = id.size() particles: pos, vel and omega point to N*3 doubles
  // (x0, y0, z0, x1, ...); radius has N values (stored as diameter = 2·radius, exact). N may differ
  // from one snapshot to the next. Then flushes; the XDMF sidecar follows within a few seconds (and at
  // close).
  void write_snapshot(double t, const std::vector<int64_t>& id, const double* pos, const double* vel,
                      const double* omega, const std::vector<double>& radius,
                      const SnapshotScene& scene = {});

  // A group of 1-D double datasets, columns[c] with values[c] (all the same length), each with its
  // unit attribute. Once per group name.
  void write_table(const std::string& group, const std::vector<Column>& columns,
                   const std::vector<std::vector<double>>& values);

  // One particle that passed the sieve at time t with velocity v (m/s).
  void append_passage(int64_t id, double t, const double v[3]);

  // Appends a continued run's profile rows and snapshots (read_run_history); the zones and fields must
  // be this file's.
  void append_history(const RunFileHistory& history);

  // H5Fflush: everything appended so far is on disk and readable if the run is killed later.
  void flush();
  // Flushes, closes and seals the file, reporting any failure; later calls throw IoError.
  void close();

  const std::string& path() const { return path_; }
  const std::string& xdmf_path() const { return xdmf_path_; }
  std::size_t series_rows() const { return series_rows_; }
  std::size_t profile_rows() const { return profile_time_.rows(); }
  std::size_t snapshots() const { return snapshots_.size(); }
  // Time of the last snapshot written (NaN before the first).
  double last_snapshot_time() const;
  std::size_t passages() const { return passage_id_.rows(); }

 private:
  struct SnapshotRecord {
    std::string name;  // zero-padded index, e.g. "000003"
    double time;
    std::size_t particles;
    std::size_t bumps;
    bool floor;
  };

  void require_open(const char* operation) const;
  void write_xdmf() const;

  std::string path_;
  std::string xdmf_path_;
  File file_;  // declared first: closed after the objects below
  Group series_group_, profiles_group_, snapshots_group_, passage_group_;
  std::vector<Column> series_columns_;
  std::vector<ExtendibleDataset> series_;
  std::size_t series_rows_ = 0;
  std::vector<Column> profile_fields_;
  std::size_t n_zones_ = 0;
  std::vector<double> zone_lower_, zone_upper_;
  ExtendibleDataset profile_time_;
  std::vector<ExtendibleDataset> profiles_;
  std::vector<SnapshotRecord> snapshots_;
  // The sidecar lists every snapshot, so rewriting it at each one costs O(snapshots): it is
  // rewritten at the first snapshot, then at most every kXdmfInterval of wall time, and at close.
  std::chrono::steady_clock::time_point xdmf_written_{};
  bool xdmf_stale_ = false;
  ExtendibleDataset passage_id_, passage_time_, passage_velocity_;
};

}  // namespace sievedem::io
