/// DIR/sweep.html (sweep.hpp, render_sweep_html): the report's template
/// machinery (web/report/, compiled into the program) with its own page and script.
#include "balancebot/sweep/sweep.hpp"

#include "balancebot/io/embedded_files.hpp"

#include <charconv>
#include <cmath>

namespace bb {

namespace {

void replace_once(std::string& s, std::string_view placeholder, std::string_view with) {
  const auto at = s.find(placeholder);
  if (at == std::string::npos) throw std::logic_error("sweep page template lacks " + std::string(placeholder));
  s.replace(at, placeholder.size(), with);
}

std::string_view asset(std::string_view name) {
  const auto a = embedded_file(name);
  if (a.empty()) throw std::logic_error("sweep page asset missing from the build: " + std::string(name));
  return a;
}

}  // namespace

std::string render_sweep_html(const nlohmann::json& meta, const SweepTable& table) {
  nlohmann::json doc;
  doc["generator"] = std::string("balancebot ") + BB_VERSION;
  doc["meta"] = meta;
  doc["summary"] = sweep_summary(meta, table, 20);
  // The numeric columns (parameters and metrics) for the histograms.
  nlohmann::json cols = nlohmann::json::object();
  for (std::size_t c = 0; c < table.header.size(); ++c) {
    const std::string& name = table.header[c];
    if (name == "error" || name == "command" || name == "index" || name == "seed") continue;
    nlohmann::json v = nlohmann::json::array();
    for (const auto& r : table.rows) {
      double x = 0.0;
      const std::string& s = r[c];
      const auto res = std::from_chars(s.data(), s.data() + s.size(), x);
      v.push_back(res.ec == std::errc{} && res.ptr == s.data() + s.size() && std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr));
    }
    cols[name] = v;
  }
  doc["columns"] = cols;
  std::string json = doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  for (std::size_t at = 0; (at = json.find("</", at)) != std::string::npos; at += 3) json.replace(at, 2, "<\\/");
  std::string html(asset("sweep_template.html"));
  replace_once(html, "/*@BB_UPLOT_CSS@*/", asset("node_modules/uplot/dist/uPlot.min.css"));
  replace_once(html, "/*@BB_REPORT_CSS@*/", asset("report.css"));
  replace_once(html, "/*@BB_UPLOT_JS@*/", asset("node_modules/uplot/dist/uPlot.iife.min.js"));
  replace_once(html, "/*@BB_SWEEP_JS@*/", asset("sweep.js"));
  replace_once(html, "/*@BB_DATA@*/", json);
  return html;
}

}  // namespace bb
