#include "run_outputs.hpp"

#include "balancebot/control/design.hpp"
#include "balancebot/io/telemetry_mcap.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace bb::app {

namespace {

double number_or(const nlohmann::json& j, const char* key, double fallback) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

// The linear closed loop's response to the run's step (control/design.hpp,
// linear_step_response), for step scenarios whose summary names the signal,
// the step size and the event time. The planar model predicts body-angle and
// wheel-position steps; x = r phi for a position step in metres. Velocity and
// heading steps have no linear prediction (the model has no velocity
// reference and no yaw).
void add_linear_prediction(ReportRun& run) {
  const auto& s = run.summary;
  if (!s.is_object() || !s.contains("signal") || !s["signal"].is_string() || !s.contains("step") || !s["step"].is_number()) return;
  const std::string signal = s["signal"].get<std::string>();
  const std::string controller = s.value("controller", std::string());
  if (controller != "pid" && controller != "lqr") return;
  const double step = s["step"].get<double>();
  const double t0 = number_or(s, "event_time_s", 0.0);
  const double end = run.log.rows.empty() ? 0.0 : run.log.rows.back().t;
  if (!(end > t0) || !std::isfinite(step)) return;
  const double r = run.config.robot.wheel_radius_m;
  StepTarget target{};
  double amplitude = step, scale = 1.0;
  bool use_theta = false;
  if (signal == "true_theta" || signal == "theta") {
    target = StepTarget::theta;
    use_theta = true;
  } else if (signal == "true_x" || signal == "x") {
    target = StepTarget::phi;  // x = r phi: a step of `step` metres is step / r radians
    amplitude = step / r;
    scale = r;
  } else if (signal == "true_phi" || signal == "phi") {
    target = StepTarget::phi;
  } else {
    return;
  }
  const nlohmann::json info = s.value("stepinfo", nlohmann::json::object());
  const double y0 = number_or(info, "initial_value", 0.0);
  const auto samples = linear_step_response(run.config, controller == "lqr" ? ControllerKind::lqr : ControllerKind::pid, target,
                                            amplitude, end - t0);
  ReportPrediction p;
  p.label = "linear model (" + controller + ")";
  p.column = signal;
  for (const auto& q : samples) {
    p.t_s.push_back(t0 + q.t_s);
    p.value.push_back(y0 + scale * (use_theta ? q.theta_rad : q.phi_rad));
  }
  run.predictions.push_back(std::move(p));
}

}  // namespace

ReportRun load_run_for_report(const std::string& dir, const Config& fallback_config, const std::string& fallback_source) {
  ReportRun run = load_report_run(dir, fallback_config, fallback_source);
  try {
    add_linear_prediction(run);
  } catch (const std::exception& e) {  // no prediction (e.g. a design that fails): the report says so
    run.summary["report_note"] = std::string("no linear model prediction: ") + e.what();
  }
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

void write_run_outputs(const std::string& out_dir, bool mcap, nlohmann::json& summary) {
  const std::filesystem::path dir(out_dir);
  const std::string report = (dir / "report.html").string();
  summary["outputs"]["report_html"] = report;
  if (mcap) summary["outputs"]["telemetry_mcap"] = (dir / "telemetry.mcap").string();
  // summary.json first, so that the report shows it as `balancebot report` will.
  const std::string path = (dir / "summary.json").string();
  summary["outputs"]["summary_json"] = path;
  {
    std::ofstream out(path);
    out << summary.dump(2) << "\n";
    if (!out) throw std::runtime_error("cannot write " + path);
  }
  const ReportRun run = load_run_for_report(out_dir, Config{}, "built-in seed robot");
  write_report_html(report, {run}, report_title(run));
  if (mcap) write_run_mcap(out_dir, run);
}

void print_outputs(std::ostream& os, const nlohmann::json& s) {
  if (s.contains("outputs")) {
    os << "wrote";
    for (const auto& [k, v] : s["outputs"].items()) os << " " << v.get<std::string>();
    os << "\n";
  }
  if (s.value("telemetry_dropped_rows", 0) > 0) os << "warning: " << s["telemetry_dropped_rows"] << " telemetry rows dropped (writer fell behind)\n";
}

}  // namespace bb::app
