// The main time series as CSV, for a quick look: header `name [unit],...`, then one row per append,
// each value in the shortest form that reads back to the same double, flushed after every row.
#pragma once

#include <cstdio>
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
  struct Closer {
    void operator()(std::FILE* file) const { std::fclose(file); }
  };
  void write(const std::string& text);

  std::string path_;
  std::size_t n_columns_ = 0;
  std::size_t rows_ = 0;
  std::unique_ptr<std::FILE, Closer> file_;
};

}  // namespace sievedem::io
