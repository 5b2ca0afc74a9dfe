#include "io/csv_series.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>  // fmt::join (moved here in fmt 11)

#include <cerrno>
#include <cstring>

namespace sievedem::io {

namespace {

void check_csv_text(const std::string& text, const char* what, const std::string& path) {
  if (text.find_first_of(",\"[]\r\n") != std::string::npos)
    throw IoError(fmt::format("{}: CSV {} '{}' contains one of , \" [ ] or a line break", path, what, text));
}

}  // namespace

CsvSeries::CsvSeries(const std::string& path, std::vector<Column> columns)
    : path_(path), n_columns_(columns.size()) {
  std::string header;
  for (const Column& column : columns) {
    if (column.name.empty()) throw IoError(fmt::format("{}: CSV column with an empty name", path_));
    check_csv_text(column.name, "column name", path_);
    check_csv_text(column.unit, "unit", path_);
    if (!header.empty()) header += ',';
    header += fmt::format("{} [{}]", column.name, column.unit);
  }
  file_.reset(std::fopen(path_.c_str(), "w"));
  if (!file_) throw IoError(fmt::format("{}: cannot create: {}", path_, std::strerror(errno)));
  write(header + '\n');
}

void CsvSeries::append(const std::vector<double>& row) {
  if (!file_) throw IoError(fmt::format("{}: append after the CSV file was closed", path_));
  if (row.size() != n_columns_)
    throw IoError(fmt::format("{}: CSV row has {} values, but {} columns were declared", path_, row.size(),
                              n_columns_));
  // fmt's "{}" is the shortest representation that reads back to the same double.
  write(fmt::format("{}\n", fmt::join(row, ",")));
  ++rows_;
}

void CsvSeries::close() {
  if (!file_) return;
  std::FILE* file = file_.release();
  if (std::fclose(file) != 0) throw IoError(fmt::format("{}: cannot close: {}", path_, std::strerror(errno)));
}

void CsvSeries::write(const std::string& text) {
  if (std::fwrite(text.data(), 1, text.size(), file_.get()) != text.size() || std::fflush(file_.get()) != 0)
    throw IoError(fmt::format("{}: cannot write: {}", path_, std::strerror(errno)));
}

}  // namespace sievedem::io
