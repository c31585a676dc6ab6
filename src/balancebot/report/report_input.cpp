#include "balancebot/report/report_input.hpp"

#include "balancebot/analysis/numeric_csv.hpp"

#include <cmath>

namespace bb {

std::string report_row_place(const std::string& source, bool mcap, std::size_t i) {
  if (mcap) return source + ": /telemetry message " + std::to_string(i + 1);
  return source + ":" + std::to_string(i + 2) + ": row " + std::to_string(i + 1);
}

namespace {

std::string seconds_text(double v) { return std::isnan(v) ? std::string("empty (NaN)") : measurement_number_text(v) + " s"; }

void check_times(const TelemetryLog& log, const std::string& source, bool mcap) {
  ReportTimeCheck check(source, mcap);
  for (const TelemetryRow& r : log.rows) check.add(r.t);
}

void check_event_time(const nlohmann::json& summary, double first_t, const std::string& summary_source) {
  if (!summary.is_object() || !summary.contains("event_time_s")) return;
  const nlohmann::json& e = summary["event_time_s"];
  const std::string where = summary_source + ": event_time_s";
  if (!e.is_number()) throw ReportInputError(where + " = " + e.dump() + " is not a number of seconds");
  const double t = e.get<double>();
  if (!std::isfinite(t) || !(t <= kMaxReportTime_s))
    throw ReportInputError(where + " = " + seconds_text(t) + " is absurd (beyond " + measurement_number_text(kMaxReportTime_s) + " s)");
  if (t < first_t)
    throw ReportInputError(where + " = " + seconds_text(t) + " is before the log's first row (t = " + seconds_text(first_t) + ")");
}

}  // namespace

void ReportTimeCheck::add(double t) {
  const auto refuse = [&](const std::string& why) {
    throw ReportInputError(report_row_place(source_, mcap_, i_) + ", column t: " + why);
  };
  if (!std::isfinite(t)) refuse(seconds_text(t) + " is not a time (every row needs a finite t)");
  if (!(std::abs(t) <= kMaxReportTime_s))
    refuse(seconds_text(t) + " is absurd (beyond " + measurement_number_text(kMaxReportTime_s) + " s)");
  if (i_ > 0 && !(t > previous_))
    refuse(seconds_text(t) + " is not after the previous row's " + seconds_text(previous_) + " (times must increase from row to row)");
  previous_ = t;
  ++i_;
}

void check_report_run(const ReportRun& run, const std::string& source, bool mcap, const std::string& summary_source) {
  if (run.log.rows.empty())
    throw ReportInputError(source + ": the log has no rows" + (run.log.stopped_early ? " (" + run.log.problem + ")" : std::string()));
  check_times(run.log, source, mcap);
  check_event_time(run.summary, run.log.rows.front().t, summary_source);
}

}  // namespace bb
