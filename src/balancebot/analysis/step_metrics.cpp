#include "balancebot/analysis/step_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>

namespace bb {

StepMetrics step_metrics(std::span<const double> t, std::span<const double> y, double t_step, double target,
                         double final_window_s, double settle_fraction) {
  if (t.size() != y.size()) throw std::invalid_argument("step_metrics: t and y differ in length");
  const std::size_t n = t.size();
  std::size_t k0 = 0;  // first sample at or after the step
  while (k0 < n && t[k0] < t_step) ++k0;
  if (k0 + 2 > n) throw std::invalid_argument("step_metrics: fewer than two samples after the step");
  StepMetrics m;
  m.initial_value = k0 > 0 ? y[k0 - 1] : y[0];
  double sum = 0.0;
  int cnt = 0;
  for (std::size_t k = n; k-- > k0;) {
    if (t[n - 1] - t[k] > final_window_s && cnt > 0) break;
    sum += y[k];
    ++cnt;
  }
  m.final_value = sum / cnt;
  m.steady_state_error = target - m.final_value;
  const double delta = m.final_value - m.initial_value;
  const double dir = delta >= 0.0 ? 1.0 : -1.0;
  auto crossing = [&](double level) {
    for (std::size_t k = k0; k < n; ++k) {
      if (dir * (y[k] - level) >= 0.0) {
        if (k == k0) return t[k];
        const double a = y[k - 1], b = y[k];
        const double f = b != a ? (level - a) / (b - a) : 1.0;
        return t[k - 1] + f * (t[k] - t[k - 1]);
      }
    }
    return std::nan("");
  };
  if (delta != 0.0) {
    const double t10 = crossing(m.initial_value + 0.1 * delta);
    const double t90 = crossing(m.initial_value + 0.9 * delta);
    m.rise_time_s = t90 - t10;
  }
  m.peak = y[k0];
  m.peak_time_s = t[k0] - t_step;
  for (std::size_t k = k0; k < n; ++k) {
    if (dir * (y[k] - m.peak) > 0.0) {
      m.peak = y[k];
      m.peak_time_s = t[k] - t_step;
    }
  }
  m.overshoot_pct = delta != 0.0 ? std::max(0.0, 100.0 * dir * (m.peak - m.final_value) / std::abs(delta)) : 0.0;
  const double band = settle_fraction * std::abs(delta);
  std::size_t last_out = n;  // index of the last sample outside the band
  for (std::size_t k = n; k-- > k0;) {
    if (std::abs(y[k] - m.final_value) > band) {
      last_out = k;
      break;
    }
  }
  if (last_out == n) {
    m.settling_time_s = 0.0;
  } else if (last_out + 1 < n) {
    m.settling_time_s = t[last_out + 1] - t_step;
  }
  return m;
}

}  // namespace bb
