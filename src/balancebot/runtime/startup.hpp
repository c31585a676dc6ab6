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
#include <cstdint>
#include <limits>

namespace bb {

struct StartupPlan {
  double arm_at_s = std::numeric_limits<double>::infinity();  ///< level arm request from here on
  bool pulse_until_armed = false;  ///< arm request on even ticks until the mode is armed
  double force_armed_at_s = std::numeric_limits<double>::infinity();  ///< force_armed() at the first tick from here
};

/// Arm and disarm requests from outside the loop (buttons, a ground station):
/// set from any thread, read by the tick loop, in the order they were made.
/// Each request is stamped with a sequence number; when both are pending at a
/// tick, the loop acts on the older one and the newer one stays for the next
/// tick, so "Disarm, then Arm" within one period disarms and then arms (it
/// used to disarm only: both flags were read in the same tick and the disarm
/// won). A request repeated before the loop read it counts once.
class ArmRequests {
 public:
  enum class Request { none, arm, disarm };

  void request_arm() noexcept { arm_.store(stamp(), std::memory_order_release); }
  void request_disarm() noexcept { disarm_.store(stamp(), std::memory_order_release); }

  /// The loop, once per tick: the oldest pending request, cleared; none when
  /// nothing is pending. A request made while this runs is never lost (it is
  /// taken at a later tick).
  Request take() noexcept {
    std::uint64_t a = arm_.load(std::memory_order_acquire);
    std::uint64_t d = disarm_.load(std::memory_order_acquire);
    if (a == 0 && d == 0) return Request::none;
    if (d != 0 && (a == 0 || d < a)) {
      disarm_.compare_exchange_strong(d, 0, std::memory_order_acq_rel);
      return Request::disarm;
    }
    arm_.compare_exchange_strong(a, 0, std::memory_order_acq_rel);
    return Request::arm;
  }

 private:
  std::uint64_t stamp() noexcept { return next_.fetch_add(1, std::memory_order_relaxed) + 1; }
  std::atomic<std::uint64_t> next_{0};
  std::atomic<std::uint64_t> arm_{0};     ///< sequence number of the pending arm request, 0: none
  std::atomic<std::uint64_t> disarm_{0};  ///< the same for disarm
};

}  // namespace bb
