/// DIR/sweep.html (sweep.hpp, render_sweep_html): the report's template
/// machinery (web/report/, compiled into the program) with its own page and script.
#include "balancebot/sweep/sweep.hpp"

#include "balancebot/io/embedded_files.hpp"

#include <charconv>
#include <cmath>

namespace bb {

std::string render_sweep_html(const nlohmann::json& meta, const SweepTable& table) {
  nlohmann::json doc;
  doc["generator"] = std::string("balancebot ") + BB_VERSION;
  doc["meta"] = meta;
  doc["summary"] = sweep_summary(meta, table, 20);
  // The numeric columns (parameters and metrics) for the histograms.
  nlohmann::json cols = nlohmann::json::object();
  for (std::size_t c = 0; c < table.header.size(); ++c) {
    const std::string& name = table.header[c];
    if (name == "error" || name == "failed_targets" || name == "command" || name == "index" || name == "seed") continue;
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
  return embedded_page("sweep_template.html",
                       {{"/*@BB_UPLOT_CSS@*/", "node_modules/uplot/dist/uPlot.min.css"},
                        {"/*@BB_REPORT_CSS@*/", "report.css"},
                        {"/*@BB_UPLOT_JS@*/", "node_modules/uplot/dist/uPlot.iife.min.js"},
                        {"/*@BB_SWEEP_JS@*/", "sweep.js"}},
                       doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

}  // namespace bb
