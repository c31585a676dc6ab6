#include "run_outputs.hpp"

#include "balancebot/io/telemetry_mcap.hpp"

#include <filesystem>

namespace bb::app {

ReportRun load_run_for_report(const std::string& dir, const Config& fallback_config, const std::string& fallback_source) {
  ReportRun run = load_report_run(dir, fallback_config, fallback_source);
  return run;
}

std::string report_title(const ReportRun& run) {
  const auto& s = run.summary;
  if (s.contains("scenario") && s["scenario"].is_string()) {
    std::string t = "balancebot: " + s["scenario"].get<std::string>();
    if (s.contains("controller") && s["controller"].is_string() && s["controller"] != "none")
      t += " (" + s["controller"].get<std::string>() + ")";
    return t;
  }
  return "balancebot: " + run.label;
}

nlohmann::json write_run_mcap(const std::string& dir, const ReportRun& run) {
  const std::string path = (std::filesystem::path(dir) / "telemetry.mcap").string();
  const McapExportResult r = write_telemetry_mcap(run.log, path);
  nlohmann::json topics = nlohmann::json::object();
  for (const auto& [topic, n] : r.topic_messages) topics[topic] = n;
  return {{"path", path}, {"topics", topics}};
}

}  // namespace bb::app
