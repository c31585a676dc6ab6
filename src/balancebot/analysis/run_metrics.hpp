#pragma once
/// @file run_metrics.hpp
/// Metrics of a run computed from its telemetry rows (io/telemetry.hpp), after
/// the run: the scenarios of `balancebot sim` report these in summary.json,
/// and the same functions judge a recorded run of the robot (with
/// motion-capture truth in the true_* columns).

#include "balancebot/analysis/stepinfo.hpp"
#include "balancebot/io/telemetry.hpp"

#include <optional>
#include <vector>

namespace bb {

using TelemetryRows = std::vector<TelemetryRow>;

/// Holding position: from `from_s` on, the axle's distance from the origin
/// (true_x, true_y) and the body pitch true_theta; rows where one is absent
/// (NaN: motion capture dropped out or gives no pitch) are left out of it.
struct HoldMetrics {
  double max_displacement_m = 0.0;
  double rms_displacement_m = 0.0;
  double max_abs_theta_rad = 0.0;
};
HoldMetrics hold_metrics(const TelemetryRows& rows, double from_s);

/// A push at `event_s`: the largest |true_theta| and |true_x - x0| after it
/// (x0 = true_x of the last row before it) and the time from the push until the
/// robot is back (|x - x0| < 0.02 m and |theta| < 0.02 rad) for good.
struct PushMetrics {
  bool have_x0 = false;
  double max_abs_theta_rad = 0.0;
  double max_displacement_m = 0.0;
  std::optional<double> return_time_s;
};
PushMetrics push_metrics(const TelemetryRows& rows, double event_s);

/// Released tilted at `release_s`: the largest |true_theta| after it and the
/// time until the robot is upright (|theta| < 0.02 rad) and armed for good.
struct RecoveryMetrics {
  double max_abs_theta_rad = 0.0;
  std::optional<double> upright_time_s;
};
RecoveryMetrics recovery_metrics(const TelemetryRows& rows, double release_s);

/// Length of the true path (sum of the steps between rows).
double distance_travelled_m(const TelemetryRows& rows);

/// A signal of the rows against the time column.
enum class StepSignal { true_theta, true_x, true_v, true_psi };

/// stepinfo (MATLAB definitions) of `signal` after a reference step at
/// `step_s` to `target`, from the rows with t >= step_s - 1 s: y_init = the
/// last sample before the step, y_final = the mean of the last 0.5 s; times
/// from the step. true_v = the robot's true speed over the last 0.1 s: the
/// mean of true_phi_dot * wheel_radius_m over the rows of the 0.1 s up to each
/// row (the distance the axle covered in that time over the time). The
/// wheels' instantaneous rate carries the balance loop's response to sensor
/// noise (about 3 mm/s RMS at 30 Hz on the seed robot, peaks past 2 % of a
/// 0.3 m/s step), which is no change of the robot's speed and would keep a 2 %
/// band from ever holding.
struct StepResponse {
  StepInfo info;
  double initial_value = 0.0;
  double final_value = 0.0;
  double steady_state_error = 0.0;  ///< target - final_value
};
/// @throws std::invalid_argument (from stepinfo) when the response cannot be measured.
StepResponse step_response(const TelemetryRows& rows, StepSignal signal, double wheel_radius_m, double step_s, double target);

}  // namespace bb
