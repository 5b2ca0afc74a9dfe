// One run's HDF5 output file (SI units; every dataset holding a quantity has a string attribute `unit`):
//
//   /                      attributes format = "sievedem-run", format_version = 1
//   /scene                 the scene TOML text (scalar string)
//   /series/<name>         one 1-D extendible double dataset per column, all the same length
//   /profiles/zone_lower   y-zone bounds [m], n_zones each (only once define_profiles was called)
//   /profiles/zone_upper
//   /profiles/time         1-D extendible [s]
//   /profiles/<field>      2-D extendible, n_outputs × n_zones
//   /snapshots/<k>         k = 000000, 000001, ...; attributes time, time_unit = "s"; datasets
//                          position, velocity, angular_velocity (N×3), radius (N), id (N, int64)
//   /passage/id            1-D extendible int64, one row per particle that passed the sieve
//   /passage/time          1-D extendible [s]
//   /passage/velocity      n×3 extendible [m/s]
//
// and the XDMF 3 sidecar <stem>.xdmf next to it, rewritten (atomically) after each snapshot, a temporal
// collection of Polyvertex grids that refers to the snapshot datasets, so ParaView opens the snapshots.
//
// A run killed between flushes leaves a file readable up to the last flush(); write_snapshot flushes.
// The writer takes no HDF5 file lock, so a reader (h5py, scripts/plot_run.py) may open a running run.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "io/hdf5_util.hpp"

namespace sievedem::io {

// One column of a time series, or one profile field: a valid HDF5 name (no '/') and its SI unit
// ("1" for a dimensionless quantity).
struct Column {
  std::string name;
  std::string unit;
};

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

  // One row: one value per series column, in the order they were declared.
  void append_series(const std::vector<double>& row);

  // Writes the zone bounds (lower[i] < upper[i], in m) and creates one 2-D dataset per field. Once per file.
  void define_profiles(const std::vector<double>& zone_lower, const std::vector<double>& zone_upper,
                       std::vector<Column> profile_fields);
  // One output at time t: per_field_values[f][zone], fields in define_profiles order.
  void append_profiles(double t, const std::vector<std::vector<double>>& per_field_values);

  // Writes /snapshots/<k> for the N = id.size() particles: pos, vel and omega point to N*3 doubles
  // (x0, y0, z0, x1, ...); radius has N values. N may differ from one snapshot to the next. Then
  // flushes; the XDMF sidecar follows within a few seconds (and at close).
  void write_snapshot(double t, const std::vector<int64_t>& id, const double* pos, const double* vel,
                      const double* omega, const std::vector<double>& radius);

  // One particle that passed the sieve at time t with velocity v (m/s).
  void append_passage(int64_t id, double t, const double v[3]);

  // H5Fflush: everything appended so far is on disk and readable if the run is killed later.
  void flush();
  // Flushes and closes, reporting any failure; later calls throw IoError.
  void close();

  const std::string& path() const { return path_; }
  const std::string& xdmf_path() const { return xdmf_path_; }
  std::size_t series_rows() const { return series_rows_; }
  std::size_t profile_rows() const { return profile_time_.rows(); }
  std::size_t snapshots() const { return snapshots_.size(); }
  std::size_t passages() const { return passage_id_.rows(); }

 private:
  struct SnapshotRecord {
    std::string name;  // zero-padded index, e.g. "000003"
    double time;
    std::size_t particles;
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
