#include "balancebot/report/design_page.hpp"
#include "balancebot/core/atomic_file.hpp"

#include "balancebot/io/embedded_files.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace bb {

namespace {

nlohmann::json opt(const std::optional<double>& v) { return v && std::isfinite(*v) ? nlohmann::json(*v) : nlohmann::json(nullptr); }

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json points(const std::vector<std::complex<double>>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& z : v) a.push_back({z.real(), z.imag()});
  return a;
}

nlohmann::json numbers(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(num(x));
  return a;
}

nlohmann::json step_json(const std::vector<LinearStepSample>& s) {
  nlohmann::json phi = nlohmann::json::array(), theta = nlohmann::json::array(), u = nlohmann::json::array();
  for (const auto& x : s) {
    phi.push_back(num(x.phi_rad));
    theta.push_back(num(x.theta_rad));
    u.push_back(num(x.u));
  }
  return {{"phi", phi}, {"theta", theta}, {"u", u}};
}

}  // namespace

nlohmann::json loop_margins_json(const LoopMargins& m) {
  return {{"gain_margin_abs", opt(m.gain_margin_abs)},
          {"gain_margin_db", opt(m.gain_margin_db)},
          {"phase_crossover_radps", opt(m.phase_crossover_radps)},
          {"phase_margin_deg", opt(m.phase_margin_deg)},
          {"gain_crossover_radps", opt(m.gain_crossover_radps)}};
}

nlohmann::json design_plots_json(const DesignPlots& p) {
  nlohmann::json j;
  j["dt"] = p.dt_s;
  j["omega"] = numbers(p.omega_radps);
  j["loops"] = nlohmann::json::array();
  for (const DesignLoop& l : p.loops)
    j["loops"].push_back({{"key", l.key},
                          {"label", l.label},
                          {"magnitude_db", numbers(l.bode.magnitude_db)},
                          {"phase_deg", numbers(l.bode.phase_deg)},
                          {"margins", loop_margins_json(l.margins)}});
  j["pole_zero"] = {{"plant_poles", points(p.plant_poles)},
                    {"inner_open_poles", points(p.inner_open_poles)},
                    {"inner_open_zeros", points(p.inner_open_zeros)},
                    {"inner_closed_poles", points(p.inner_closed_poles)},
                    {"pid_closed_poles", points(p.pid_closed_poles)},
                    {"lqr_closed_poles", points(p.lqr_closed_poles)}};
  nlohmann::json locus = nlohmann::json::array();
  for (const auto& ps : p.locus_poles) locus.push_back(points(ps));
  j["locus"] = {{"gains", p.locus_gains}, {"poles", locus}, {"design_index", p.locus_design_index}};
  nlohmann::json t = nlohmann::json::array();
  for (const auto& s : p.pid_step) t.push_back(s.t_s);
  j["step"] = {{"reference_rad", p.step_reference_rad}, {"t", t}, {"pid", step_json(p.pid_step)}, {"lqr", step_json(p.lqr_step)}};
  return j;
}

std::string render_design_html(const DesignPlots& p, const std::string& title) {
  nlohmann::json doc;
  doc["title"] = title;
  doc["generator"] = std::string("balancebot ") + BB_VERSION;
  doc["design"] = design_plots_json(p);
  return embedded_page("design_template.html",
                       {{"/*@BB_UPLOT_CSS@*/", "node_modules/uplot/dist/uPlot.min.css"},
                        {"/*@BB_REPORT_CSS@*/", "report.css"},
                        {"/*@BB_UPLOT_JS@*/", "node_modules/uplot/dist/uPlot.iife.min.js"},
                        {"/*@BB_EXPORT_JS@*/", "plot_export.js"},
                        {"/*@BB_DESIGN_JS@*/", "design.js"}},
                       doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
}

void write_design_html(const std::string& path, const DesignPlots& p, const std::string& title) {
  write_file_atomically(path, render_design_html(p, title));
}

}  // namespace bb
