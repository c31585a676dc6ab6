#pragma once
/// @file telemetry_csv.hpp
/// telemetry.csv: header row of column names (kTelemetryColumns order), then one
/// row per control tick; numbers in shortest round-trip form, NaN as an empty
/// field. Same rows in, same bytes out (runs with the same seed are byte-identical).

#include "balancebot/io/telemetry.hpp"

#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace bb {

/// Where the control loop's telemetry goes.
class TelemetrySink {
 public:
  virtual ~TelemetrySink() = default;
  virtual void write(const TelemetryRow& row) = 0;
  /// Makes everything written so far durable in the file.
  virtual void flush() = 0;
  virtual void close() = 0;
};

/// Formats one row (no newline) into `out`, replacing its contents.
void format_telemetry_csv_row(const TelemetryRow& row, std::string& out);

/// The same text as format_telemetry_csv_row, row after row: each column's
/// last value and its text are kept, so a value the column held in the row
/// before (a mode, a flag, a held reference, a sensor between updates) is
/// copied instead of formatted again. The writers' formatter.
class TelemetryCsvFormatter {
 public:
  /// Formats `row` (no newline) and appends it to `out`.
  void append(const TelemetryRow& row, std::string& out);

 private:
  struct Cell {
    std::uint64_t bits = 0;  ///< the value's bit pattern (so -0 and 0, and NaNs, stay apart)
    std::uint8_t length = 0;
    bool valid = false;
    std::array<char, 32> text{};
  };
  std::array<Cell, kTelemetryColumnCount> cells_{};
};
/// The header line (no newline).
std::string telemetry_csv_header();

/// Synchronous CSV writer.
/// @throws std::runtime_error if the file cannot be created or written.
class CsvTelemetryWriter final : public TelemetrySink {
 public:
  explicit CsvTelemetryWriter(const std::string& path);
  ~CsvTelemetryWriter() override;
  CsvTelemetryWriter(const CsvTelemetryWriter&) = delete;
  CsvTelemetryWriter& operator=(const CsvTelemetryWriter&) = delete;
  void write(const TelemetryRow& row) override;
  void flush() override;
  void close() override;

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  std::string line_;
  TelemetryCsvFormatter format_;
};

/// A telemetry file read back. Columns the file lacks stay NaN; columns this
/// build does not know are ignored. A truncated or corrupted file yields the
/// rows before the first bad line, with `stopped_early` set and `problem`
/// saying at which line and why.
struct TelemetryLog {
  std::vector<std::string> columns;  ///< as in the file's header
  std::vector<TelemetryRow> rows;
  bool stopped_early = false;
  std::string problem;
  [[nodiscard]] bool has_column(const std::string& name) const;
};

/// @throws std::runtime_error if the file cannot be opened or has no valid header.
TelemetryLog read_telemetry_csv(const std::string& path);

/// The same file read row by row: each good row goes to `each` (in file
/// order) and none is kept, so `rows` of the result stays empty; the number
/// read is `*rows_read`.
/// @throws std::runtime_error if the file cannot be opened or has no valid header.
TelemetryLog read_telemetry_csv(const std::string& path, const std::function<void(const TelemetryRow&)>& each, std::size_t* rows_read);

/// The number of lines in a file (its newlines), counted without parsing:
/// the size of the work before it is done.
/// @throws std::runtime_error if the file cannot be opened.
std::size_t count_lines(const std::string& path);

}  // namespace bb
