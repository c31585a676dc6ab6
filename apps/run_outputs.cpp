#include "run_outputs.hpp"
#include "balancebot/core/atomic_file.hpp"

#include "balancebot/control/design.hpp"
#include "balancebot/io/telemetry_mcap.hpp"
#include "balancebot/report/report_input.hpp"
#include "balancebot/report/run_mcap.hpp"
#include "balancebot/analysis/numeric_csv.hpp"
#include "command.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace bb::app {

namespace {

double number_or(const nlohmann::json& j, const char* key, double fallback) {
  return j.is_object() && j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

// The linear closed loop's response to the reference the run actually used
// (control/design.hpp, linear_response), for step scenarios whose summary
// names the signal, the step size and the event time. The control step makes
// a ramp of a position step (at drive.max_speed_mps), so the model is driven
// by the run's own reference column from the event on (ref_phi for a position
// step, ref_theta for a body-angle step), relative to its value just before
// the event; step-theta runs with the position loop off, and so does its
// model. The LQR's rates pass through the estimator's low-pass filters as in
// the control step; the angles are taken as exact (the complementary filter's
// error from the body's acceleration is not modelled). The
// planar model predicts body-angle and wheel-position steps; x = r phi for a
// position step in metres. Velocity and heading steps have no linear
// prediction (the model has no velocity reference and no yaw). A CSV without
// the reference column gets the response to the raw step, labelled so. A
// checked run (`report`, `compare`: `checked.source` set) with the column but
// a non-finite value in it from the event on is refused (UsageError naming the
// row); the simulator's own outputs then get the raw step.
struct CheckedSource {
  std::optional<std::string> source;  ///< the file the rows were read from, for messages
  bool mcap = false;
};

void add_linear_prediction(ReportRun& run, const CheckedSource& checked) {
  const auto& s = run.summary;
  if (!s.is_object() || !s.contains("signal") || !s["signal"].is_string() || !s.contains("step") || !s["step"].is_number()) return;
  const std::string signal = s["signal"].get<std::string>();
  const std::string controller = s.value("controller", std::string());
  const std::optional<ControllerKind> parsed = parse_controller_kind(controller);
  if (!parsed) return;
  const double step = s["step"].get<double>();
  const double t0 = number_or(s, "event_time_s", 0.0);
  const auto& rows = run.log.rows;
  const double end = rows.empty() ? 0.0 : rows.back().t;
  if (!(end > t0) || !std::isfinite(step)) return;
  const double r = run.config.robot.wheel_radius_m;
  StepTarget target{};
  double amplitude = step, scale = 1.0;
  bool use_theta = false;
  double TelemetryRow::*ref_column = &TelemetryRow::ref_phi;
  const char* ref_name = "ref_phi";
  if (signal == "true_theta" || signal == "theta") {
    target = StepTarget::theta;
    use_theta = true;
    ref_column = &TelemetryRow::ref_theta;
    ref_name = "ref_theta";
  } else if (signal == "true_x" || signal == "x") {
    target = StepTarget::phi;  // x = r phi: a step of `step` metres is step / r radians
    amplitude = step / r;
    scale = r;
  } else if (signal == "true_phi" || signal == "phi") {
    target = StepTarget::phi;
  } else {
    return;
  }
  LinearResponseOptions options;
  options.position_loop = s.value("scenario", std::string()) != "step-theta";
  options.rate_filters = true;  // the LQR sees the estimator's low-passed rates
  const nlohmann::json info = s.value("stepinfo", nlohmann::json::object());
  const double y0 = number_or(info, "initial_value", 0.0);
  const ControllerKind kind = *parsed;

  // The run's reference from the event on, one sample per row (rows are
  // ticks): the model's length comes from the rows, never from the times, so
  // an absurd time cannot make it large. Without the reference column, the raw
  // step at every row from the event on.
  std::size_t k0 = 0;
  while (k0 < rows.size() && rows[k0].t < t0 - 1e-9) ++k0;
  if (k0 == rows.size()) return;
  const bool has_reference = run.log.has_column(ref_name);
  std::vector<double> reference, times;
  const double before = rows[k0 > 0 ? k0 - 1 : k0].*ref_column;
  for (std::size_t k = k0; k < rows.size() && has_reference; ++k) {
    const double v = rows[k].*ref_column - before;
    if (!std::isfinite(v)) {
      const std::size_t bad = std::isfinite(before) ? k : (k0 > 0 ? k0 - 1 : k0);
      if (checked.source)
        throw UsageError(report_row_place(*checked.source, checked.mcap, bad) + ", column " + ref_name + ": " +
                         (std::isnan(rows[bad].*ref_column) ? std::string("empty (NaN)") : "not finite") +
                         ", but the linear model's prediction needs the run's reference from the event (t = " +
                         measurement_number_text(t0) + " s) on");
      reference.clear();  // sim's own outputs: the raw step instead
      break;
    }
    reference.push_back(v);
  }
  for (std::size_t k = k0; k < rows.size(); ++k) times.push_back(rows[k].t);
  ReportPrediction p;
  p.column = signal;
  std::vector<LinearStepSample> samples;
  if (!reference.empty()) {
    samples = linear_response(run.config, kind, target, reference, options);
    const std::string ref_words = std::string_view(ref_name) == "ref_phi" ? "wheel-angle reference" : std::string_view(ref_name) == "ref_theta" ? "body-angle reference" : std::string(ref_name);
    p.label = "linear model (" + controller + ", the run's " + ref_words + (kind == ControllerKind::lqr ? ", filtered rates)" : ")");
  } else {
    samples = linear_response(run.config, kind, target, std::vector<double>(times.size(), amplitude), options);
    p.label = "linear model (" + controller + ", raw step)";
  }
  for (std::size_t k = 0; k < samples.size(); ++k) {
    p.t_s.push_back(times[k]);
    p.value.push_back(y0 + scale * (use_theta ? samples[k].theta_rad : samples[k].phi_rad));
  }
  run.predictions.push_back(std::move(p));
}

}  // namespace

std::string run_source(const std::string& path) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(path)) return path;
  if (fs::exists(fs::path(path) / "telemetry.csv")) return (fs::path(path) / "telemetry.csv").string();
  if (fs::exists(fs::path(path) / "telemetry.mcap")) return (fs::path(path) / "telemetry.mcap").string();
  return (fs::path(path) / "telemetry.csv").string();
}

