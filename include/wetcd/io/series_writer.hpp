#pragma once
// The time series (DIR/series.csv): one CSV row per output step under a header of column names.
// Values are printed so that they read back bit for bit: integral values below 2^53 without a
// decimal point (step, counts), everything else with 17 significant digits.
// Not collective: one rank owns the series.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace wetcd::io {

class SeriesWriter {
 public:
  // Where a restarted run picks the series up: rows with step <= step are kept.
  struct RestartFrom {
    std::uint64_t step = 0;
  };

  // A new series: creates or truncates path and writes the header.
  SeriesWriter(const std::string& path, std::vector<std::string> columns);
  // Continues the series of a run restarted at restart.step: the header must equal columns
  // (else wetcd::InputError), rows after the restart step are dropped (the run recomputes
  // them) by rewriting the file through path + ".tmp". Needs a column named "step".
  SeriesWriter(const std::string& path, std::vector<std::string> columns, RestartFrom restart);

  // One row, in the order of the columns; written at once (no buffer) so that a killed run keeps
  // its rows. Throws std::invalid_argument on a wrong value count, wetcd::RuntimeFailure on I/O
  // errors (a full disk: "series PATH: cannot write: No space left on device"), after cutting
  // the file back to its last whole row, so that no half row is left behind.
  void append(const std::vector<double>& values);

  const std::string& path() const { return path_; }
  const std::vector<std::string>& columns() const { return columns_; }

 private:
  void open(bool append);
  void write_line(const std::string& line);

  std::string path_;
  std::vector<std::string> columns_;
  int fd_ = -1;  // a plain descriptor: a failed write can be cut back exactly (ftruncate)

 public:
  ~SeriesWriter();
  SeriesWriter(const SeriesWriter&) = delete;
  SeriesWriter& operator=(const SeriesWriter&) = delete;
};

}  // namespace wetcd::io
