#pragma once
/// @file hal.hpp
/// The hardware interface the control code talks to: the same for the
/// simulator, for the robot (BeagleBone Blue) and for log replay. Plain value
/// types, no allocation.

#include <array>
#include <cstdint>

namespace bb {

inline constexpr int kRcChannels = 6;

/// RC channel order in SensorSample::rc.
enum RcChannel : int { kRcThrottle = 0, kRcTurn = 1, kRcArm = 2, kRcMode = 3, kRcAux1 = 4, kRcAux2 = 5 };

/// One sample of every sensor, taken at the start of a control tick.
struct SensorSample {
  double t_s = 0.0;                       ///< timestamp [s]
  std::array<double, 3> gyro_radps{};     ///< body-frame angular rate x (roll), y (pitch), z (yaw) [rad/s]
  std::array<double, 3> accel_mps2{};     ///< body-frame specific force [m/s^2]
  bool imu_valid = true;                  ///< false when the IMU did not deliver this tick (dropout)
  std::int64_t enc_left = 0;              ///< left wheel encoder [counts], polarity as wired
  std::int64_t enc_right = 0;             ///< right wheel encoder [counts], polarity as wired
  /// Per wheel (0 left, 1 right): false when that encoder could not be read
  /// this tick (the robot's read error); its count then keeps the last good
  /// value. The control step treats it as that encoder lost (fault_hold, as
  /// a stuck count); both lost disarm (control/fault_detect.hpp).
  std::array<bool, 2> enc_valid{true, true};
  double battery_v = 0.0;                 ///< battery voltage [V]
  std::array<double, kRcChannels> rc{};   ///< RC channels normalised to [-1, 1]
  bool rc_valid = false;                  ///< true while the radio link is up
};

/// What the control step asks of the motors for the next period.
struct ActuatorCommand {
  double duty_left = 0.0;   ///< [-1, 1], polarity as wired
  double duty_right = 0.0;  ///< [-1, 1], polarity as wired
  bool motors_enabled = false;
};

}  // namespace bb
