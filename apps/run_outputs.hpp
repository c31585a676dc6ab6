#pragma once
/// @file run_outputs.hpp
/// What a run directory holds besides telemetry.csv and summary.json, made
/// from those files: report.html and, on request, telemetry.mcap. Shared by
/// `balancebot sim`, `balancebot report` and `balancebot compare`.

#include "balancebot/report/report.hpp"

#include <nlohmann/json.hpp>

#include <ostream>
#include <optional>
#include <string>

namespace bb::app {

/// The file a run is read from: `path` itself if it is not a directory, else
/// DIR/telemetry.csv, or DIR/telemetry.mcap when there is no telemetry.csv.
std::string run_source(const std::string& path);

/// Reads the run at `path` (see run_source): a run directory (load_report_run)
/// or an MCAP file (load_report_run_mcap, detected by its magic), and adds
/// what the report overlays on it (the linear model's step prediction, where
/// available). @throws UsageError for an MCAP file that cannot be read.
ReportRun load_run_for_report(const std::string& path, const Config& fallback_config, const std::string& fallback_source);

/// load_run_for_report for `balancebot report` and `balancebot compare`: the
/// run is refused, before anything is written, when it cannot make a report
/// (report/report_input.hpp: no rows, times not finite, absurd or out of
/// order, a bad event_time_s; a non-finite reference from a step's event on,
/// which the linear prediction needs; a telemetry.csv without a header or a t
/// column, a summary.json that is not JSON).
/// @throws UsageError naming the file, the line, the column and the reason.
ReportRun load_checked_run_for_report(const std::string& path, const Config& fallback_config, const std::string& fallback_source);

/// A title for the report of `run`: "balancebot: SCENARIO (CONTROLLER)" or the label.
std::string report_title(const ReportRun& run);

/// The end of every run (`sim`, `run`): rewrites `dir`/summary.json with the
/// report's path (and telemetry.mcap's with `mcap`) added to its "outputs",
/// then writes report.html (and telemetry.mcap) from the run's files.
/// `mcap_compression` is "zstd" or "none". With `written` (the rows the run
/// wrote to DIR/telemetry.csv, KeptTelemetry) the report is made from those
/// instead of reading the file back: the same report.
void write_run_outputs(const std::string& dir, bool mcap, nlohmann::json& summary, const std::string& mcap_compression = "zstd",
                       std::optional<TelemetryLog> written = std::nullopt);

/// The "wrote FILE ..." line of a run's summary and, when the telemetry writer
/// fell behind, the warning with the dropped rows.
void print_outputs(std::ostream& os, const nlohmann::json& summary);

/// Writes `dir`/telemetry.mcap from `run`'s rows, with `dir`/config.yaml and
/// `dir`/summary.json attached (report/run_mcap.hpp). Returns {"path",
/// "compression", "bytes", "topics": {topic: count}, "attachments": [name...]}.
nlohmann::json write_run_mcap(const std::string& dir, const ReportRun& run, const std::string& compression = "zstd");

}  // namespace bb::app
