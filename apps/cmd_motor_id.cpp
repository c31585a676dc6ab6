/// `balancebot motor-id`: one motor's K, b, tau_m, inertia, stall torque and
/// no-load speed from a bench log (analysis/motor_id.hpp), and the YAML block
/// for the robot configuration.
#include "command.hpp"

#include "balancebot/analysis/motor_id.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>

namespace bb::app {
namespace {

struct MotorIdCli {
  CommonOptions common;
  std::string input;
  double resistance_ohm = std::nan("");
  double counts_per_rev = std::nan("");
  double nominal_voltage_v = std::nan("");
  double settle_s = std::nan("");
  std::string side = "left";
  bool coulomb = false;
};

std::string g(double v, int digits = 6) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

nlohmann::json est_json(const MeasuredValue& e) {
  if (!e.known()) return nullptr;
  return {{"value", e.value}, {"std_error", e.std_error}};
}

std::string est_text(const MeasuredValue& e, const char* unit) {
  if (!e.known()) return "not determined";
  std::string s = g(e.value) + " +- " + g(e.std_error, 2) + " " + unit;
  if (e.value != 0.0) s += "  (" + g(100.0 * e.relative_error(), 2) + " %)";
  return s;
}

/// The motors.<side> block, keys as in MotorParams (model/robot_params.hpp).
std::string yaml_block(const MotorIdResult& r, const MotorParams& current, const std::string& side,
                       const std::string& input) {
  std::ostringstream os;
  os << "# balancebot motor-id --input " << input << " (R measured " << g(r.resistance_ohm) << " ohm, "
     << r.levels << " steady levels)\n";
  os << "motors:\n  " << side << ":\n";
  os << "    resistance_ohm: " << g(r.resistance_ohm) << "\n";
  os << "    torque_constant_nm_per_a: " << g(r.K.value) << "\n";
  os << "    friction_nms_per_rad: " << g(std::max(r.b.value, 0.0)) << "\n";
  os << "    stall_torque_nm: " << g(r.stall_torque_nm.value) << "\n";
  os << "    no_load_speed_radps: " << g(r.no_load_speed_radps.value) << "\n";
  os << "    nominal_voltage_v: " << g(r.nominal_voltage_v) << "\n";
  if (r.inertia_kgm2.known())
    os << "    inertia_kgm2: " << g(r.inertia_kgm2.value) << "\n";
  else
    os << "    inertia_kgm2: " << g(current.inertia_kgm2) << "  # NOT MEASURED (no usable duty step): current value kept\n";
  os << "    motor_polarity: " << current.motor_polarity << "  # not measured on the bench: current value\n";
  os << "    encoder_polarity: " << current.encoder_polarity << "  # not measured on the bench: current value";
  if (r.encoder_sign < 0) os << " (counts fell for positive duty: the product of the polarities must be -1)";
  os << "\n";
  return os.str();
}

nlohmann::json result_json(const MotorIdResult& r, const MotorIdCli& o, const std::string& yaml) {
  nlohmann::json levels = nlohmann::json::array();
  for (const auto& s : r.segments) {
    if (!s.steady) continue;
    levels.push_back({{"t_first_s", s.t_first_s}, {"t_steady_s", s.t_steady_s}, {"t_last_s", s.t_last_s}, {"duty", s.duty}, {"samples", s.steady_samples},
                      {"speed_radps", est_json(s.speed_radps)}, {"voltage_v", est_json(s.voltage_v)},
                      {"current_a", est_json(s.current_a)}, {"speed_fit_rms_counts", s.speed_fit_rms_counts}});
  }
  nlohmann::json steps = nlohmann::json::array();
  for (const auto& s : r.steps)
    steps.push_back({{"t_step_s", s.t_step_s}, {"duty_before", s.duty_before}, {"duty_after", s.duty_after},
                     {"speed_before_radps", s.speed_before_radps}, {"speed_after_radps", s.speed_after_radps},
                     {"tau_s", est_json(s.tau_s)}, {"rms_residual_counts", s.rms_residual_counts},
                     {"samples", s.samples}, {"used", s.used}, {"note", s.note}});
  const std::string p = "motors." + o.side + ".";
  nlohmann::json cfg = {{p + "resistance_ohm", r.resistance_ohm},
                        {p + "torque_constant_nm_per_a", r.K.value},
                        {p + "friction_nms_per_rad", std::max(r.b.value, 0.0)},
                        {p + "stall_torque_nm", r.stall_torque_nm.value},
                        {p + "no_load_speed_radps", r.no_load_speed_radps.value},
                        {p + "nominal_voltage_v", r.nominal_voltage_v}};
  if (r.inertia_kgm2.known()) cfg[p + "inertia_kgm2"] = r.inertia_kgm2.value;
  nlohmann::json j = {{"input", o.input},
                      {"side", o.side},
                      {"resistance_ohm", r.resistance_ohm},
                      {"counts_per_rev", r.counts_per_rev},
                      {"nominal_voltage_v", r.nominal_voltage_v},
                      {"settle_time_s", r.settle_time_s},
                      {"encoder_sign", r.encoder_sign},
                      {"K", est_json(r.K)},
                      {"K_residual_rms_v", r.K_residual_rms_v},
                      {"b", est_json(r.b)},
                      {"beta_a_s_per_rad", est_json(r.beta)},
                      {"current_residual_rms_a", r.current_residual_rms_a},
                      {"tau_m_s", est_json(r.tau_m_s)},
                      {"inertia_kgm2", est_json(r.inertia_kgm2)},
                      {"stall_torque_nm", est_json(r.stall_torque_nm)},
                      {"no_load_speed_radps", est_json(r.no_load_speed_radps)},
                      {"levels", levels},
                      {"steps", steps},
                      {"config", cfg},
                      {"yaml", yaml},
                      {"warnings", r.warnings}};
  if (o.coulomb) j["coulomb_torque_nm"] = est_json(r.coulomb_torque_nm);
  return j;
}

void print_text(std::ostream& os, const MotorIdResult& r, const MotorIdCli& o, const std::string& yaml) {
  os << "Motor identification (" << o.side << " motor) from " << o.input << "\n";
  os << "  R = " << g(r.resistance_ohm) << " ohm (given), " << g(r.counts_per_rev) << " counts per wheel revolution, settle time "
     << g(r.settle_time_s, 3) << " s\n\n";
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
  os << "  K         = " << est_text(r.K, "N m/A (V s/rad)") << "   fit residual " << g(r.K_residual_rms_v, 3)
     << " V rms  [V - R i = K w]\n";
  os << "  b         = " << est_text(r.b, "N m s/rad") << "   fit residual " << g(r.current_residual_rms_a, 3)
     << " A rms  [K i = b w" << (o.coulomb ? " + tau_c sgn w" : "") << "]\n";
  if (o.coulomb) os << "  tau_c     = " << est_text(r.coulomb_torque_nm, "N m") << "  (Coulomb friction)\n";
  os << "  tau_m     = " << est_text(r.tau_m_s, "s") << "\n";
  os << "  I         = " << est_text(r.inertia_kgm2, "kg m^2") << "  [tau_m (b + K^2/R)]\n";
  os << "  tau_s     = " << est_text(r.stall_torque_nm, "N m") << "  [K V / R at V = " << g(r.nominal_voltage_v) << " V]\n";
  os << "  omega_NL  = " << est_text(r.no_load_speed_radps, "rad/s") << "  [K V / (K^2 + R b)]\n";
  for (const auto& w : r.warnings) os << "warning: " << w << "\n";
  os << "\nPaste into the robot configuration:\n\n" << yaml;
}

void setup_motor_id(CLI::App& root) {
  auto o = std::make_shared<MotorIdCli>();
  CLI::App* sub = root.add_subcommand(
      "motor-id", "Identify one motor (K, b, tau_m, inertia, stall torque, no-load speed) from a bench log t,duty,voltage,current,encoder");
  add_common_options(sub, o->common);
  sub->add_option("--input", o->input, "Bench log CSV with columns t,duty,voltage,current,encoder")->required();
  sub->add_option("--resistance", o->resistance_ohm, "Coil resistance R measured with a multimeter, ohm")->required();
  sub->add_option("--counts-per-rev", o->counts_per_rev, "Encoder counts per wheel revolution (default: robot.encoder_counts_per_rev)");
  sub->add_option("--side", o->side, "Motor the log belongs to: left or right (names the YAML block)")
      ->check(CLI::IsMember({"left", "right"}));
  sub->add_option("--nominal-voltage", o->nominal_voltage_v,
                  "Voltage for the stall torque and no-load speed (default: motors.SIDE.nominal_voltage_v)");
  sub->add_option("--settle", o->settle_s, "Seconds skipped at the start of each level before it counts as steady (default: 10 tau_m)");
  sub->add_flag("--coulomb", o->coulomb, "Also fit a Coulomb friction torque (needs levels at two or more speeds)");
  sub->footer(
      "\nExamples:\n"
      "  balancebot sim --scenario motor-test --set bench.motor.hold_s=2 --out bench > /dev/null  # a simulated bench run\n"
      "  balancebot motor-id --input bench/motor_left.csv --resistance 6.1                        # identify the left motor\n");
  sub->callback([o] {
    const Config cfg = o->common.load();
    const MotorParams& current = o->side == "left" ? cfg.motors.left : cfg.motors.right;
    auto positive = [](double v, const char* opt, const char* what) {
      if (!std::isfinite(v) || v <= 0.0)
        throw UsageError(std::string(opt) + ": " + what + " must be a finite number > 0, got " + g(v));
    };
    positive(o->resistance_ohm, "--resistance", "the coil resistance");
    MotorIdOptions opt;
    opt.resistance_ohm = o->resistance_ohm;
    opt.counts_per_rev = std::isnan(o->counts_per_rev) ? cfg.robot.encoder_counts_per_rev : o->counts_per_rev;
    positive(opt.counts_per_rev, "--counts-per-rev", "the encoder resolution");
    opt.nominal_voltage_v = std::isnan(o->nominal_voltage_v) ? current.nominal_voltage_v : o->nominal_voltage_v;
    positive(opt.nominal_voltage_v, "--nominal-voltage", "the nominal voltage");
    if (!std::isnan(o->settle_s) && !(o->settle_s >= 0.0 && std::isfinite(o->settle_s)))
      throw UsageError("--settle: must be a finite number >= 0, got " + g(o->settle_s));
    opt.settle_time_s = o->settle_s;
    opt.coulomb = o->coulomb;
    MotorIdResult r;
    try {
      r = identify_motor(read_motor_log(o->input), opt);
    } catch (const MeasurementError& e) {
      throw UsageError(std::string("motor-id: ") + e.what());
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("motor-id: ") + e.what());
    }
    const std::string yaml = yaml_block(r, current, o->side, o->input);
    if (o->common.json)
      std::cout << result_json(r, *o, yaml).dump(2) << "\n";
    else
      print_text(std::cout, r, *o, yaml);
  });
}

}  // namespace
BB_REGISTER_COMMAND("motor-id", setup_motor_id);
}  // namespace bb::app
