#pragma once
/// @file run_mcap.hpp
/// A run as a self-describing MCAP file and back: what the export writes
/// besides the telemetry (the run's configuration and summary as attachments,
/// a "balancebot" metadata record, the safety transitions on `/log`), and a
/// run read back from such a file for the report.

#include "balancebot/io/telemetry_mcap.hpp"
#include "balancebot/report/report.hpp"

#include <map>
#include <string>
#include <vector>

namespace bb {

/// The safety transitions of `log` as `/log` entries (name "safety"): the
/// first row's state, then every row whose `mode` or `reason` differs from the
/// row before. The message names the modes and the reason
/// ("armed -> disarmed: tip_over"; "disarmed: battery_low" when the mode
/// stays, e.g. an arming refused); the level is info for arming, the soft
/// start's end and a commanded disarm, error for any other fall back to
/// disarmed from an armed mode, warning otherwise (holds, refusals). Rows
/// without a finite mode and reason are skipped.
std::vector<McapLogEntry> safety_log_entries(const TelemetryLog& log);

/// What the run's MCAP carries besides the telemetry:
/// - metadata "balancebot": version, command_line (when given), scenario,
///   controller and seed (from the summary, when there), config_source;
/// - attachments config.yaml (`config_yaml`, application/yaml) and
///   summary.json (`summary_json`, application/json), each when not empty;
/// - `/log`: safety_log_entries(run.log); `/tf` at the run's wheel radius.
McapExportOptions run_mcap_options(const ReportRun& run, const std::string& config_yaml, const std::string& summary_json,
                                   const std::string& command_line, McapCompression compression);

/// Reads a run from an MCAP file (as `balancebot sim --mcap` writes): the rows
/// of `/telemetry`, summary.json and config.yaml from its attachments (without
/// the config.yaml attachment, `fallback_config`, named so in the report). The
/// label is the directory's name for DIR/telemetry.mcap, else the file's stem.
/// @throws McapError for a file that is not a valid MCAP or has no `/telemetry`;
/// std::runtime_error for an attached summary.json that is not JSON;
/// ConfigError for an attached config.yaml that is invalid.
ReportRun load_report_run_mcap(const std::string& path, const Config& fallback_config, const std::string& fallback_source);

}  // namespace bb
