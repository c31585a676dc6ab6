#include "balancebot/runtime/telemetry_map.hpp"

namespace bb {

void map_sample(const SensorSample& s, TelemetryRow& row) noexcept {
  row.enc_left = static_cast<double>(s.enc_left);
  row.enc_right = static_cast<double>(s.enc_right);
  row.gyro_x = s.gyro_radps[0];
  row.gyro_y = s.gyro_radps[1];
  row.gyro_z = s.gyro_radps[2];
  row.accel_x = s.accel_mps2[0];
  row.accel_y = s.accel_mps2[1];
  row.accel_z = s.accel_mps2[2];
  row.battery_v = s.battery_v;
  row.imu_valid = s.imu_valid ? 1.0 : 0.0;
  row.rc_valid = s.rc_valid ? 1.0 : 0.0;
  row.enc_valid = (s.enc_valid[0] ? 1.0 : 0.0) + (s.enc_valid[1] ? 2.0 : 0.0);
  row.rc_throttle = s.rc[kRcThrottle];
  row.rc_turn = s.rc[kRcTurn];
  row.rc_arm = s.rc[kRcArm];
}

void map_truth(const GroundTruth& g, TelemetryRow& row) noexcept {
  row.true_x = g.x_m;
  row.true_y = g.y_m;
  row.true_psi = g.psi_rad;
  if (g.pose_only) return;
  row.true_theta = g.theta_rad;
  row.true_phi = g.phi_rad;
  row.true_theta_dot = g.theta_dot_radps;
  row.true_phi_dot = g.phi_dot_radps;
  row.fault = static_cast<double>(g.faults);
  row.true_fallen = g.fallen ? 1.0 : 0.0;
}

void map_control(const ControlOutputs& o, TelemetryRow& row) noexcept {
  const Estimate& e = o.estimate;
  row.theta = e.theta_rad;
  row.theta_dot = e.theta_dot_radps;
  row.phi = e.phi_rad;
  row.phi_dot = e.phi_dot_radps;
  row.x = o.pose.x_m;
  row.y = o.pose.y_m;
  row.psi = o.pose.psi_rad;
  row.psi_est = e.psi_rad;
  row.odo_d = o.distance_m;
  row.odo_arc_x = o.arc.x_m;
  row.odo_arc_y = o.arc.y_m;
  row.odo_arc_psi = o.arc.psi_rad;
  row.odo_icr_x = o.icr.x_m;
  row.odo_icr_y = o.icr.y_m;
  row.odo_icr_psi = o.icr.psi_rad;
  row.odo_gyro_x = o.gyro.x_m;
  row.odo_gyro_y = o.gyro.y_m;
  row.odo_gyro_psi = o.gyro.psi_rad;
  row.theta_accel = e.theta_accel_rad;
  row.u_balance = o.u_balance;
  row.u_turn = o.u_turn;
  row.mode = static_cast<double>(o.mode);
  row.armed = is_armed(o.mode) ? 1.0 : 0.0;
  row.reason = static_cast<double>(o.reason);
  row.warn = static_cast<double>(o.warnings);
  row.detected = static_cast<double>(o.detected);
  row.ref_theta = o.ref_theta_rad;
  row.ref_phi = o.ref_phi_rad;
  row.ref_psi = o.ref_psi_rad;
  row.ref_v = o.ref_v_mps;
  row.ref_d = o.ref_d_m;
  row.recovery = o.recovering ? 1.0 : 0.0;
}

}  // namespace bb
