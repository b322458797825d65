// Telemetry: telemetry.csv written as the run goes (a crash keeps what was written; flushed every
// tenth row) and summary.json at the end. Rows are formatted with fixed precision so that the same
// scenario and seed give byte-identical files; machine-dependent quantities (solve times) go to
// summary.json only. A value that does not exist at a row's instant is an empty cell, not a
// stand-in number that a plot or a reader could mistake for a measurement.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

namespace rvs::engine {

/// The value of a cell that has none at that instant (no ball thrown yet, no clearance measured
/// yet): write_row writes it as an empty cell. A NaN with a payload of its own, so that a NaN that
/// arithmetic produced (a bug) is still written as "nan" instead of passing for "no value".
double no_value();
bool is_no_value(double v);

class TelemetryWriter {
 public:
  /// Opens `path` and writes the header (names with units). Throws std::runtime_error naming the
  /// path when it cannot be created.
  TelemetryWriter(const std::string& path, const std::vector<std::string>& columns);
  ~TelemetryWriter();
  TelemetryWriter(const TelemetryWriter&) = delete;
  TelemetryWriter& operator=(const TelemetryWriter&) = delete;

  /// One row; values.size() must equal the number of columns. A no_value() cell is left empty.
  void write_row(const double* values, std::size_t count);
  void flush();
  std::size_t rows() const { return rows_; }

 private:
  std::FILE* file_ = nullptr;
  std::size_t columns_ = 0, rows_ = 0;
  std::string path_;
};

}  // namespace rvs::engine
