#include "balancebot/report/report.hpp"
#include "balancebot/core/atomic_file.hpp"

#include "balancebot/analysis/run_targets.hpp"
#include "balancebot/control/safety.hpp"
#include "balancebot/report/design_page.hpp"
#include "balancebot/report/report_input.hpp"
#include "balancebot/io/embedded_files.hpp"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

namespace bb {

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void flatten_yaml(const YAML::Node& n, const std::string& prefix, nlohmann::json& out) {
  if (n.IsMap()) {
    for (const auto& kv : n) flatten_yaml(kv.second, prefix.empty() ? kv.first.as<std::string>() : prefix + "." + kv.first.as<std::string>(), out);
  } else if (n.IsSequence()) {
    std::string s = "[";
    for (std::size_t i = 0; i < n.size(); ++i) {
      if (i) s += ", ";
      s += n[i].IsScalar() ? n[i].as<std::string>() : YAML::Dump(n[i]);
    }
    out.push_back({prefix, s + "]"});
  } else if (n.IsScalar()) {
    out.push_back({prefix, n.as<std::string>()});
  }
}

template <class T>
std::string encode_column(const std::vector<TelemetryRow>& rows, double TelemetryRow::*m) {
  std::string bytes(rows.size() * sizeof(T), '\0');
  char* p = bytes.data();
  for (const auto& r : rows) {
    const T v = static_cast<T>(r.*m);
    std::memcpy(p, &v, sizeof(T));  // little-endian on every target we build for
    p += sizeof(T);
  }
  return base64_encode(bytes);
}

/// A long log's rows thinned for the page (kReportMaxRows): each bucket of
/// `every` rows becomes its least and its greatest value of every column (NaN
/// where the bucket has none), at the bucket's first and last time.
class RowThinner {
 public:
  explicit RowThinner(std::size_t every) : every_(every) {}
  void add(const TelemetryRow& r) {
    if (n_ == 0) {
      lo_ = hi_ = r;
    } else {
      for (const auto& c : kTelemetryColumns) {
        if (c.member == &TelemetryRow::t) continue;
        lo_.*(c.member) = std::fmin(lo_.*(c.member), r.*(c.member));
        hi_.*(c.member) = std::fmax(hi_.*(c.member), r.*(c.member));
      }
      hi_.t = r.t;
    }
    if (++n_ == every_) flush();
  }
  std::vector<TelemetryRow> finish() {
    if (n_ > 0) flush();
    return std::move(rows_);
  }

 private:
  void flush() {
    rows_.push_back(lo_);
    if (n_ > 1) rows_.push_back(hi_);
    n_ = 0;
  }
  std::size_t every_, n_ = 0;
  TelemetryRow lo_, hi_;
  std::vector<TelemetryRow> rows_;
};

}  // namespace

std::string base64_encode(std::string_view in) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.resize((in.size() + 2) / 3 * 4);
  std::size_t o = 0, i = 0;
  const auto* b = reinterpret_cast<const unsigned char*>(in.data());
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (unsigned{b[i]} << 16) | (unsigned{b[i + 1]} << 8) | b[i + 2];
    out[o++] = kAlphabet[(v >> 18) & 63];
    out[o++] = kAlphabet[(v >> 12) & 63];
    out[o++] = kAlphabet[(v >> 6) & 63];
    out[o++] = kAlphabet[v & 63];
  }
  if (i < in.size()) {
    const unsigned v = (unsigned{b[i]} << 16) | (i + 1 < in.size() ? unsigned{b[i + 1]} << 8 : 0u);
    out[o++] = kAlphabet[(v >> 18) & 63];
    out[o++] = kAlphabet[(v >> 12) & 63];
    out[o++] = i + 1 < in.size() ? kAlphabet[(v >> 6) & 63] : '=';
    out[o++] = '=';
  }
  return out;
}

namespace {

/// The run's DIR/summary.json and DIR/config.yaml (or the fallback) into `run`.
void load_run_files(ReportRun& run, const std::string& dir, const Config& fallback_config, const std::string& fallback_source) {
  namespace fs = std::filesystem;
  const fs::path d(dir);
  const fs::path summary = d / "summary.json";
  if (fs::exists(summary)) {
    try {
      run.summary = nlohmann::json::parse(read_text(summary.string()));
    } catch (const nlohmann::json::parse_error& e) {
      throw std::runtime_error(summary.string() + ": not valid JSON: " + e.what());
    }
  }
  const fs::path cfg = d / "config.yaml";
  if (fs::exists(cfg)) {
    run.config = load_config(cfg.string());
    run.config_source = cfg.string();
  } else {
    run.config = fallback_config;
    run.config_source = fallback_source + " (no config.yaml in " + dir + ")";
  }
}

std::string run_label(const std::string& dir) {
  namespace fs = std::filesystem;
  std::string label = fs::path(dir).lexically_normal().filename().string();
  if (label.empty() || label == ".") label = fs::absolute(fs::path(dir)).lexically_normal().parent_path().filename().string();
  return label;
}

}  // namespace

