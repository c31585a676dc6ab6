#pragma once
/// @file backend.hpp
/// What every backend offers the runtime (runtime/), and nothing else: the
/// simulator (sim/sim_backend.hpp), the robot (robot/) and scripted replay
/// (hal/scripted_backend.hpp) all implement Backend, and the tick loop never
/// knows which one it runs.
///
/// One control tick k, as the runtime's loop drives it:
///
///   SensorSample s = backend.read();   // robot: blocks until the IMU's data-ready
///                                      // simulator: advances the physics to t = k dt
///   ... control step ...
///   backend.write(cmd);                // held until the next write()
///
/// halt() is the one call every error path makes: motors off, idempotent,
/// never throws.

#include "balancebot/hal/hal.hpp"

#include "balancebot/core/text.hpp"

#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace bb {

/// The time of tick k: k / rate when the period is 1/rate for a whole rate
/// (100 Hz: tick 999 is 9.99 exactly, as the telemetry prints it), else k dt.
/// The runtime's `t` and the simulator backend's sample time stamps.
inline double tick_time(std::int64_t k, double dt_s) noexcept {
  const double rate = std::round(1.0 / dt_s);
  if (rate >= 1.0 && std::abs(1.0 / rate - dt_s) <= 1e-12 * dt_s) return static_cast<double>(k) / rate;
  return static_cast<double>(k) * dt_s;
}

/// Whole control periods of `dt_s` in `seconds`, rounded to the nearest and
/// at least `at_least`: a timeout or a hold time as the control step counts
/// it. A count past 2^31 - 1 ticks, a period that is not positive or a time
/// that is not finite throws std::out_of_range naming `what` (a
/// configuration key): the conversion never wraps (3e7 s at 100 Hz is 3e9
/// ticks, which an int cast made one tick).
inline int seconds_to_ticks(double seconds, double dt_s, const char* what, int at_least = 1) {
  const double n = std::round(seconds / dt_s);
  if (!(dt_s > 0.0) || !std::isfinite(n) || n > 2147483647.0)
    throw std::out_of_range(std::string(what) + " = " + num_text(seconds) + " s is not a count of control periods of " +
                            num_text(dt_s) + " s that fits the tick counter (at most 2^31 - 1 ticks)");
  return n < static_cast<double>(at_least) ? at_least : static_cast<int>(n);
}

/// What motion capture (or the simulator, which knows the truth) reports.
struct GroundTruth {
  double t_s = 0.0;
  double x_m = 0.0;            ///< axle midpoint, world frame
  double y_m = 0.0;
  double psi_rad = 0.0;        ///< heading, + counter-clockwise
  double theta_rad = 0.0;      ///< body pitch, + leaning forward
  double phi_rad = 0.0;        ///< mean wheel angle (phi_L + phi_R) / 2, world-frame sense
  double theta_dot_radps = 0.0;
  double phi_dot_radps = 0.0;
  double v_mps = 0.0;          ///< forward speed of the axle midpoint
  double psi_dot_radps = 0.0;
  bool fallen = false;         ///< the body lies on the ground
  /// The simulated state is no longer finite (the physics broke down, e.g.
  /// after an absurd push): the run ends there, as a failure.
  bool diverged = false;
  /// Only t_s, x_m, y_m and psi_rad are known (motion capture); the other
  /// fields are zero and are logged as absent (NaN).
  bool pose_only = false;
  std::uint32_t faults = 0;    ///< bit mask of injected faults active now (simulator only; sim/faults.hpp)
};

/// A backend failure that ends the run (device gone, replay exhausted).
struct BackendError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Backend {
 public:
  virtual ~Backend() = default;
  Backend() = default;
  Backend(const Backend&) = delete;
  Backend& operator=(const Backend&) = delete;

  /// Waits for this tick and returns its sample (the first call: tick 0).
  /// A sensor that fails this tick is reported in the sample (imu_valid =
  /// false, NaN values; enc_valid[i] = false for an encoder), not thrown.
  /// @throws BackendError when no further tick can be had.
  virtual SensorSample read() = 0;

  /// Applies `cmd` until the next write(). Duties in [-1, 1], polarity as wired.
  virtual void write(const ActuatorCommand& cmd) = 0;

  /// Motors off now (duty 0, drivers disabled). Idempotent; never throws.
  virtual void halt() noexcept = 0;

  /// The backend's clock [s]: simulated time in the simulator, CLOCK_MONOTONIC
  /// since start on the robot.
  [[nodiscard]] virtual double now_s() const = 0;
  /// now_s()'s clock when the last read()'s sample was taken, before the
  /// devices were read (the robot: its data-ready): a tick's duration is
  /// measured from here, so it includes the read. Default: now_s() (a backend
  /// whose read takes no time on its clock).
  [[nodiscard]] virtual double sample_time_s() const { return now_s(); }

  /// Ground truth at the last read(), if this backend has any.
  [[nodiscard]] virtual std::optional<GroundTruth> truth() const { return std::nullopt; }
};

}  // namespace bb
