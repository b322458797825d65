// Telemetry CSV writer (see telemetry.hpp).
#include "engine/sim/telemetry.hpp"

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace rvs::engine {
namespace {

constexpr std::uint64_t kNoValueBits = 0x7ff80000000e3a17ULL;  // a quiet NaN; the payload is ours

}  // namespace

double no_value() {
  double v;
  std::memcpy(&v, &kNoValueBits, sizeof v);
  return v;
}

bool is_no_value(double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return bits == kNoValueBits;
}

TelemetryWriter::TelemetryWriter(const std::string& path, const std::vector<std::string>& columns)
    : columns_(columns.size()), path_(path) {
  file_ = std::fopen(path.c_str(), "w");
  if (!file_) {
    throw std::runtime_error("cannot create telemetry file '" + path + "': " + std::strerror(errno));
  }
  for (std::size_t i = 0; i < columns.size(); ++i) std::fprintf(file_, "%s%s", i ? "," : "", columns[i].c_str());
  std::fputc('\n', file_);
  std::fflush(file_);
}

TelemetryWriter::~TelemetryWriter() {
  if (file_) std::fclose(file_);
}

void TelemetryWriter::write_row(const double* values, std::size_t count) {
  if (count != columns_) throw std::logic_error("telemetry row has the wrong number of columns");
  for (std::size_t i = 0; i < count; ++i) {
    if (i) std::fputc(',', file_);
    if (!is_no_value(values[i])) std::fprintf(file_, "%.6g", values[i]);
  }
  std::fputc('\n', file_);
  if (++rows_ % 10 == 0) std::fflush(file_);
}

void TelemetryWriter::flush() { std::fflush(file_); }

}  // namespace rvs::engine