ReportRun load_report_run(const std::string& dir, const Config& fallback_config, const std::string& fallback_source, std::size_t max_rows) {
  namespace fs = std::filesystem;
  ReportRun run;
  run.label = run_label(dir);
  const fs::path csv = fs::path(dir) / "telemetry.csv";
  if (!fs::exists(csv)) throw std::runtime_error(csv.string() + ": no such file (is " + dir + " a run directory?)");
  // The size of the work first: a log too long for the page is thinned as it is read.
  const std::size_t lines = count_lines(csv.string());
  const std::size_t file_rows = lines > 0 ? lines - 1 : 0;
  if (max_rows >= 2 && file_rows > max_rows) {
    run.thinned_every = (2 * file_rows + max_rows - 1) / max_rows;
    RowThinner thin(run.thinned_every);
    ReportTimeCheck times(csv.string(), false);
    run.log = read_telemetry_csv(
        csv.string(),
        [&](const TelemetryRow& r) {
          times.add(r.t);
          thin.add(r);
        },
        &run.file_rows);
    run.log.rows = thin.finish();
  } else {
    run.log = read_telemetry_csv(csv.string());
    run.file_rows = run.log.rows.size();
  }
  load_run_files(run, dir, fallback_config, fallback_source);
  return run;
}

ReportRun load_report_run(const std::string& dir, TelemetryLog written, const Config& fallback_config, const std::string& fallback_source) {
  ReportRun run;
  run.label = run_label(dir);
  run.log = std::move(written);
  run.file_rows = run.log.rows.size();
  load_run_files(run, dir, fallback_config, fallback_source);
  return run;
}

namespace {

/// The page's large base64 strings (the telemetry columns, ~10 MB for a
/// 300 s run) kept out of nlohmann's dump, which escapes a string character
/// by character: the document holds a short marker for each, and the dumped
/// text gets the string in its place. Base64 needs no escaping, so the text
/// is the one the dump of the strings themselves gives. A marker the dump
/// shows other than once (a user's text that spells one) makes splice()
/// refuse, and the page is rendered with the strings in the document.
class BlobSplicer {
 public:
  explicit BlobSplicer(bool enabled) : enabled_(enabled) {}
  nlohmann::json hold(std::string blob) {
    if (!enabled_) return blob;
    blobs_.push_back(std::move(blob));
    return std::string(kMarker) + std::to_string(blobs_.size() - 1);
  }
  /// `dumped` with each marker replaced by its string; nullopt if the markers do not match.
  std::optional<std::string> splice(const std::string& dumped) const {
    if (!enabled_) return dumped;
    static constexpr std::string_view kDumped = "\\u0001bb-blob ";  // the marker as the dump writes it
    std::size_t total = dumped.size();
    for (const auto& b : blobs_) total += b.size();
    std::string out;
    out.reserve(total);
    std::vector<bool> seen(blobs_.size(), false);
    std::size_t at = 0, found = 0;
    for (std::size_t k; (k = dumped.find(kDumped, at)) != std::string::npos;) {
      const std::size_t digits = k + kDumped.size();
      std::size_t end = digits, index = 0;
      while (end < dumped.size() && dumped[end] >= '0' && dumped[end] <= '9') index = 10 * index + static_cast<std::size_t>(dumped[end++] - '0');
      if (end == digits || end >= dumped.size() || dumped[end] != '"' || index >= blobs_.size() || seen[index]) return std::nullopt;
      seen[index] = true;
      ++found;
      out.append(dumped, at, k - at);
      out += blobs_[index];
      at = end;
    }
    if (found != blobs_.size()) return std::nullopt;
    out.append(dumped, at, std::string::npos);
    return out;
  }

