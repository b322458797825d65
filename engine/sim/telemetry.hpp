// Telemetry: telemetry.csv written as the run goes (a crash keeps what was written; flushed every
// tenth row) and summary.json at the end. Rows are formatted with fixed precision so that the same
// scenario and seed give byte-identical files; wall-clock quantities (solve times) go to
// summary.json only.
#pragma once

#include <cstdio>
#include <string>
#include <vector>

namespace rvs::engine {

class TelemetryWriter {
 public:
  /// Opens `path` and writes the header (names with units). Throws std::runtime_error naming the
  /// path when it cannot be created.
  TelemetryWriter(const std::string& path, const std::vector<std::string>& columns);
  ~TelemetryWriter();
  TelemetryWriter(const TelemetryWriter&) = delete;
  TelemetryWriter& operator=(const TelemetryWriter&) = delete;

  /// One row; values.size() must equal the number of columns.
  void write_row(const double* values, std::size_t count);
  void flush();
  std::size_t rows() const { return rows_; }

 private:
  std::FILE* file_ = nullptr;
  std::size_t columns_ = 0, rows_ = 0;
  std::string path_;
};

}  // namespace rvs::engine