namespace {

ReportRun load_run(const std::string& path, const Config& fallback_config, const std::string& fallback_source, bool checked,
                   std::optional<TelemetryLog> written = std::nullopt) {
  const std::string source = run_source(path);
  const bool mcap = is_mcap_file(source);
  ReportRun run;
  try {
    if (written)
      run = load_report_run(path, std::move(*written), fallback_config, fallback_source);
    else
      run = mcap ? load_report_run_mcap(source, fallback_config, fallback_source) : load_report_run(path, fallback_config, fallback_source);
    if (checked)
      check_report_run(run, source, mcap,
                       mcap ? source + " (its summary.json attachment)" : (std::filesystem::path(path) / "summary.json").string());
  } catch (const McapError& e) {
    throw UsageError(e.what());
  } catch (const ReportInputError& e) {
    throw UsageError(e.what());
  } catch (const ConfigError&) {
    throw;
  } catch (const std::runtime_error& e) {  // a file the report is made from that is not what it should be
    if (!checked) throw;
    throw UsageError(e.what());
  }
  CheckedSource where;
  if (checked) where = {source, mcap};
  if (run.thinned_every > 1) {  // the model runs tick by tick, and the rows shown are not ticks
    run.summary["report_note"] = "no linear model prediction: the log is thinned for the page (" + std::to_string(run.file_rows) + " rows)";
    return run;
  }
  try {
    add_linear_prediction(run, where);
  } catch (const UsageError&) {
    throw;
  } catch (const std::exception& e) {  // no prediction (e.g. a design that fails): the report says so
    run.summary["report_note"] = std::string("no linear model prediction: ") + e.what();
  }
  return run;
}

}  // namespace

ReportRun load_run_for_report(const std::string& path, const Config& fallback_config, const std::string& fallback_source) {
  return load_run(path, fallback_config, fallback_source, false);
}

ReportRun load_checked_run_for_report(const std::string& path, const Config& fallback_config, const std::string& fallback_source) {
  return load_run(path, fallback_config, fallback_source, true);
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

namespace {
std::string text_if_exists(const std::filesystem::path& p) {
  if (!std::filesystem::exists(p)) return {};
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  if (!in) throw std::runtime_error("cannot read " + p.string());
  return ss.str();
}
}  // namespace

nlohmann::json write_run_mcap(const std::string& dir, const ReportRun& shown, const std::string& compression) {
  const std::filesystem::path d(dir);
  // The MCAP file holds every row: a log thinned for the page is read again, whole.
  ReportRun whole;
  if (shown.thinned_every > 1) {
    whole = shown;
    whole.log = read_telemetry_csv((d / "telemetry.csv").string());
  }
  const ReportRun& run = shown.thinned_every > 1 ? whole : shown;
  const std::string path = (d / "telemetry.mcap").string();
  const McapExportOptions options = run_mcap_options(run, text_if_exists(d / "config.yaml"), text_if_exists(d / "summary.json"),
                                                     command_line(), parse_mcap_compression(compression));
  const McapExportResult r = write_telemetry_mcap(run.log, path, options);
  nlohmann::json topics = nlohmann::json::object();
  for (const auto& [topic, n] : r.topic_messages) topics[topic] = n;
  nlohmann::json attachments = nlohmann::json::array();
  for (const auto& a : options.attachments) attachments.push_back(a.name);
  return {{"path", path},
          {"compression", compression},
          {"bytes", std::filesystem::file_size(path)},
          {"topics", topics},
          {"attachments", attachments}};
}

void write_run_outputs(const std::string& out_dir, bool mcap, nlohmann::json& summary, const std::string& mcap_compression,
                       std::optional<TelemetryLog> written) {
  const std::filesystem::path dir(out_dir);
  const std::string report = (dir / "report.html").string();
  summary["outputs"]["report_html"] = report;
  if (mcap) summary["outputs"]["telemetry_mcap"] = (dir / "telemetry.mcap").string();
  // summary.json first, so that the report shows it as `balancebot report` will.
  const std::string path = (dir / "summary.json").string();
  summary["outputs"]["summary_json"] = path;
  write_file_atomically(path, summary.dump(2) + "\n");
  const ReportRun run = load_run(out_dir, Config{}, "built-in seed robot", false, std::move(written));
  write_report_html(report, std::span(&run, 1), report_title(run));
  if (mcap) write_run_mcap(out_dir, run, mcap_compression);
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
