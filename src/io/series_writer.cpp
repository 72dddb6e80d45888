#include "wetcd/io/series_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "wetcd/core/errors.hpp"
#include "wetcd/io/atomic_file.hpp"

namespace wetcd::io {

namespace {

// RFC 4180 quoting, only where a name needs it (wall names come from the user).
std::string csv_cell(const std::string& name) {
  if (name.find_first_of(",\"\r\n") == std::string::npos) return name;
  std::string quoted = "\"";
  for (char c : name) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::string header_line(const std::vector<std::string>& columns) {
  std::string line;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i > 0) line += ',';
    line += csv_cell(columns[i]);
  }
  return line;
}

std::string format_value(double value) {
  char buffer[40];
  if (value == 0 && std::signbit(value)) return "-0";  // an integer print would lose the sign
  if (std::isfinite(value) && value == std::trunc(value) && std::fabs(value) < 0x1p53)
    std::snprintf(buffer, sizeof buffer, "%lld", static_cast<long long>(value));
  else
    std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

std::vector<std::string> split_cells(const std::string& line) {
  std::vector<std::string> cells;
  std::size_t start = 0;
  while (true) {
    std::size_t comma = line.find(',', start);
    cells.push_back(line.substr(start, comma - start));
    if (comma == std::string::npos) return cells;
    start = comma + 1;
  }
}

// The rows of the existing series up to and including restart_step, header checked.
std::vector<std::string> rows_to_keep(const std::string& path, const std::string& header,
                                      std::size_t columns, std::size_t step_column,
                                      std::uint64_t restart_step) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("series " + path + ": cannot open it to continue the restarted run");
  std::stringstream content;
  content << in.rdbuf();
  const std::string text = content.str();

  std::vector<std::string> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    // A last line without its newline is a row cut short by a killed run: drop it.
    if (end == std::string::npos) break;
    std::string line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
    start = end + 1;
  }
  if (lines.empty()) throw InputError("series " + path + ": has no header line");
  if (lines.front() != header)
    throw InputError("series " + path + ": header \"" + lines.front() +
                     "\" does not match the columns of this run \"" + header + "\"");

  std::vector<std::string> kept;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    if (lines[i].empty()) continue;
    const std::vector<std::string> cells = split_cells(lines[i]);
    if (cells.size() != columns)
      throw InputError("series " + path + ": line " + std::to_string(i + 1) + " has " +
                       std::to_string(cells.size()) + " values, expected " +
                       std::to_string(columns));
    const std::string& step_text = cells[step_column];
    char* end = nullptr;
    errno = 0;
    const double step = std::strtod(step_text.c_str(), &end);
    if (step_text.empty() || *end != '\0' || errno != 0 || !(step >= 0))
      throw InputError("series " + path + ": line " + std::to_string(i + 1) +
                       " has step \"" + step_text + "\", not a step number");
    if (step <= static_cast<double>(restart_step)) kept.push_back(lines[i]);
  }
  return kept;
}

}  // namespace

SeriesWriter::SeriesWriter(const std::string& path, std::vector<std::string> columns)
    : path_(path), columns_(std::move(columns)) {
  open(false);
  write_line(header_line(columns_));
}

SeriesWriter::SeriesWriter(const std::string& path, std::vector<std::string> columns,
                           RestartFrom restart)
    : path_(path), columns_(std::move(columns)) {
  const auto step_at = std::find(columns_.begin(), columns_.end(), "step");
  if (step_at == columns_.end())
    throw std::invalid_argument("series " + path_ + ": a restarted series needs a step column");
  const std::string header = header_line(columns_);
  const std::vector<std::string> kept =
      rows_to_keep(path_, header, columns_.size(),
                   static_cast<std::size_t>(step_at - columns_.begin()), restart.step);

  // Rewrite through a temporary so that a failure here leaves the old series intact.
  try {
    write_file_atomically(path_, [&](std::ostream& out) {
      out << header << '\n';
      for (const std::string& row : kept) out << row << '\n';
    });
  } catch (const AtomicWriteError& e) {
    throw RuntimeFailure("series " + path_ + ": " + e.detail());
  }
  open(true);
}

SeriesWriter::~SeriesWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void SeriesWriter::open(bool append) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | (append ? O_APPEND : O_TRUNC), 0666);
  if (fd_ < 0)
    throw RuntimeFailure("series " + path_ + ": cannot open for writing: " + std::strerror(errno));
}

void SeriesWriter::write_line(const std::string& line) {
  const std::string text = line + '\n';
  const off_t whole = ::lseek(fd_, 0, SEEK_END);  // where the last whole row ends
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      // A full disk may take part of the row (a short write, then ENOSPC): cut it off again.
      const int cause = n < 0 ? errno : ENOSPC;
      // (should that fail too, the cut row has no newline, and a restart drops such a row)
      if (whole >= 0) (void)!::ftruncate(fd_, whole);
      throw RuntimeFailure("series " + path_ + ": cannot write: " + std::strerror(cause));
    }
    written += std::size_t(n);
  }
}

void SeriesWriter::append(const std::vector<double>& values) {
  if (values.size() != columns_.size())
    throw std::invalid_argument("series " + path_ + ": " + std::to_string(values.size()) +
                                " values for " + std::to_string(columns_.size()) + " columns");
  std::string line;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) line += ',';
    line += format_value(values[i]);
  }
  write_line(line);
}

}  // namespace wetcd::io
