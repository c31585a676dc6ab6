/// `balancebot design`: the linear model and the controllers the robot will run.
#include "command.hpp"

#include "balancebot/control/design.hpp"
#include "balancebot/control/design_plots.hpp"
#include "balancebot/core/text.hpp"
#include "balancebot/report/design_page.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

namespace bb::app {
namespace {

nlohmann::json matrix_json(const Eigen::MatrixXd& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

nlohmann::json complex_list_json(const std::vector<std::complex<double>>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& z : v) a.push_back({z.real(), z.imag()});
  return a;
}

nlohmann::json tf_json(const TransferFunction& tf) { return {{"num", tf.num}, {"den", tf.den}}; }

std::string poly_text(const Polynomial& p) {
  std::ostringstream os;
  os << std::setprecision(5);
  const std::size_t n = p.size();
  bool first = true;
  for (std::size_t i = 0; i < n; ++i) {
    const double c = p[i];
    const std::size_t power = n - 1 - i;
    if (c == 0.0 && !(first && i + 1 == n)) continue;
    os << (first ? (c < 0 ? "-" : "") : (c < 0 ? " - " : " + "));
    const double a = std::abs(c);
    if (a != 1.0 || power == 0) os << a;
    if (power >= 1) os << (a != 1.0 ? " " : "") << "s";
    if (power >= 2) os << "^" << power;
    first = false;
  }
  return first ? "0" : os.str();
}

void print_matrix(std::ostream& os, const char* name, const Eigen::MatrixXd& m) {
  os << name << " =\n";
  const Eigen::IOFormat fmt(6, 0, "  ", "\n", "  [", "]");
  os << m.format(fmt) << "\n";
}

nlohmann::json dtf_json(const DiscreteTf& h) { return {{"num", h.num}, {"den", h.den}, {"dt", h.dt_s}}; }

nlohmann::json gains_json(const PidGains& g) { return {{"kp", g.kp}, {"ki", g.ki}, {"kd", g.kd}, {"tf_s", g.tf_s}}; }


nlohmann::json lqr_json(const LqrDesign& l) {
  return {{"K", {l.K(0), l.K(1), l.K(2), l.K(3)}},
          {"Nbar", l.nbar},
          {"closed_loop_poles", complex_list_json(l.closed_loop_poles)},
          {"riccati_iterations", l.iterations},
          {"riccati_relative_residual", l.relative_residual}};
}

nlohmann::json pid_json(const PidDesign& p) {
  return {{"gains", {{"theta", gains_json(p.gains.theta)}, {"phi", gains_json(p.gains.phi)}, {"heading", gains_json(p.gains.heading)},
                     {"theta_trim_rad", p.gains.theta_trim_rad}}},
          {"D1", dtf_json(p.d1)},
          {"D2", dtf_json(p.d2)},
          {"D3", dtf_json(p.d3)},
          {"closed_loop_poles", complex_list_json(p.closed_loop_poles)},
          {"stable", p.stable},
          {"poles_resolvable", p.resolvable},
          {"inner_loop_margins", loop_margins_json(p.inner)}};
}

std::string zpoly_text(const Polynomial& p) {
  std::string s = poly_text(p);
  for (auto& ch : s)
    if (ch == 's') ch = 'z';
  return s;
}

std::string opt_text(const std::optional<double>& v, const char* unit) {
  if (!v) return "none";
  std::ostringstream os;
  os << std::setprecision(4) << *v << unit;
  return os.str();
}

nlohmann::json damp_json(const std::vector<DampRow>& rows) {
  nlohmann::json a = nlohmann::json::array();
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  for (const DampRow& r : rows)
    a.push_back({{"pole", {r.pole.real(), r.pole.imag()}},
                 {"magnitude", r.magnitude},
                 {"damping", num(r.damping)},
                 {"natural_frequency_radps", num(r.natural_frequency_radps)},
                 {"time_constant_s", num(r.time_constant_s)}});
  return a;
}

nlohmann::json design_json(const DesignResult& d, const DesignPlots& plots) {
  nlohmann::json j = {{"dt", d.dt_s},
          {"A", matrix_json(d.continuous.A)},
          {"B", matrix_json(d.continuous.B)},
          {"Ad", matrix_json(d.discrete.Ad)},
          {"Bd", matrix_json(d.discrete.Bd)},
          {"open_loop_poles", complex_list_json(d.open_loop_poles)},
          {"G1", tf_json(d.g1)},
          {"G2", tf_json(d.g2)},
          {"lqr", lqr_json(d.lqr)},
          {"pid", pid_json(d.pid)},
          {"damp", {{"lqr", damp_json(damp(d.lqr.closed_loop_poles, d.dt_s))}, {"pid", damp_json(damp(d.pid.closed_loop_poles, d.dt_s))}}}};
  // The margins of the other two loops the design plots show (design_plots.hpp).
  for (const DesignLoop& l : plots.loops) {
    if (l.key == "pid_outer") j["pid"]["outer_loop_margins"] = loop_margins_json(l.margins);
    if (l.key == "lqr") j["lqr"]["loop_margins"] = loop_margins_json(l.margins);
  }
  return j;
}

void print_poles(std::ostream& os, const std::vector<std::complex<double>>& v) {
  for (const auto& p : v) os << "  " << p.real() << (p.imag() >= 0 ? "+" : "") << p.imag() << "j";
  os << "\n";
}

/// MATLAB's damp(sys) table of the discrete closed-loop poles.
void print_damp(std::ostream& os, const char* title, const std::vector<DampRow>& rows) {
  os << title << "\n";
  char line[160];
  std::snprintf(line, sizeof line, "  %-24s %10s %10s %14s %14s\n", "Pole", "Magnitude", "Damping", "Frequency", "Time Constant");
  os << line;
  std::snprintf(line, sizeof line, "  %-24s %10s %10s %14s %14s\n", "", "", "", "(rad/s)", "(s)");
  os << line;
  for (const DampRow& r : rows) {
    char pole[64];
    std::snprintf(pole, sizeof pole, "%.3e %c %.3ei", r.pole.real(), r.pole.imag() < 0 ? '-' : '+', std::abs(r.pole.imag()));
    std::snprintf(line, sizeof line, "  %-24s %10.3e %10.3e %14.3e %14.3e\n", pole, r.magnitude, r.damping, r.natural_frequency_radps,
                  r.time_constant_s);
    os << line;
  }
}

void print_margins(std::ostream& os, const char* name, const LoopMargins& m) {
  os << name << ": gain margin " << opt_text(m.gain_margin_db, " dB") << " (x" << opt_text(m.gain_margin_abs, "")
     << ") at " << opt_text(m.phase_crossover_radps, " rad/s") << ", phase margin " << opt_text(m.phase_margin_deg, " deg") << " at "
     << opt_text(m.gain_crossover_radps, " rad/s") << "\n";
}

void print_design(std::ostream& os, const DesignResult& d, const DesignPlots& plots) {
  os << "Linear model about upright, state [theta, theta_dot, phi, phi_dot], input duty u\n";
  print_matrix(os, "A", d.continuous.A);
  print_matrix(os, "B", d.continuous.B);
  os << "Zero-order hold at dt = " << d.dt_s << " s\n";
  print_matrix(os, "Ad", d.discrete.Ad);
  print_matrix(os, "Bd", d.discrete.Bd);
  os << "Open-loop poles (continuous):";
  for (const auto& p : d.open_loop_poles) os << "  " << p.real() << (p.imag() >= 0 ? "+" : "") << p.imag() << "j";
  os << "\nG1(s) = theta/u   = (" << poly_text(d.g1.num) << ") / (" << poly_text(d.g1.den) << ")\n";
  os << "G2(s) = phi/theta = (" << poly_text(d.g2.num) << ") / (" << poly_text(d.g2.den) << ")\n";
  os << "\nLQR (u = -K x + Nbar phi_ref; Q, R from control.lqr)\n";
  os << "K    = [" << d.lqr.K(0) << ", " << d.lqr.K(1) << ", " << d.lqr.K(2) << ", " << d.lqr.K(3) << "]\n";
  os << "Nbar = " << d.lqr.nbar << "\n";
  os << "Closed-loop poles (discrete, |z| < 1):";
  print_poles(os, d.lqr.closed_loop_poles);
  os << "Riccati: " << d.lqr.iterations << " doubling steps, relative residual " << d.lqr.relative_residual << "\n";
  for (const DesignLoop& l : plots.loops)
    if (l.key == "lqr") print_margins(os, "Loop L(z) = K (zI - Ad)^-1 Bd", l.margins);
  os << "\nPID cascade (u = D1 (theta - theta_ref), theta_ref = D2 (phi_ref - phi); pid(Kp,Ki,Kd,Tf,Ts) forward Euler)\n";
  const std::pair<const char*, const DiscreteTf*> tfs[] = {{"D1(z) theta  ", &d.pid.d1}, {"D2(z) phi    ", &d.pid.d2}, {"D3(z) heading", &d.pid.d3}};
  for (const auto& [name, h] : tfs) os << name << " = (" << zpoly_text(h->num) << ") / (" << zpoly_text(h->den) << ")\n";
  os << "Closed-loop poles (discrete, plant + D1 + D2):";
  print_poles(os, d.pid.closed_loop_poles);
  double radius = 0.0;
  for (const auto& z : d.pid.closed_loop_poles) radius = std::max(radius, std::abs(z));
  if (!d.pid.resolvable)
    os << "Verdict: UNSTABLE (the closed loop's matrix reaches " << num_text(d.pid.closed_loop_size)
       << ": its poles cannot be resolved in double precision; no gain that large is a design)\n";
  else
    os << "Verdict: " << (d.pid.stable ? "stable" : "UNSTABLE") << " (largest |z| = " << std::setprecision(6) << radius << ")\n";
  print_margins(os, "Inner loop L(z) = -D1(z) G1d(z)", d.pid.inner);
  for (const DesignLoop& l : plots.loops) {
    if (l.key == "pid_outer") print_margins(os, "Outer loop L(z) = D2(z) P(z), inner loop closed", l.margins);
  }
  os << "\n";
  print_damp(os, "damp (LQR closed loop, discrete poles at dt):", damp(d.lqr.closed_loop_poles, d.dt_s));
  print_damp(os, "damp (PID cascade closed loop, discrete poles at dt):", damp(d.pid.closed_loop_poles, d.dt_s));
}

void setup_design(CLI::App& root) {
  auto opts = std::make_shared<CommonOptions>();
  auto html = std::make_shared<std::string>();
  CLI::App* sub = root.add_subcommand("design", "Linear model, transfer functions and controller gains for a robot configuration");
  add_common_options(sub, *opts);
  sub->add_option("--html", *html, "Also write the design plots (Bode with margins, pole-zero map, root locus, step responses) to this HTML file");
  sub->footer(
      "\nExamples:\n"
      "  balancebot design                                               # model, transfer functions, PID and LQR of the seed robot\n"
      "  balancebot design --set 'control.lqr.q=[100,10,1000,1]' --json  # another LQR weight, as JSON\n"
      "  balancebot design --html design.html                            # and the design plots as a page\n");
  sub->callback([opts, html] {
    const Config cfg = opts->load();
    const DesignResult d = design(cfg);
    const DesignPlots plots = design_plots(cfg, d);
    if (!html->empty()) {
      const std::string title = "balancebot design" + (opts->config_path.empty() ? std::string(" (built-in seed robot)") : " of " + opts->config_path);
      write_design_html(*html, plots, title);
    }
    if (opts->json) {
      std::cout << design_json(d, plots).dump(2) << "\n";
    } else {
      print_design(std::cout, d, plots);
      if (!html->empty()) std::cout << "\nDesign plots: " << *html << "\n";
    }
  });
}

}  // namespace
BB_REGISTER_COMMAND("design", setup_design);
}  // namespace bb::app
