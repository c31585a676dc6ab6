// The run metrics of analysis/run_metrics.hpp on hand-made telemetry rows whose
// answers are known exactly: the documented thresholds (0.02 m, 0.02 rad) tested
// on both sides, "for good" meaning the last entry into the band, and the
// displacement and pitch maxima.
#include "balancebot/analysis/run_metrics.hpp"

#include <numbers>
#include <gtest/gtest.h>

#include <cmath>

namespace bb {
namespace {

TelemetryRow row(double t, double x, double theta, double armed = 1.0) {
  TelemetryRow r;
  r.t = t;
  r.true_x = x;
  r.true_y = 0.0;
  r.true_theta = theta;
  r.armed = armed;
  return r;
}

TEST(PushMetrics, ReturnTimeIsTheLastEntryIntoTheDocumentedBand) {
  // Before the push at t = 1 the robot stands at x0 = 0.5. After it: out to
  // x0 + 0.1, back to x0 + 0.019 (inside 0.02 m) at t = 2, out again to
  // x0 + 0.021 (just outside) at t = 2.5, back for good at t = 3.
  TelemetryRows rows;
  for (int k = 0; k < 10; ++k) rows.push_back(row(0.1 * k, 0.5, 0.0));
  rows.push_back(row(1.0, 0.55, 0.3));
  rows.push_back(row(1.5, 0.6, -0.1));
  rows.push_back(row(2.0, 0.519, 0.0));
  rows.push_back(row(2.5, 0.521, 0.0));
  rows.push_back(row(3.0, 0.5195, 0.0195));
  rows.push_back(row(3.5, 0.5, -0.0199));
  const PushMetrics m = push_metrics(rows, 1.0);
  ASSERT_TRUE(m.have_x0);
  ASSERT_TRUE(m.return_time_s.has_value());
  EXPECT_NEAR(*m.return_time_s, 2.0, 1e-12);
  EXPECT_NEAR(m.max_displacement_m, 0.1, 1e-12);
  EXPECT_NEAR(m.max_abs_theta_rad, 0.3, 1e-12);
  // Just outside the pitch band at the end: not back.
  rows.push_back(row(4.0, 0.5, 0.0201));
  EXPECT_FALSE(push_metrics(rows, 1.0).return_time_s.has_value());
  // Just outside the position band at the end: not back either.
  rows.back() = row(4.0, 0.5201, 0.0);
  EXPECT_FALSE(push_metrics(rows, 1.0).return_time_s.has_value());
  rows.back() = row(4.0, 0.5199, 0.0);
  EXPECT_NEAR(*push_metrics(rows, 1.0).return_time_s, 2.0, 1e-12);
}

TEST(RecoveryMetrics, UprightTimeNeedsTheBandAndArmed) {
  TelemetryRows rows;
  rows.push_back(row(0.0, 0.0, 0.3));
  rows.push_back(row(0.5, 0.0, 0.0199, 0.0));  // in the band but disarmed
  rows.push_back(row(1.0, 0.0, 0.0199));
  rows.push_back(row(1.5, 0.0, -0.0199));
  const RecoveryMetrics m = recovery_metrics(rows, 0.0);
  ASSERT_TRUE(m.upright_time_s.has_value());
  EXPECT_NEAR(*m.upright_time_s, 1.0, 1e-12);
  EXPECT_NEAR(m.max_abs_theta_rad, 0.3, 1e-12);
  rows.push_back(row(2.0, 0.0, 0.0201));
  EXPECT_FALSE(recovery_metrics(rows, 0.0).upright_time_s.has_value());
}

TEST(HoldMetrics, DisplacementFromTheOriginAfterTheStart) {
  TelemetryRows rows;
  rows.push_back(row(0.0, 5.0, 0.5));  // before from_s: ignored
  TelemetryRow a = row(1.0, 0.03, 0.01);
  a.true_y = 0.04;  // 0.05 m from the origin
  rows.push_back(a);
  rows.push_back(row(2.0, -0.01, -0.02));
  const HoldMetrics m = hold_metrics(rows, 1.0);
  EXPECT_NEAR(m.max_displacement_m, 0.05, 1e-12);
  EXPECT_NEAR(m.rms_displacement_m, std::sqrt((0.05 * 0.05 + 0.01 * 0.01) / 2), 1e-12);
  EXPECT_NEAR(m.max_abs_theta_rad, 0.02, 1e-12);
  EXPECT_NEAR(distance_travelled_m(rows), std::hypot(4.97, 0.04) + std::hypot(0.04, 0.04), 1e-12);
}

TEST(StepMetrics, SpeedIsTheMeanOverTheLastTenthOfASecond) {
  // 100 Hz rows, a first-order speed step of 0.3 m/s at t = 2 s (tau 0.2 s),
  // r = 0.04 m. A 30 Hz ripple of 10 mm/s (past the 2 % band of 6 mm/s) makes
  // three whole periods in each 0.1 s, so the speed over 0.1 s is the clean
  // one's exactly; a 1 Hz wobble of the same size is a change of speed and
  // keeps the band from holding while it lasts.
  constexpr double r = 0.04, step_s = 2.0;
  auto rows_with = [&](double ripple_hz, double wobble_until_s) {
    TelemetryRows rows;
    for (int k = 0; k <= 1000; ++k) {
      TelemetryRow row;
      row.t = 0.01 * k;
      double v = row.t < step_s ? 0.0 : 0.3 * (1.0 - std::exp(-(row.t - step_s) / 0.2));
      if (ripple_hz > 0.0) v += 0.01 * std::sin(2.0 * std::numbers::pi * ripple_hz * row.t);
      if (row.t >= 1.0 && row.t < wobble_until_s) v += 0.01 * std::sin(2.0 * std::numbers::pi * 1.0 * row.t);
      row.true_phi_dot = v / r;
      rows.push_back(row);
    }
    return rows;
  };
  const StepResponse clean = step_response(rows_with(0.0, 0.0), StepSignal::true_v, r, step_s, 0.3);
  const StepResponse rippled = step_response(rows_with(30.0, 0.0), StepSignal::true_v, r, step_s, 0.3);
  ASSERT_TRUE(clean.info.settling_time_s.has_value());
  ASSERT_TRUE(rippled.info.settling_time_s.has_value());
  EXPECT_NEAR(*rippled.info.settling_time_s, *clean.info.settling_time_s, 1e-9);
  EXPECT_NEAR(rippled.final_value, clean.final_value, 1e-9);
  // The mean lags the speed by about half its window: the first-order step
  // reaches 2 % at tau ln 50 = 0.78 s, its mean over 0.1 s about 0.05 s later.
  EXPECT_GT(*clean.info.settling_time_s, 0.2 * std::log(50.0));
  EXPECT_LT(*clean.info.settling_time_s, 0.2 * std::log(50.0) + 0.1);
  // A wobble at 1 Hz until t = 6.5 s: out of the band until about then.
  const StepResponse wobbly = step_response(rows_with(0.0, 6.5), StepSignal::true_v, r, step_s, 0.3);
  ASSERT_TRUE(wobbly.info.settling_time_s.has_value());
  EXPECT_GT(*wobbly.info.settling_time_s, 4.0);
}

}  // namespace
}  // namespace bb
