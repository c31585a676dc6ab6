/// `balancebot motor-id`: one motor's K, b, tau_m, inertia, stall torque and
/// no-load speed from a bench log (analysis/motor_id.hpp), and the YAML block
/// for the robot configuration.
#include "command.hpp"

#include "balancebot/analysis/motor_id_output.hpp"
#include "balancebot/core/field_error.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string_view>
#include <utility>

namespace bb::app {

namespace {

struct MotorIdCli {
  CommonOptions common;
  MotorIdRequest request;
};

std::string est_text(const MeasuredValue& e, const char* unit) {
  if (!e.known()) return "not determined";
  std::string s = number_text(e.value) + " +- " + number_text(e.std_error, 2) + " " + unit;
  if (e.value != 0.0) s += "  (" + number_text(100.0 * e.relative_error(), 2) + " %)";
  return s;
}

void print_text(std::ostream& os, const MotorIdResult& r, const MotorIdRequest& o, const std::string& yaml) {
  os << "Motor identification (" << o.side << " motor) from " << o.input << "\n";
  os << "  R = " << number_text(r.resistance_ohm) << " ohm (given), " << number_text(r.counts_per_rev) << " counts per wheel revolution, settle time "
     << number_text(r.settle_time_s, 3) << " s\n\n";
  os << "Steady levels (" << r.levels << "):\n";
  os << "      duty   samples   speed rad/s          V applied          current A\n";
  for (const auto& s : r.segments) {
    if (!s.steady) continue;
    char buf[256];
    std::snprintf(buf, sizeof buf, "  %8.4f  %8zu   %9.4f +- %-7.2g %8.4f +- %-7.2g %10.6f +- %-7.2g\n", s.duty,
                  s.steady_samples, s.speed_radps.value, s.speed_radps.std_error, s.voltage_v.value,
                  s.voltage_v.std_error, s.current_a.value, s.current_a.std_error);
    os << buf;
  }
  os << "\nSteps (first-order fit of the wheel angle):\n";
  os << "    t_step s   duty before -> after   tau_m s             rms counts   used\n";
  for (const auto& s : r.steps) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "  %10.3f   %8.4f -> %-8.4f   %-9.5g +- %-7.2g %8.3f     %s\n", s.t_step_s,
                  s.duty_before, s.duty_after, s.tau_s.value, s.tau_s.std_error, s.rms_residual_counts,
                  s.used ? "yes" : ("no: " + s.note).c_str());
    os << buf;
  }
  os << "\nResults at the wheel shaft (one standard error):\n";
  os << "  K         = " << est_text(r.K, "N m/A (V s/rad)") << "   fit residual " << number_text(r.K_residual_rms_v, 3)
     << " V rms  [V - R i = K w]\n";
  os << "  b         = " << est_text(r.b, "N m s/rad") << "   fit residual " << number_text(r.current_residual_rms_a, 3)
     << " A rms  [K i = b w" << (o.coulomb ? " + tau_c sgn w" : "") << "]\n";
  if (o.coulomb) os << "  tau_c     = " << est_text(r.coulomb_torque_nm, "N m") << "  (Coulomb friction)\n";
  os << "  tau_m     = " << est_text(r.tau_m_s, "s") << "\n";
  os << "  I         = " << est_text(r.inertia_kgm2, "kg m^2") << "  [tau_m (b + K^2/R)]\n";
  os << "  tau_s     = " << est_text(r.stall_torque_nm, "N m") << "  [K V / R at V = " << number_text(r.nominal_voltage_v) << " V]\n";
  os << "  omega_NL  = " << est_text(r.no_load_speed_radps, "rad/s") << "  [K V / (K^2 + R b)]\n";
  for (const auto& w : r.warnings) os << "warning: " << w << "\n";
  os << "\nPaste into the robot configuration:\n\n" << yaml;
}

void setup_motor_id(CLI::App& root) {
  auto o = std::make_shared<MotorIdCli>();
  CLI::App* sub = root.add_subcommand(
      "motor-id", "Identify one motor (K, b, tau_m, inertia, stall torque, no-load speed) from a bench log t,duty,voltage,current,encoder");
  add_common_options(sub, o->common);
  sub->add_option("--input", o->request.input, "Bench log CSV with columns t,duty,voltage,current,encoder")->required();
  sub->add_option("--resistance", o->request.resistance_ohm, "Coil resistance R measured with a multimeter, ohm")->required();
  sub->add_option("--counts-per-rev", o->request.counts_per_rev, "Encoder counts per wheel revolution (default: robot.encoder_counts_per_rev)");
  sub->add_option("--side", o->request.side, "Motor the log belongs to: left or right (names the YAML block)")
      ->check(CLI::IsMember({"left", "right"}));
  sub->add_option("--nominal-voltage", o->request.nominal_voltage_v,
                  "Voltage for the stall torque and no-load speed (default: motors.SIDE.nominal_voltage_v)");
  sub->add_option("--settle", o->request.settle_s, "Seconds skipped at the start of each level before it counts as steady (default: 10 tau_m)");
  sub->add_flag("--coulomb", o->request.coulomb, "Also fit a Coulomb friction torque (needs levels at two or more speeds)");
  sub->footer(
      "\nExamples:\n"
      "  balancebot sim --scenario motor-test --set bench.motor.hold_s=2 --out bench > /dev/null  # a simulated bench run\n"
      "  balancebot motor-id --input bench/motor_left.csv --resistance 6.1                        # identify the left motor\n");
  sub->callback([o] {
    const Config cfg = o->common.load();
    const MotorIdRequest& req = o->request;
    const MotorParams& current = req.side == "left" ? cfg.motors.left : cfg.motors.right;
    MotorIdOptions opt;
    try {
      opt = motor_id_options(req, cfg.robot, current);
    } catch (const FieldError& e) {
      throw UsageError(e.text(cli_flag));
    }
    MotorIdResult r;
    try {
      r = identify_motor(read_motor_log(req.input), opt);
    } catch (const MeasurementError& e) {
      throw UsageError(std::string("motor-id: ") + e.what());
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("motor-id: ") + e.what());
    }
    const std::string yaml = motor_id_yaml_block(r, current, req);
    if (o->common.json)
      std::cout << motor_id_json(r, req, yaml).dump(2) << "\n";
    else
      print_text(std::cout, r, req, yaml);
  });
}

}  // namespace
BB_REGISTER_COMMAND("motor-id", setup_motor_id);
}  // namespace bb::app
