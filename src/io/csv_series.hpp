// The main time series as CSV, for a quick look: header `name [unit],...`, then one row per append,
// each value in the shortest form that reads back to the same double, written (write(2)) with every row.
// A row the disk cannot take whole (a short write, ENOSPC) throws IoError and is cut off again, so the
// file ends with the last complete row; the series then refuses further rows.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "io/run_file.hpp"

namespace sievedem::io {

class CsvSeries {
 public:
  // Creates (truncating) path and writes the header. Column names and units may not contain
  // ',', '"', '[', ']' or line breaks. Throws IoError.
  CsvSeries(const std::string& path, std::vector<Column> columns);

  // One row, one value per column in declaration order; written and flushed before returning.
  void append(const std::vector<double>& row);
  // Closes the file, reporting a failure; later appends throw IoError.
  void close();

  const std::string& path() const { return path_; }
  std::size_t rows() const { return rows_; }

 private:
  void write(const std::string& text);

  std::string path_;
  std::size_t n_columns_ = 0;
  std::size_t rows_ = 0;
  std::size_t bytes_ = 0;  // complete rows (and header) on disk
  struct Fd {
    int fd = -1;
    Fd() = default;
    Fd(const Fd&) = delete;
    Fd& operator=(const Fd&) = delete;
    ~Fd();
  };
  std::unique_ptr<Fd> file_;
};

}  // namespace sievedem::io
