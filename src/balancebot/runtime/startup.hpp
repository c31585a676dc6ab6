#pragma once
/// @file startup.hpp
/// How a run gets armed (report §II.A; the safety state machine of
/// control/safety.hpp decides whether an arm request is accepted):
///
///   - still calibration: the estimator takes the gyro bias while the robot is
///     held still (estimation.bias_time_s) and arming is refused until then;
///   - arming by command: an arm request from `arm_at_s` on (held level, the
///     safety layer acting on its rising edge), or pulses (every other tick)
///     until the controller is fully armed, or by RC (the arm switch while the
///     mission drives by RC), by a button or a ground station (request_arm());
///     the pick-up sequence of the safety layer arms without any of these;
///   - soft start: the safety layer ramps the duty limit (safety.soft_start_s);
///   - release: the robot is let go — a hand on a real robot, the simulator's
///     set-up (scenarios/) in simulation;
///   - `force_armed_at_s`: already balancing when released (the simulator's
///     tilt-by-hand: the robot is armed without the pick-up or soft start).

#include <atomic>
#include <limits>

namespace bb {

struct StartupPlan {
  double arm_at_s = std::numeric_limits<double>::infinity();  ///< level arm request from here on
  bool pulse_until_armed = false;  ///< arm request on even ticks until the mode is armed
  double force_armed_at_s = std::numeric_limits<double>::infinity();  ///< force_armed() at the first tick from here
};

/// Arm and disarm requests from outside the loop (buttons, a ground station):
/// set from any thread, read by the tick loop.
class ArmRequests {
 public:
  void request_arm() noexcept { arm_.store(true, std::memory_order_relaxed); }
  void request_disarm() noexcept { disarm_.store(true, std::memory_order_relaxed); }
  /// Reads and clears the arm request.
  bool take_arm() noexcept { return arm_.exchange(false, std::memory_order_relaxed); }
  bool take_disarm() noexcept { return disarm_.exchange(false, std::memory_order_relaxed); }

 private:
  std::atomic<bool> arm_{false};
  std::atomic<bool> disarm_{false};
};

}  // namespace bb
