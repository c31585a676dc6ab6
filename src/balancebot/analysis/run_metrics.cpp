#include "balancebot/analysis/run_metrics.hpp"

#include <algorithm>
#include <cmath>

namespace bb {

namespace {
/// `tracker` after every row of `rows`.
template <class Tracker>
Tracker fed(const TelemetryRows& rows, Tracker tracker) {
  for (const TelemetryRow& r : rows) tracker.add(r);
  return tracker;
}
}  // namespace

void HoldTracker::add(const TelemetryRow& r) {
  if (r.t < from_s_) return;
  // Rows without a truth (motion capture dropped out) are left out.
  if (std::isfinite(r.true_theta)) m_.max_abs_theta_rad = std::max(m_.max_abs_theta_rad, std::abs(r.true_theta));
  const double d = std::hypot(r.true_x, r.true_y);
  if (!std::isfinite(d)) return;
  m_.max_displacement_m = std::max(m_.max_displacement_m, d);
  sum_d2_ += d * d;
  ++n_;
}

HoldMetrics HoldTracker::result() const {
  HoldMetrics m = m_;
  m.rms_displacement_m = n_ ? std::sqrt(sum_d2_ / n_) : 0.0;
  return m;
}

HoldMetrics hold_metrics(const TelemetryRows& rows, double from_s) { return fed(rows, HoldTracker(from_s)).result(); }

void PushTracker::add(const TelemetryRow& r) {
  if (r.t < event_s_ - 1e-9) {
    x0_ = r.true_x;
    m_.have_x0 = true;
    return;
  }
  m_.max_abs_theta_rad = std::max(m_.max_abs_theta_rad, std::abs(r.true_theta));
  m_.max_displacement_m = std::max(m_.max_displacement_m, std::abs(r.true_x - x0_));
  const bool near = std::abs(r.true_x - x0_) < 0.02 && std::abs(r.true_theta) < 0.02;
  back_.update(near, r.t - event_s_);
}

PushMetrics push_metrics(const TelemetryRows& rows, double event_s) { return fed(rows, PushTracker(event_s)).result(); }

void RecoveryTracker::add(const TelemetryRow& r) {
  if (r.t < event_s_) return;
  m_.max_abs_theta_rad = std::max(m_.max_abs_theta_rad, std::abs(r.true_theta));
  const bool up = std::abs(r.true_theta) < 0.02 && r.armed > 0.5;  // upright and armed
  back_.update(up, r.t - event_s_);
}

RecoveryMetrics recovery_metrics(const TelemetryRows& rows, double release_s) { return fed(rows, RecoveryTracker(release_s)).result(); }

void DistanceTracker::add(const TelemetryRow& r) {
  if (!first_) distance_m_ += std::hypot(r.true_x - x_, r.true_y - y_);
  first_ = false;
  x_ = r.true_x;
  y_ = r.true_y;
}

double distance_travelled_m(const TelemetryRows& rows) { return fed(rows, DistanceTracker()).result(); }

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

void StepTracker::add(const TelemetryRow& r) {
  if (r.t < step_s_ - 1.0) return;
  t_.push_back(r.t);
  y_.push_back(signal_of(r, signal_, wheel_radius_m_));
}

StepResponse StepTracker::result(double target) const {
  const std::vector<double>& t = t_;
  const double step_s = step_s_;
  std::vector<double> y = y_;
  if (signal_ == StepSignal::true_v) {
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

StepResponse step_response(const TelemetryRows& rows, StepSignal signal, double wheel_radius_m, double step_s, double target) {
  return fed(rows, StepTracker(signal, wheel_radius_m, step_s)).result(target);
}

}  // namespace bb
