#pragma once
/// @file replay.hpp
/// Sensor samples recovered from a telemetry log, for the scripted backend
/// (hal/scripted_backend.hpp): t, enc_*, gyro_*, accel_*, battery_v,
/// imu_valid, rc_valid and the RC sticks (rc_throttle, rc_turn, rc_arm).

#include "balancebot/hal/hal.hpp"
#include "balancebot/io/telemetry.hpp"

#include <string>
#include <vector>

namespace bb {

/// One sample per row.
/// @throws std::invalid_argument naming the row and column when a required
///   column (t, enc_left, enc_right, gyro_*, accel_*, battery_v) is missing (NaN
///   in a row that has IMU data) — a log from before these columns existed.
std::vector<SensorSample> samples_from_telemetry(const std::vector<TelemetryRow>& rows);

/// read_telemetry_csv(path) then samples_from_telemetry.
/// @throws std::runtime_error for an unreadable or truncated file (naming it),
///   std::invalid_argument as samples_from_telemetry.
std::vector<SensorSample> load_sensor_samples(const std::string& telemetry_csv);

}  // namespace bb
