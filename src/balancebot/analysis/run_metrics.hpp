#pragma once
/// @file run_metrics.hpp
/// Metrics of a run computed from its telemetry rows (io/telemetry.hpp): the
/// scenarios of `balancebot sim` report these in summary.json, and the same
/// code judges a run of the robot (with motion-capture truth in the true_*
/// columns). Each is a tracker fed the rows one at a time as the run makes
/// them (`add`, in time order), so that no run keeps its telemetry in memory
/// for its summary; the functions over a vector of rows feed a tracker.

#include "balancebot/analysis/stepinfo.hpp"
#include "balancebot/io/telemetry.hpp"

#include <cmath>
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
/// The time from which a condition has held, row after row, up to the last
/// row (none while it does not hold).
class HeldSince {
 public:
  void update(bool holds, double t) {
    if (!holds) {
      since_ = std::nan("");
    } else if (std::isnan(since_)) {
      since_ = t;
    }
  }
  [[nodiscard]] std::optional<double> since() const { return std::isnan(since_) ? std::nullopt : std::optional<double>(since_); }

 private:
  double since_ = std::nan("");
};

class HoldTracker {
 public:
  explicit HoldTracker(double from_s) : from_s_(from_s) {}
  void add(const TelemetryRow& r);
  [[nodiscard]] HoldMetrics result() const;

 private:
  double from_s_;
  HoldMetrics m_;
  double sum_d2_ = 0.0;
  int n_ = 0;
};
HoldMetrics hold_metrics(const TelemetryRows& rows, double from_s);

/// What the push and the release trackers share: the event's time, the
/// metrics so far, and since when (from the event) the robot has been back in
/// the state that ends the event: result() has that time in its `Back` member.
template <class Metrics, std::optional<double> Metrics::*Back>
class EventTracker {
 public:
  explicit EventTracker(double event_s) : event_s_(event_s) {}
  [[nodiscard]] Metrics result() const {
    Metrics m = m_;
    m.*Back = back_.since();
    return m;
  }

 protected:
  double event_s_;
  Metrics m_;
  HeldSince back_;
};

/// A push at `event_s`: the largest |true_theta| and |true_x - x0| after it
/// (x0 = true_x of the last row before it) and the time from the push until the
/// robot is back (|x - x0| < 0.02 m and |theta| < 0.02 rad) for good.
struct PushMetrics {
  bool have_x0 = false;
  double max_abs_theta_rad = 0.0;
  double max_displacement_m = 0.0;
  std::optional<double> return_time_s;
};
class PushTracker : public EventTracker<PushMetrics, &PushMetrics::return_time_s> {
 public:
  using EventTracker::EventTracker;
  void add(const TelemetryRow& r);

 private:
  double x0_ = 0.0;
};
PushMetrics push_metrics(const TelemetryRows& rows, double event_s);

/// Released tilted at `release_s`: the largest |true_theta| after it and the
/// time until the robot is upright (|theta| < 0.02 rad) and armed for good.
struct RecoveryMetrics {
  double max_abs_theta_rad = 0.0;
  std::optional<double> upright_time_s;
};
class RecoveryTracker : public EventTracker<RecoveryMetrics, &RecoveryMetrics::upright_time_s> {
 public:
  using EventTracker::EventTracker;
  void add(const TelemetryRow& r);
};
RecoveryMetrics recovery_metrics(const TelemetryRows& rows, double release_s);

/// Length of the true path (sum of the steps between rows).
class DistanceTracker {
 public:
  void add(const TelemetryRow& r);
  [[nodiscard]] double result() const { return distance_m_; }

 private:
  bool first_ = true;
  double x_ = 0.0, y_ = 0.0, distance_m_ = 0.0;
};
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
/// The tracker keeps the one signal from 1 s before the step on (two numbers a
/// row), because stepinfo measures against the final value.
class StepTracker {
 public:
  StepTracker(StepSignal signal, double wheel_radius_m, double step_s) : signal_(signal), wheel_radius_m_(wheel_radius_m), step_s_(step_s) {}
  void add(const TelemetryRow& r);
  /// @throws std::invalid_argument (from stepinfo) when the response cannot be measured.
  [[nodiscard]] StepResponse result(double target) const;

 private:
  StepSignal signal_;
  double wheel_radius_m_, step_s_;
  std::vector<double> t_, y_;
};
/// @throws std::invalid_argument (from stepinfo) when the response cannot be measured.
StepResponse step_response(const TelemetryRows& rows, StepSignal signal, double wheel_radius_m, double step_s, double target);

}  // namespace bb
