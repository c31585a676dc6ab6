#pragma once
/// @file step_metrics.hpp
/// Step-response metrics as MATLAB `stepinfo` defines them, for sampled
/// responses (simulated or logged):
///  - rise time: from the first time y reaches y0 + 10 % of (y_final - y0) to the
///    first time it reaches y0 + 90 % (linear interpolation between samples);
///  - settling time: from the step to the last time |y - y_final| exceeds 2 % of
///    |y_final - y0| (the end of the last excursion, interpolated);
///  - overshoot: 100 (y_peak - y_final) / (y_final - y0) in the step's direction, >= 0;
///  - steady-state error: target - y_final.
/// y_final is the mean of y over the last `final_window_s` of the record (the
/// response's final value, as stepinfo's default, averaged against sensor noise).

#include <span>

namespace bb {

struct StepMetrics {
  double rise_time_s = __builtin_nan("");      ///< NaN if y never reached 90 %
  double settling_time_s = __builtin_nan("");  ///< NaN if y had not settled by the end
  double overshoot_pct = 0.0;
  double peak = 0.0;                           ///< extreme value in the step's direction
  double peak_time_s = 0.0;                    ///< after the step
  double initial_value = 0.0;
  double final_value = 0.0;
  double steady_state_error = 0.0;             ///< target - final_value
};

/// @param t, y   samples (same size, t increasing)
/// @param t_step time of the step; y0 is y at the last sample before it
/// @param target the commanded final value (for the steady-state error)
/// @throws std::invalid_argument for mismatched or too few samples (none after the step)
StepMetrics step_metrics(std::span<const double> t, std::span<const double> y, double t_step, double target,
                         double final_window_s = 0.5, double settle_fraction = 0.02);

}  // namespace bb
