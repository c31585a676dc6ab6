/// `balancebot design`: the linear model and the controllers the robot will run.
#include "command.hpp"

#include "balancebot/control/design.hpp"

#include <nlohmann/json.hpp>

#include <iomanip>
#include <iostream>
#include <memory>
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

nlohmann::json design_json(const DesignResult& d) {
  return {{"dt", d.dt_s},
          {"A", matrix_json(d.continuous.A)},
          {"B", matrix_json(d.continuous.B)},
          {"Ad", matrix_json(d.discrete.Ad)},
          {"Bd", matrix_json(d.discrete.Bd)},
          {"open_loop_poles", complex_list_json(d.open_loop_poles)},
          {"G1", tf_json(d.g1)},
          {"G2", tf_json(d.g2)}};
}

void print_design(std::ostream& os, const DesignResult& d) {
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
}

void setup_design(CLI::App& root) {
  auto opts = std::make_shared<CommonOptions>();
  CLI::App* sub = root.add_subcommand("design", "Linear model, transfer functions and controller gains for a robot configuration");
  add_common_options(sub, *opts);
  sub->callback([opts] {
    const Config cfg = opts->load();
    const DesignResult d = design(cfg);
    if (opts->json) {
      std::cout << design_json(d).dump(2) << "\n";
    } else {
      print_design(std::cout, d);
    }
  });
}

}  // namespace
BB_REGISTER_COMMAND("design", setup_design);
}  // namespace bb::app
