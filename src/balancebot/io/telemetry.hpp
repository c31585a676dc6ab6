#pragma once
/// @file telemetry.hpp
/// One telemetry row per control tick (docs/architecture.md: telemetry.csv). Every column
/// is a double-valued member of TelemetryRow, listed once in BB_TELEMETRY_COLUMNS
/// with its unit; writers (CSV, MCAP) and readers use that list, so adding a
/// column is one line. NaN means "not available this tick" (written as empty).

#include <array>
#include <cstddef>
#include <string_view>

namespace bb {

// X(name, unit, description)
#define BB_TELEMETRY_COLUMNS(X)                                                    \
  X(t, "s", "time since start")                                                    \
  X(theta, "rad", "estimated body pitch, + leaning forward")                       \
  X(theta_dot, "rad/s", "estimated pitch rate")                                    \
  X(phi, "rad", "estimated wheel angle in the world frame")                        \
  X(phi_dot, "rad/s", "estimated wheel rate")                                      \
  X(x, "m", "odometry x (model in use)")                                           \
  X(y, "m", "odometry y (model in use)")                                           \
  X(psi, "rad", "odometry heading (model in use), + counter-clockwise")            \
  X(psi_est, "rad", "estimator heading (estimation.heading_source), used outside path following") \
  X(odo_d, "m", "odometry travelled distance d (report eq. 44)")                   \
  X(odo_arc_x, "m", "odometry x, motion (arc) model")                              \
  X(odo_arc_y, "m", "odometry y, motion (arc) model")                              \
  X(odo_arc_psi, "rad", "odometry heading, motion (arc) model")                    \
  X(odo_icr_x, "m", "odometry x, velocity (instantaneous-centre) model")           \
  X(odo_icr_y, "m", "odometry y, velocity (instantaneous-centre) model")           \
  X(odo_icr_psi, "rad", "odometry heading, velocity (instantaneous-centre) model") \
  X(odo_gyro_x, "m", "odometry x, gyro-fused model")                               \
  X(odo_gyro_y, "m", "odometry y, gyro-fused model")                               \
  X(odo_gyro_psi, "rad", "odometry heading, gyro-fused model")                     \
  X(u_left, "", "left duty sent to the motor driver")                              \
  X(u_right, "", "right duty sent to the motor driver")                            \
  X(enc_left, "counts", "left encoder")                                            \
  X(enc_right, "counts", "right encoder")                                          \
  X(gyro_x, "rad/s", "gyro x")                                                     \
  X(gyro_y, "rad/s", "gyro y")                                                     \
  X(gyro_z, "rad/s", "gyro z")                                                     \
  X(accel_x, "m/s^2", "accelerometer x")                                           \
  X(accel_y, "m/s^2", "accelerometer y")                                           \
  X(accel_z, "m/s^2", "accelerometer z")                                           \
  X(theta_accel, "rad", "body pitch from the accelerometer alone")                 \
  X(u_balance, "", "balance command u1 (before mixing and battery compensation)")  \
  X(u_turn, "", "heading command u3 (left = u1 - u3, right = u1 + u3)")             \
  X(battery_v, "V", "battery voltage")                                             \
  X(mode, "", "safety state (numeric code, see docs/telemetry.md)")                \
  X(armed, "", "1 when the motors are armed")                                      \
  X(reason, "", "code of the last safety transition's reason")                     \
  X(warn, "", "safety warning bits (1 battery low, 2 gyro bias not ready, 4 soft start, 8 IMU reading bridged by the model)") \
  X(ref_theta, "rad", "body-angle reference")                                      \
  X(ref_phi, "rad", "wheel-angle reference")                                       \
  X(ref_psi, "rad", "heading reference")                                           \
  X(ref_v, "m/s", "forward velocity reference")                                    \
  X(ref_d, "m", "travelled-distance reference (path following)")                   \
  X(ref_x, "m", "reference path point x")                                          \
  X(ref_y, "m", "reference path point y")                                          \
  X(true_x, "m", "ground truth x")                                                 \
  X(true_y, "m", "ground truth y")                                                 \
  X(true_psi, "rad", "ground truth heading")                                       \
  X(true_theta, "rad", "ground truth pitch")                                       \
  X(true_phi, "rad", "ground truth mean wheel angle")                              \
  X(true_theta_dot, "rad/s", "ground truth pitch rate")                            \
  X(true_phi_dot, "rad/s", "ground truth mean wheel rate")                         \
  X(fault, "", "bit mask of injected simulator faults active this tick (bits: sim/faults.hpp)") \
  X(imu_valid, "", "1 when the IMU delivered this tick's sample")                  \
  X(rc_valid, "", "1 while the radio link is up")                                  \
  X(rc_throttle, "", "RC throttle stick in [-1, 1]")                               \
  X(rc_turn, "", "RC turn stick in [-1, 1]")                                       \
  X(rc_arm, "", "RC arm switch in [-1, 1]")                                        \
  X(tick_start, "s", "backend clock when the tick's sample arrived")               \
  X(tick_duration, "s", "backend clock from the sample to the command written")    \
  X(overruns, "", "ticks so far whose duration exceeded the control period")       \
  X(true_fallen, "", "ground truth: 1 while the body lies on the ground")          \
  X(detected, "", "bit mask of the faults the safety detectors see this tick (bits: docs/safety.md)") \
  X(tune, "", "live tuning: controller constants switched so far (a change: a new set from --live; empty without --live)") \
  X(enc_valid, "", "encoders read this tick: bit 0 left, bit 1 right (3 both; a read error clears its bit)") \
  X(recovery, "", "1 while the large-angle recovery law has the balance channel (docs/control.md)")

/// One tick of telemetry; members default to NaN (not available).
struct TelemetryRow {
#define BB_TELEMETRY_MEMBER(name, unit, doc) double name = kNaN;
  static constexpr double kNaN = __builtin_nan("");
  BB_TELEMETRY_COLUMNS(BB_TELEMETRY_MEMBER)
#undef BB_TELEMETRY_MEMBER
};

struct TelemetryColumn {
  std::string_view name;
  std::string_view unit;
  std::string_view doc;
  double TelemetryRow::*member;
};

#define BB_TELEMETRY_ENTRY(name, unit, doc) TelemetryColumn{#name, unit, doc, &TelemetryRow::name},
inline constexpr std::array kTelemetryColumns{BB_TELEMETRY_COLUMNS(BB_TELEMETRY_ENTRY)};
#undef BB_TELEMETRY_ENTRY

inline constexpr std::size_t kTelemetryColumnCount = kTelemetryColumns.size();

}  // namespace bb
