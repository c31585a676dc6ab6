#pragma once
/// @file report_input.hpp
/// What `balancebot report` and `balancebot compare` refuse in a run before
/// they write anything: a log without rows, and times that are not finite,
/// absurd or out of order (in the telemetry's `t` column and the summary's
/// `event_time_s`). Each message names the file, the line (or MCAP message),
/// the column or key and the reason.

#include "balancebot/report/report.hpp"

#include <cstddef>
#include <stdexcept>
#include <string>
#include <utility>

namespace bb {

/// A run the report cannot be made from: bad input, not a failure.
struct ReportInputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Times (telemetry `t`, summary `event_time_s`) beyond this many seconds
/// (about 11.6 days) are refused as absurd: no run lasts so long, and beyond
/// it lies what a corrupted cell holds (1e300).
inline constexpr double kMaxReportTime_s = 1e6;

/// Where row `i` (0-based) of a run read from `source` is, for messages:
/// "FILE:LINE: row N" for a CSV (the header is line 1), "FILE: /telemetry
/// message N" for an MCAP file (`mcap`).
std::string report_row_place(const std::string& source, bool mcap, std::size_t i);

/// The checks of the `t` column, one row at a time (as a long log is read):
/// finite, within kMaxReportTime_s, after the previous row's.
class ReportTimeCheck {
 public:
  ReportTimeCheck(std::string source, bool mcap) : source_(std::move(source)), mcap_(mcap) {}
  /// @throws ReportInputError naming the row's place and the reason.
  void add(double t);

 private:
  std::string source_;
  bool mcap_;
  std::size_t i_ = 0;
  double previous_ = 0.0;
};

/// Refuses `run`, read from `source` (its summary from `summary_source`):
/// - no rows: "SOURCE: the log has no rows" (as `balancebot odometry` says),
///   with the reason when the reading stopped early;
/// - a row whose t is not a number, beyond kMaxReportTime_s in magnitude or
///   not after the previous row's;
/// - a summary `event_time_s` that is not a number or lies outside
///   [first t, kMaxReportTime_s].
/// @throws ReportInputError naming the place, the column and the reason.
void check_report_run(const ReportRun& run, const std::string& source, bool mcap, const std::string& summary_source);

}  // namespace bb
