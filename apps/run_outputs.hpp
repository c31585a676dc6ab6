#pragma once
/// @file run_outputs.hpp
/// What a run directory holds besides telemetry.csv and summary.json, made
/// from those files: report.html and, on request, telemetry.mcap. Shared by
/// `balancebot sim`, `balancebot report` and `balancebot compare`.

#include "balancebot/report/report.hpp"

#include <nlohmann/json.hpp>

#include <ostream>
#include <string>

namespace bb::app {

/// Reads the run in `dir` (see load_report_run) and adds what the report
/// overlays on it (the linear model's step prediction, where available).
ReportRun load_run_for_report(const std::string& dir, const Config& fallback_config, const std::string& fallback_source);

/// A title for the report of `run`: "balancebot: SCENARIO (CONTROLLER)" or the label.
std::string report_title(const ReportRun& run);

/// The end of every run (`sim`, `run`): rewrites `dir`/summary.json with the
/// report's path (and telemetry.mcap's with `mcap`) added to its "outputs",
/// then writes report.html (and telemetry.mcap) from the run's files.
void write_run_outputs(const std::string& dir, bool mcap, nlohmann::json& summary);

/// The "wrote FILE ..." line of a run's summary and, when the telemetry writer
/// fell behind, the warning with the dropped rows.
void print_outputs(std::ostream& os, const nlohmann::json& summary);

/// Writes `dir`/telemetry.mcap from `run`'s rows. Returns {"path", "topics": {topic: count}}.
nlohmann::json write_run_mcap(const std::string& dir, const ReportRun& run);

}  // namespace bb::app
