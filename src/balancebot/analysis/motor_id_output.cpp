#include "balancebot/analysis/motor_id_output.hpp"
#include "balancebot/core/field_error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace bb {
namespace {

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

/// `field`: the MotorIdRequest field, as it stands in the message ({field}).
void require_positive(double v, const char* field, const char* what) {
  if (!std::isfinite(v) || v <= 0.0) throw FieldError("{" + std::string(field) + "}: " + what + " must be a finite number > 0, got " + g(v));
}

}  // namespace

MotorIdOptions motor_id_options(const MotorIdRequest& request, const RobotParams& robot, const MotorParams& motor) {
  if (request.side != "left" && request.side != "right")
    throw FieldError("{side}: must be left or right, got '" + field_literal(request.side) + "'");
  require_positive(request.resistance_ohm, "resistance_ohm", "the coil resistance");
  MotorIdOptions opt;
  opt.resistance_ohm = request.resistance_ohm;
  opt.counts_per_rev = std::isnan(request.counts_per_rev) ? robot.encoder_counts_per_rev : request.counts_per_rev;
  require_positive(opt.counts_per_rev, "counts_per_rev", "the encoder resolution");
  opt.nominal_voltage_v = std::isnan(request.nominal_voltage_v) ? motor.nominal_voltage_v : request.nominal_voltage_v;
  require_positive(opt.nominal_voltage_v, "nominal_voltage_v", "the nominal voltage");
  if (!std::isnan(request.settle_s) && !(request.settle_s >= 0.0 && std::isfinite(request.settle_s)))
    throw FieldError("{settle_s}: must be a finite number >= 0, got " + g(request.settle_s));
  opt.settle_time_s = request.settle_s;
  opt.coulomb = request.coulomb;
  return opt;
}

std::string motor_id_yaml_block(const MotorIdResult& r, const MotorParams& current, const MotorIdRequest& request) {
  std::ostringstream os;
  os << "# balancebot motor-id --input " << request.input << " (R measured " << g(r.resistance_ohm) << " ohm, " << r.levels
     << " steady levels)\n";
  os << "motors:\n  " << request.side << ":\n";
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

nlohmann::json motor_id_json(const MotorIdResult& r, const MotorIdRequest& request, const std::string& yaml) {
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
  const std::string p = "motors." + request.side + ".";
  nlohmann::json cfg = {{p + "resistance_ohm", r.resistance_ohm},
                        {p + "torque_constant_nm_per_a", r.K.value},
                        {p + "friction_nms_per_rad", std::max(r.b.value, 0.0)},
                        {p + "stall_torque_nm", r.stall_torque_nm.value},
                        {p + "no_load_speed_radps", r.no_load_speed_radps.value},
                        {p + "nominal_voltage_v", r.nominal_voltage_v}};
  if (r.inertia_kgm2.known()) cfg[p + "inertia_kgm2"] = r.inertia_kgm2.value;
  nlohmann::json j = {{"input", request.input},
                      {"side", request.side},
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
  if (request.coulomb) j["coulomb_torque_nm"] = est_json(r.coulomb_torque_nm);
  return j;
}

}  // namespace bb
