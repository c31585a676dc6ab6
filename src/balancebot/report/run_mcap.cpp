#include "balancebot/report/run_mcap.hpp"

#include "balancebot/control/safety.hpp"

#include <cmath>
#include <filesystem>

namespace bb {

namespace {

std::string mode_name(int code) {
  return code >= 0 && code <= static_cast<int>(SafetyMode::fault_hold) ? to_string(static_cast<SafetyMode>(code)) : "mode " + std::to_string(code);
}
std::string reason_name(int code) {
  return code >= 0 && code < kSafetyReasonCount ? to_string(static_cast<SafetyReason>(code)) : "reason " + std::to_string(code);
}

}  // namespace

std::vector<McapLogEntry> safety_log_entries(const TelemetryLog& log) {
  std::vector<McapLogEntry> out;
  bool first = true;
  int mode = 0, reason = 0;
  for (const auto& row : log.rows) {
    if (!std::isfinite(row.mode) || !std::isfinite(row.reason) || std::abs(row.mode) > 1e6 || std::abs(row.reason) > 1e6) continue;
    const int m = static_cast<int>(std::lround(row.mode)), r = static_cast<int>(std::lround(row.reason));
    if (!first && m == mode && r == reason) continue;
    McapLogEntry e;
    e.t_ns = telemetry_time_ns(row.t);
    e.name = "safety";
    e.message = (first || m == mode ? mode_name(m) : mode_name(mode) + " -> " + mode_name(m)) + ": " + reason_name(r);
    const auto sm = static_cast<SafetyMode>(m);
    if (r == static_cast<int>(SafetyReason::startup) || r == static_cast<int>(SafetyReason::disarm_command) ||
        (m != mode && (sm == SafetyMode::soft_start || sm == SafetyMode::armed))) {
      e.level = McapLogLevel::info;
    } else if (!first && m == static_cast<int>(SafetyMode::disarmed) && mode != static_cast<int>(SafetyMode::disarmed)) {
      e.level = McapLogLevel::error;
    } else {
      e.level = McapLogLevel::warning;
    }
    out.push_back(std::move(e));
    first = false;
    mode = m;
    reason = r;
  }
  return out;
}

McapExportOptions run_mcap_options(const ReportRun& run, const std::string& config_yaml, const std::string& summary_json,
                                   const std::string& command_line, McapCompression compression) {
  McapExportOptions o;
  o.compression = compression;
  auto& meta = o.metadata["balancebot"];
  meta["version"] = BB_VERSION;
  if (!command_line.empty()) meta["command_line"] = command_line;
  const auto& s = run.summary;
  for (const char* key : {"scenario", "controller", "seed"})
    if (s.is_object() && s.contains(key)) meta[key] = s[key].is_string() ? s[key].get<std::string>() : s[key].dump();
  meta["config_source"] = run.config_source;
  if (!config_yaml.empty()) o.attachments.push_back({"config.yaml", "application/yaml", config_yaml});
  if (!summary_json.empty()) o.attachments.push_back({"summary.json", "application/json", summary_json});
  o.log = safety_log_entries(run.log);
  o.body_height_m = run.config.robot.wheel_radius_m;
  return o;
}

ReportRun load_report_run_mcap(const std::string& path, const Config& fallback_config, const std::string& fallback_source) {
  namespace fs = std::filesystem;
  const McapContents mcap = read_mcap(path, {"/telemetry"});
  ReportRun run;
  const fs::path p = fs::path(path).lexically_normal();
  run.label = p.stem().string();
  if (p.filename() == "telemetry.mcap") {
    const std::string dir = fs::absolute(p).parent_path().filename().string();
    if (!dir.empty()) run.label = dir;
  }
  run.log = telemetry_from_mcap(mcap, path);
  run.file_rows = run.log.rows.size();
  if (const auto* a = mcap.attachment("summary.json")) {
    try {
      run.summary = nlohmann::json::parse(a->data);
    } catch (const nlohmann::json::parse_error& e) {
      throw std::runtime_error(path + ": attachment summary.json is not valid JSON: " + e.what());
    }
  }
  if (const auto* a = mcap.attachment("config.yaml")) {
    run.config_source = path + " (attachment config.yaml)";
    run.config = load_config_text(a->data, run.config_source);
  } else {
    run.config = fallback_config;
    run.config_source = fallback_source + " (no config.yaml attachment in " + path + ")";
  }
  return run;
}

}  // namespace bb
