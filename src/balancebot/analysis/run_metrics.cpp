#include "balancebot/analysis/run_metrics.hpp"

#include <algorithm>
#include <cmath>

namespace bb {

HoldMetrics hold_metrics(const TelemetryRows& rows, double from_s) {
  HoldMetrics m;
  double sum_x2 = 0.0;
  int n = 0;
  for (const TelemetryRow& r : rows) {
    if (r.t < from_s) continue;
    // Rows without a truth (motion capture dropped out) are left out.
    if (std::isfinite(r.true_theta)) m.max_abs_theta_rad = std::max(m.max_abs_theta_rad, std::abs(r.true_theta));
    const double d = std::hypot(r.true_x, r.true_y);
    if (!std::isfinite(d)) continue;
    m.max_displacement_m = std::max(m.max_displacement_m, d);
    sum_x2 += d * d;
    ++n;
  }
  m.rms_displacement_m = n ? std::sqrt(sum_x2 / n) : 0.0;
  return m;
}

PushMetrics push_metrics(const TelemetryRows& rows, double event_s) {
  PushMetrics m;
  double x0 = 0.0, back_t = std::nan("");
  for (const TelemetryRow& r : rows) {
    if (r.t < event_s - 1e-9) {
      x0 = r.true_x;
      m.have_x0 = true;
      continue;
    }
    m.max_abs_theta_rad = std::max(m.max_abs_theta_rad, std::abs(r.true_theta));
    m.max_displacement_m = std::max(m.max_displacement_m, std::abs(r.true_x - x0));
    const bool near = std::abs(r.true_x - x0) < 0.02 && std::abs(r.true_theta) < 0.02;
    if (near && std::isnan(back_t)) back_t = r.t - event_s;
    if (!near) back_t = std::nan("");
  }
  if (std::isfinite(back_t)) m.return_time_s = back_t;
  return m;
}

RecoveryMetrics recovery_metrics(const TelemetryRows& rows, double release_s) {
  RecoveryMetrics m;
  double upright_t = std::nan("");
  for (const TelemetryRow& r : rows) {
    if (r.t < release_s) continue;
    m.max_abs_theta_rad = std::max(m.max_abs_theta_rad, std::abs(r.true_theta));
    const bool up = std::abs(r.true_theta) < 0.02 && r.armed > 0.5;
    if (up && std::isnan(upright_t)) upright_t = r.t - release_s;
    if (!up) upright_t = std::nan("");
  }
  if (std::isfinite(upright_t)) m.upright_time_s = upright_t;
  return m;
}

double distance_travelled_m(const TelemetryRows& rows) {
  double dist = 0.0;
  for (std::size_t i = 1; i < rows.size(); ++i)
    dist += std::hypot(rows[i].true_x - rows[i - 1].true_x, rows[i].true_y - rows[i - 1].true_y);
  return dist;
}

namespace {
double signal_of(const TelemetryRow& r, StepSignal s, double wheel_radius_m) {
  switch (s) {
    case StepSignal::true_theta: return r.true_theta;
    case StepSignal::true_x: return r.true_x;
    case StepSignal::true_v: return r.true_phi_dot * wheel_radius_m;
    case StepSignal::true_psi: return r.true_psi;
  }
  return std::nan("");
}
}  // namespace

StepResponse step_response(const TelemetryRows& rows, StepSignal signal, double wheel_radius_m, double step_s, double target) {
  std::vector<double> t, y;
  for (const TelemetryRow& r : rows) {
    if (r.t < step_s - 1.0) continue;
    t.push_back(r.t);
    y.push_back(signal_of(r, signal, wheel_radius_m));
  }
  if (signal == StepSignal::true_v) {
    // Trailing mean over the rows of the last kSpeedWindowS (the first rows: what there is).
    constexpr double kSpeedWindowS = 0.1;
    std::vector<double> mean(y.size());
    double sum = 0.0;
    std::size_t j = 0;
    for (std::size_t k = 0; k < y.size(); ++k) {
      sum += y[k];
      while (t[k] - t[j] > kSpeedWindowS - 1e-9) sum -= y[j++];
      mean[k] = sum / static_cast<double>(k - j + 1);
    }
    y = std::move(mean);
  }
  std::vector<double> ts, ys;
  double y_init = y.empty() ? 0.0 : y.front();
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] < step_s - 1e-9) {
      y_init = y[k];
      continue;
    }
    ts.push_back(t[k] - step_s);
    ys.push_back(y[k]);
  }
  double sum = 0.0;
  int n = 0;
  for (std::size_t k = ts.size(); k-- > 0 && (n == 0 || ts.back() - ts[k] <= 0.5);) {
    sum += ys[k];
    ++n;
  }
  StepResponse out;
  out.final_value = n ? sum / n : y_init;
  out.initial_value = y_init;
  out.steady_state_error = target - out.final_value;
  out.info = stepinfo(ts, ys, out.final_value, y_init);  // throws std::invalid_argument
  return out;
}

}  // namespace bb
