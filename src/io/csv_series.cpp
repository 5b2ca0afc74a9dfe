#include "io/csv_series.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>  // fmt::join (moved here in fmt 11)

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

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
  file_ = std::make_unique<Fd>();
  file_->fd = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (file_->fd < 0) {
    file_.reset();
    throw IoError(fmt::format("{}: cannot create: {}", path_, std::strerror(errno)));
  }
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
  const int fd = std::exchange(file_->fd, -1);
  file_.reset();
  if (::close(fd) != 0) throw IoError(fmt::format("{}: cannot close: {}", path_, std::strerror(errno)));
}

CsvSeries::Fd::~Fd() {
  if (fd >= 0) ::close(fd);
}

void CsvSeries::write(const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t w = ::write(file_->fd, text.data() + done, text.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      const int err = w < 0 ? errno : ENOSPC;
      // Cut the partial row off again: the file ends with its last complete row. Then refuse more.
      const bool cut = ::ftruncate(file_->fd, static_cast<off_t>(bytes_)) == 0;
      file_.reset();
      throw IoError(fmt::format("{}: cannot write: {} (the file keeps its {} complete row(s){})", path_,
                                std::strerror(err), rows_, cut ? "" : "; the partial row could not be cut off"));
    }
    done += static_cast<std::size_t>(w);
  }
  bytes_ += text.size();
}

}  // namespace sievedem::io
