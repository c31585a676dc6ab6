#pragma once
/// @file report.hpp
/// The run report: one self-contained HTML file (report.html) with the run's
/// scenario, configuration and metrics, time-series plots of every telemetry
/// column that has data, the step response (step scenarios) with the linear
/// model's prediction, the top view of the paths (driving scenarios) and an
/// animated replay. Several runs in one report overlay each other (compare).
///
/// The page carries everything it needs: the plotting library (uPlot), its
/// script and style (web/report/, compiled into the program) and the data,
/// each column as base64 of little-endian float32 (t as float64), full rate.
/// It makes no network requests (its Content-Security-Policy forbids them).

#include "balancebot/config/config.hpp"
#include "balancebot/io/telemetry_csv.hpp"

#include <nlohmann/json.hpp>

#include <span>
#include <string>
#include <vector>

namespace bb {

/// A predicted response drawn over the run's data, e.g. the linear closed-loop model's step response.
struct ReportPrediction {
  std::string label;   ///< legend text
  std::string column;  ///< the telemetry column it predicts, e.g. "phi"
  std::vector<double> t_s, value;
};

/// One run as the report shows it.
struct ReportRun {
  std::string label;                                  ///< legend and table header
  nlohmann::json summary = nlohmann::json::object();  ///< summary.json as written by the run
  Config config;                                      ///< the configuration the run used
  std::string config_source;                          ///< where `config` came from, shown in the report
  TelemetryLog log;
  std::vector<ReportPrediction> predictions;
  std::size_t file_rows = 0;     ///< rows in the telemetry file
  std::size_t thinned_every = 1; ///< rows of the file per pair of rows in `log` (1: `log` holds every row)
};

/// The most rows a report holds of a run (1000 s at 100 Hz). A longer log is
/// read as a stream and thinned: each bucket of `ReportRun::thinned_every`
/// rows becomes two, the least and the greatest value of every column over the
/// bucket (at its first and its last time), so each excursion stays on the
/// plots, and neither the memory the report takes nor the page grows with the
/// length of the run.
inline constexpr std::size_t kReportMaxRows = 100000;

/// Reads a run directory: DIR/telemetry.csv (required), DIR/summary.json and
/// DIR/config.yaml when present; without config.yaml, `fallback_config` is used
/// (and named as such in the report). A truncated CSV is read up to its last
/// good row and the report says where it stopped. A log of more than
/// `max_rows` rows is thinned to at most that many (kReportMaxRows), its times
/// checked row by row as it is read (report_input.hpp).
/// @throws std::runtime_error if telemetry.csv is missing or unreadable or summary.json is not JSON.
/// @throws ReportInputError (report_input.hpp) for a thinned log's bad time.
/// @throws ConfigError if DIR/config.yaml is invalid.
ReportRun load_report_run(const std::string& dir, const Config& fallback_config, const std::string& fallback_source,
                          std::size_t max_rows = kReportMaxRows);

/// The same for a run that has just written DIR/telemetry.csv, from the rows
/// it wrote (`written`: every row, at most kReportMaxRows, as the file reads
/// back: io/telemetry_keeper.hpp) instead of the file; the same report.
/// @throws as above, for summary.json and config.yaml.
ReportRun load_report_run(const std::string& dir, TelemetryLog written, const Config& fallback_config, const std::string& fallback_source);

/// The whole page.
std::string render_report_html(std::span<const ReportRun> runs, const std::string& title);
inline std::string render_report_html(const std::vector<ReportRun>& runs, const std::string& title) {
  return render_report_html(std::span<const ReportRun>(runs), title);
}

/// Writes render_report_html() to `path`.
/// @throws std::runtime_error if the file cannot be written.
void write_report_html(const std::string& path, std::span<const ReportRun> runs, const std::string& title);
inline void write_report_html(const std::string& path, const std::vector<ReportRun>& runs, const std::string& title) {
  write_report_html(path, std::span<const ReportRun>(runs), title);
}

/// Standard base64 (RFC 4648, with padding) of `bytes`.
std::string base64_encode(std::string_view bytes);

}  // namespace bb
