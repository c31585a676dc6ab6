#pragma once
/// @file telemetry_map.hpp
/// Which telemetry column (io/telemetry.hpp, docs/telemetry.md) each value of
/// a tick comes from: the sensor sample, the ground truth, the control step's
/// outputs and the runtime's own accounting.

#include "balancebot/control/control_step.hpp"
#include "balancebot/hal/backend.hpp"
#include "balancebot/io/telemetry.hpp"

namespace bb {

/// enc_*, gyro_*, accel_*, battery_v, imu_valid, rc_valid, rc_throttle, rc_turn, rc_arm.
void map_sample(const SensorSample& s, TelemetryRow& row) noexcept;
/// true_x, true_y, true_psi, true_theta, true_phi, true_theta_dot, true_phi_dot, fault.
void map_truth(const GroundTruth& g, TelemetryRow& row) noexcept;
/// The estimates, odometry, u_balance, u_turn, safety (mode, armed, reason,
/// warn) and the references ref_theta .. ref_d. (`t` is the runtime's: tick_time.)
void map_control(const ControlOutputs& o, TelemetryRow& row) noexcept;

}  // namespace bb
