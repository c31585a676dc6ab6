#include "balancebot/analysis/step_metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace bb {
namespace {

TEST(StepMetrics, FirstOrderResponseHasAnalyticRiseAndSettlingTimes) {
  // y = 1 - exp(-t/tau): 10-90 % rise = tau ln 9 = 2.1972 tau; 2 % settling = tau ln 50 = 3.912 tau.
  const double tau = 0.2, dt = 1e-4;
  std::vector<double> t, y;
  for (double s = 0.0; s < 5.0; s += dt) {
    t.push_back(s);
    y.push_back(s < 1.0 ? 0.0 : 1.0 - std::exp(-(s - 1.0) / tau));
  }
  const StepMetrics m = step_metrics(t, y, 1.0, 1.0, 1e-3);
  EXPECT_NEAR(m.rise_time_s, tau * std::log(9.0), 1e-3);
  EXPECT_NEAR(m.settling_time_s, tau * std::log(50.0), 2e-3);
  EXPECT_NEAR(m.overshoot_pct, 0.0, 1e-9);
  EXPECT_NEAR(m.steady_state_error, 0.0, 1e-6);
}

TEST(StepMetrics, SecondOrderOvershootMatchesTheDampingFormula) {
  // Underdamped 2nd order, zeta = 0.5: overshoot = 100 exp(-pi zeta / sqrt(1 - zeta^2)) = 16.30 %.
  const double wn = 10.0, z = 0.5, wd = wn * std::sqrt(1 - z * z), dt = 1e-4;
  std::vector<double> t, y;
  for (double s = 0.0; s < 6.0; s += dt) {
    t.push_back(s);
    y.push_back(-2.0 * (1.0 - std::exp(-z * wn * s) * (std::cos(wd * s) + z / std::sqrt(1 - z * z) * std::sin(wd * s))));
  }
  const StepMetrics m = step_metrics(t, y, 0.0, -2.0, 1e-3);
  EXPECT_NEAR(m.overshoot_pct, 100.0 * std::exp(-std::numbers::pi * z / std::sqrt(1 - z * z)), 0.01);
  EXPECT_NEAR(m.peak, -2.0 * (1.0 + 0.1630), 1e-3);
  EXPECT_NEAR(m.peak_time_s, std::numbers::pi / wd, 1e-3);
}

TEST(StepMetrics, ReportsSteadyStateErrorAgainstTheTarget) {
  std::vector<double> t{0, 1, 2, 3, 4}, y{0, 0.5, 0.9, 0.97, 0.97};
  const StepMetrics m = step_metrics(t, y, 0.5, 1.0, 0.5);
  EXPECT_NEAR(m.steady_state_error, 0.03, 1e-12);
  EXPECT_THROW(step_metrics(t, y, 10.0, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace bb