 private:
  static constexpr const char* kMarker = "\001bb-blob ";
  bool enabled_;
  std::vector<std::string> blobs_;
};

std::string render_page(std::span<const ReportRun> runs, const std::string& title, bool splice) {
  BlobSplicer blobs(splice);
  nlohmann::json doc;
  doc["title"] = title;
  doc["generator"] = std::string("balancebot ") + BB_VERSION;
  nlohmann::json units = nlohmann::json::object(), docs = nlohmann::json::object();
  for (const auto& c : kTelemetryColumns) {
    units[std::string(c.name)] = c.unit;
    docs[std::string(c.name)] = c.doc;
  }
  doc["units"] = units;
  doc["docs"] = docs;
  // The names of the telemetry's mode and reason codes (control/safety.hpp), for the event list.
  nlohmann::json modes = nlohmann::json::array(), reasons = nlohmann::json::array();
  for (int m = 0; m <= static_cast<int>(SafetyMode::fault_hold); ++m) modes.push_back(to_string(static_cast<SafetyMode>(m)));
  for (int r = 0; r < kSafetyReasonCount; ++r) reasons.push_back(to_string(static_cast<SafetyReason>(r)));
  doc["safety_modes"] = modes;
  doc["safety_reasons"] = reasons;
  doc["runs"] = nlohmann::json::array();
  std::unordered_map<std::string, double TelemetryRow::*> member;
  for (const auto& c : kTelemetryColumns) member.emplace(std::string(c.name), c.member);
  for (const auto& run : runs) {
    nlohmann::json r;
    r["label"] = run.label;
    r["summary"] = run.summary.is_object() ? run.summary : nlohmann::json::object();
    // The headline's PASS/FAIL lines: the run's verdict, the one a sweep counts successes by.
    r["verdict"] = run_verdict_json(run_verdict(r["summary"], run.label));
    r["config_source"] = run.config_source;
    nlohmann::json flat = nlohmann::json::array();
    flatten_yaml(YAML::Load(dump_config_yaml(run.config)), "", flat);
    r["config_flat"] = flat;
    r["geometry"] = {{"wheel_radius_m", run.config.robot.wheel_radius_m},
                     {"com_height_m", run.config.robot.com_height_m},
                     {"baseline_m", run.config.robot.baseline_m}};
    r["problem"] = run.log.stopped_early ? run.log.problem : "";
    if (run.thinned_every > 1)
      r["note"] = std::to_string(run.file_rows) + " rows of telemetry shown as " + std::to_string(run.log.rows.size()) +
                  ": the least and the greatest value of each column over every " + std::to_string(run.thinned_every) +
                  " rows (the telemetry file has them all)";
    r["t"] = blobs.hold(encode_column<double>(run.log.rows, &TelemetryRow::t));
    nlohmann::json data = nlohmann::json::object();
    for (const auto& name : run.log.columns) {
      auto it = member.find(name);
      if (it == member.end() || name == "t" || data.contains(name)) continue;
      bool any = false;
      for (const auto& row : run.log.rows)
        if (std::isfinite(row.*(it->second))) {
          any = true;
          break;
        }
      if (any) data[name] = blobs.hold(encode_column<float>(run.log.rows, it->second));
    }
    r["data"] = data;
    nlohmann::json preds = nlohmann::json::array();
    for (const auto& p : run.predictions) preds.push_back({{"label", p.label}, {"column", p.column}, {"t", p.t_s}, {"y", p.value}});
    r["predictions"] = preds;
    // The design section: the plots of the controllers this configuration designs.
    try {
      r["design"] = design_plots_json(design_plots(run.config, design(run.config)));
    } catch (const std::exception& e) {
      r["design_error"] = e.what();
    }
    doc["runs"].push_back(std::move(r));
  }
  const std::string dumped = doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::optional<std::string> text = blobs.splice(dumped);
  if (!text) return render_page(runs, title, false);  // a marker in the user's text: the strings go through the dump
  return embedded_page("template.html",
                       {{"/*@BB_UPLOT_CSS@*/", "node_modules/uplot/dist/uPlot.min.css"},
                        {"/*@BB_REPORT_CSS@*/", "report.css"},
                        {"/*@BB_UPLOT_JS@*/", "node_modules/uplot/dist/uPlot.iife.min.js"},
                        {"/*@BB_EXPORT_JS@*/", "plot_export.js"},
                        {"/*@BB_DESIGN_JS@*/", "design.js"},
                        {"/*@BB_REPORT_JS@*/", "report.js"}},
                       *text);
}

}  // namespace

std::string render_report_html(std::span<const ReportRun> runs, const std::string& title) {
  return render_page(runs, title, true);
}

void write_report_html(const std::string& path, std::span<const ReportRun> runs, const std::string& title) {
  write_file_atomically(path, render_report_html(runs, title));
}

}  // namespace bb
