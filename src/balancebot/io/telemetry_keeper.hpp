#pragma once
/// @file telemetry_keeper.hpp
/// A telemetry sink in front of a run's file writer that also keeps the rows
/// in memory, so that the run's report is made from them instead of reading
/// the file back (the file's numbers are printed in their shortest exact
/// form, so the rows read back are these, bit for bit). At most `max_rows`
/// are kept: a longer run keeps none, and its report reads (and thins) the
/// file as before. The memory is reserved at the start for the rows the run
/// expects, so that keeping a row does not allocate in the loop.

#include "balancebot/io/telemetry.hpp"
#include "balancebot/io/telemetry_csv.hpp"

#include <algorithm>
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace bb {

class TelemetryKeeper final : public TelemetrySink {
 public:
  /// @param inner where every row goes (the file writer; not owned, not null)
  /// @param max_rows the most rows kept (0: none)
  /// @param expected_rows the rows the run expects, reserved at once (at most max_rows)
  TelemetryKeeper(TelemetrySink& inner, std::size_t max_rows, std::size_t expected_rows) : inner_(inner), max_rows_(max_rows) {
    if (max_rows_ == 0) {
      overflowed_ = true;
      return;
    }
    rows_.reserve(std::min(expected_rows, max_rows_));
  }

  void write(const TelemetryRow& row) override {
    inner_.write(row);
    if (overflowed_) return;
    if (rows_.size() == max_rows_) {  // too many for the page: the report reads the file
      overflowed_ = true;
      std::vector<TelemetryRow>().swap(rows_);
      return;
    }
    rows_.push_back(row);
  }
  void flush() override { inner_.flush(); }
  void close() override { inner_.close(); }

  /// The rows as a log read back from the file would hold them (every
  /// column, in file order), or nothing if more than max_rows were written.
  std::optional<TelemetryLog> take() {
    if (overflowed_) return std::nullopt;
    TelemetryLog log;
    log.columns.reserve(kTelemetryColumnCount);
    for (const auto& c : kTelemetryColumns) log.columns.emplace_back(c.name);
    log.rows = std::move(rows_);
    overflowed_ = true;  // taken: a second take() has nothing
    return log;
  }

 private:
  TelemetrySink& inner_;
  std::size_t max_rows_;
  bool overflowed_ = false;
  std::vector<TelemetryRow> rows_;
};

}  // namespace bb
