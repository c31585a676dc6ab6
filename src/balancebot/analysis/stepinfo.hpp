#pragma once
/// @file stepinfo.hpp
/// Step-response characteristics as MATLAB `stepinfo` defines them (docs/architecture.md: summary.json
/// step metrics), from sampled data or from a continuous transfer function.
///
/// With y_init the value before the step and y_final the steady-state value, dy = y_final - y_init:
///  - rise time: from the first time y reaches y_init + 0.1 dy to the first time after that it
///    reaches y_init + 0.9 dy (crossings linearly interpolated between samples);
///  - settling time: the first time after which |y - y_final| <= 0.02 |dy| for the rest of
///    the data (the last exit from the band, linearly interpolated to the band edge);
///  - settling min/max: min and max of y from the 90 % crossing on;
///  - overshoot: 100 max(0, max((y - y_init) / dy) - 1) %;  undershoot: 100 max(0, max(-(y - y_init) / dy)) %;
///  - peak: max |y - y_init| (MATLAB's max |y| when y_init = 0) and the first time it occurs.

#include "balancebot/core/linear_system.hpp"

#include <optional>
#include <span>

namespace bb {

struct StepInfoOptions {
  double rise_low = 0.1;             ///< rise-time limits as fractions of dy (MATLAB RiseTimeLimits)
  double rise_high = 0.9;
  double settling_threshold = 0.02;  ///< band as a fraction of |dy| (MATLAB SettlingTimeThreshold)
};

struct StepInfo {
  std::optional<double> rise_time_s;      ///< absent if y never reaches the 90 % level
  std::optional<double> settling_time_s;  ///< absent if y is outside the band at the last sample
  std::optional<double> settling_min;     ///< absent with the rise time
  std::optional<double> settling_max;
  double overshoot_pct = 0.0;
  double undershoot_pct = 0.0;
  double peak = 0.0;
  double peak_time_s = 0.0;
  double steady_state = 0.0;  ///< y_final used
  double initial = 0.0;       ///< y_init used
};

/// From samples y[k] at times t[k] (increasing). y_final defaults to the last sample, y_init to 0
/// (MATLAB's defaults for data).
/// @throws std::invalid_argument if sizes differ, fewer than 2 samples, t not strictly increasing,
///   a value is non-finite, y_final == y_init, or the options are out of (0, 1).
StepInfo stepinfo(std::span<const double> t, std::span<const double> y, std::optional<double> y_final = std::nullopt,
                  double y_init = 0.0, const StepInfoOptions& options = {});

/// From a continuous, proper, stable transfer function (y_init = 0, y_final = its DC gain).
/// Without `sample_time_s`: the step response is evaluated exactly (matrix exponential) on a
/// fine grid out to 12 time constants of the slowest pole, and every crossing and the peak are
/// refined on the exact response (the true figures).
/// With `sample_time_s`: the response is sampled exactly on that grid and the data rules apply
/// (linear interpolation of crossings, peak = largest sample). This is what MATLAB does on the
/// grid its `step` picks: MATLAB's documented figures for tf([1 5 5],[1 1.65 5 6.5 2]) (peak
/// 2.6873 at 8.0530 s, overshoot 7.4915 %) are those of a 0.0875 s grid, while the true peak is
/// 2.6878 at 8.084 s (overshoot 7.513 %); rise and settling times agree to 1e-3 either way.
/// @throws std::invalid_argument if improper, unstable or with a pole at 0, zero DC gain, or a
///   sample time that is not finite and > 0.
StepInfo stepinfo(const TransferFunction& sys, const StepInfoOptions& options = {}, std::optional<double> sample_time_s = std::nullopt);

}  // namespace bb
