// The run metrics of analysis/run_metrics.hpp on hand-made telemetry rows whose
// answers are known exactly: the documented thresholds (0.02 m, 0.02 rad) tested
// on both sides, "for good" meaning the last entry into the band, and the
// displacement and pitch maxima.
#include "balancebot/analysis/run_metrics.hpp"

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

}  // namespace
}  // namespace bb
