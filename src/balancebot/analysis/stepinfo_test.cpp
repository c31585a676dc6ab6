#include "balancebot/analysis/stepinfo.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace bb {
namespace {

// MATLAB documentation: stepinfo(tf([1 5 5], [1 1.65 5 6.5 2])) gives RiseTime 3.8456,
// SettlingTime 27.9762, Overshoot 7.4915, Peak 2.6873, PeakTime 8.0530 (steady state 5/2).
const TransferFunction kMatlabExample{{1, 5, 5}, {1, 1.65, 5, 6.5, 2}};

TEST(StepInfo, MatlabDocumentedExampleExactResponse) {
  // The exact response: rise, settling and peak agree with MATLAB to 1e-3; MATLAB's peak time and
  // overshoot are those of its sampled grid (the true maximum 2.68782 is at 8.0839 s, found by the
  // refinement here; checked independently with scipy.signal.step on a 1e-4 s grid).
  const StepInfo s = stepinfo(kMatlabExample);
  ASSERT_TRUE(s.rise_time_s && s.settling_time_s);
  EXPECT_NEAR(*s.rise_time_s, 3.8456, 1e-3 * 3.8456);
  EXPECT_NEAR(*s.settling_time_s, 27.9762, 1e-3 * 27.9762);
  EXPECT_NEAR(s.peak, 2.6873, 1e-3 * 2.6873);
  EXPECT_NEAR(s.peak, 2.68782, 1e-5);
  EXPECT_NEAR(s.peak_time_s, 8.0839, 1e-3);
  EXPECT_NEAR(s.overshoot_pct, 100.0 * (2.68782 / 2.5 - 1.0), 1e-3);
  EXPECT_NEAR(s.steady_state, 2.5, 1e-12);
}

TEST(StepInfo, MatlabDocumentedExample) {
  // On a 8.053/92 = 0.08753 s grid (MATLAB's step grid contains t = 8.053 s and its figures match
  // this spacing) with linear interpolation of the crossings, all five documented figures match.
  const StepInfo s = stepinfo(kMatlabExample, {}, 8.053 / 92.0);
  ASSERT_TRUE(s.rise_time_s && s.settling_time_s);
  EXPECT_NEAR(*s.rise_time_s, 3.8456, 1e-3 * 3.8456);
  EXPECT_NEAR(*s.settling_time_s, 27.9762, 1e-3 * 27.9762);
  EXPECT_NEAR(s.overshoot_pct, 7.4915, 1e-3 * 7.4915);
  EXPECT_NEAR(s.peak, 2.6873, 1e-3 * 2.6873);
  EXPECT_NEAR(s.peak_time_s, 8.0530, 1e-3 * 8.0530);
  EXPECT_NEAR(s.steady_state, 2.5, 1e-12);
  EXPECT_EQ(s.undershoot_pct, 0.0);
}

TEST(StepInfo, FirstOrderLagAnalytic) {
  // 1 / (tau s + 1): y = 1 - exp(-t / tau); rise = tau ln 9, 2 % settling = tau ln 50, no overshoot.
  const double tau = 0.5;
  const StepInfo s = stepinfo(TransferFunction{{1.0}, {tau, 1.0}});
  EXPECT_NEAR(*s.rise_time_s, tau * std::log(9.0), 1e-9);
  EXPECT_NEAR(*s.settling_time_s, tau * std::log(50.0), 1e-9);
  EXPECT_EQ(s.overshoot_pct, 0.0);
  EXPECT_NEAR(s.steady_state, 1.0, 1e-12);
}

TEST(StepInfo, SecondOrderUnderdampedAnalytic) {
  // wn^2 / (s^2 + 2 zeta wn s + wn^2): overshoot exp(-zeta pi / sqrt(1 - zeta^2)), peak at pi / wd.
  const double wn = 2.0, zeta = 0.3, wd = wn * std::sqrt(1 - zeta * zeta);
  const StepInfo s = stepinfo(TransferFunction{{wn * wn}, {1.0, 2 * zeta * wn, wn * wn}});
  const double os = std::exp(-zeta * std::numbers::pi / std::sqrt(1 - zeta * zeta));
  EXPECT_NEAR(s.overshoot_pct, 100.0 * os, 1e-7);
  EXPECT_NEAR(s.peak, 1.0 + os, 1e-9);
  EXPECT_NEAR(s.peak_time_s, std::numbers::pi / wd, 1e-6);
  ASSERT_TRUE(s.settling_min && s.settling_max);
  EXPECT_NEAR(*s.settling_max, 1.0 + os, 1e-9);
}

TEST(StepInfo, SampledDataInterpolatesCrossings) {
  // A ramp to 1 at t = 1 s, sampled every 0.1 s: 10 % at 0.1 s, 90 % at 0.9 s -> rise 0.8 s;
  // the 2 % band is entered at 0.98 s.
  std::vector<double> t, y;
  for (int k = 0; k <= 30; ++k) {
    t.push_back(0.1 * k);
    y.push_back(std::min(1.0, 0.1 * k));
  }
  const StepInfo s = stepinfo(t, y);
  EXPECT_NEAR(*s.rise_time_s, 0.8, 1e-12);
  EXPECT_NEAR(*s.settling_time_s, 0.98, 1e-12);
  EXPECT_EQ(s.overshoot_pct, 0.0);
  EXPECT_NEAR(s.peak, 1.0, 1e-15);
  EXPECT_NEAR(s.peak_time_s, 1.0, 1e-12);
}

TEST(StepInfo, SampledDataWithOvershootUndershootAndGivenFinalValue) {
  // y: 0, -0.1 (undershoot 10 %), 0.5, 1.3 (overshoot 30 %), 1.05, 0.99, 1.0; y_final = 1.
  const std::vector<double> t{0, 1, 2, 3, 4, 5, 6}, y{0, -0.1, 0.5, 1.3, 1.05, 0.99, 1.0};
  const StepInfo s = stepinfo(t, y, 1.0);
  EXPECT_NEAR(s.overshoot_pct, 30.0, 1e-12);
  EXPECT_NEAR(s.undershoot_pct, 10.0, 1e-12);
  EXPECT_NEAR(s.peak, 1.3, 1e-15);
  EXPECT_EQ(s.peak_time_s, 3.0);
  // 10 %: between t = 1 (-0.1) and 2 (0.5): 1 + 0.2/0.6; 90 %: between 2 (0.5) and 3 (1.3): 2 + 0.4/0.8.
  EXPECT_NEAR(*s.rise_time_s, (2.5) - (1.0 + 0.2 / 0.6), 1e-12);
  // Last outside the 2 % band: t = 4 (1.05); band edge 1.02 reached at 4 + 0.03/0.06.
  EXPECT_NEAR(*s.settling_time_s, 4.5, 1e-12);
  EXPECT_NEAR(*s.settling_min, 0.99, 1e-15);
  EXPECT_NEAR(*s.settling_max, 1.3, 1e-15);
}

TEST(StepInfo, NegativeStepAndInitialValue) {
  // From 2 down to 1: the same shape as a unit step, mirrored.
  std::vector<double> t, y;
  for (int k = 0; k <= 400; ++k) {
    t.push_back(0.01 * k);
    y.push_back(2.0 - (1.0 - std::exp(-t.back())));
  }
  const StepInfo s = stepinfo(t, y, 1.0, 2.0);
  EXPECT_NEAR(*s.rise_time_s, std::log(9.0), 1e-4);
  EXPECT_NEAR(s.peak, 1.0 - std::exp(-4.0), 1e-12);  // max |y - y_init|
}

TEST(StepInfo, NotSettledAndNeverRisen) {
  const std::vector<double> t{0, 1, 2, 3}, y{0, 0.05, 0.05, 0.3};
  const StepInfo s = stepinfo(t, y, 1.0);
  EXPECT_FALSE(s.rise_time_s.has_value());
  EXPECT_FALSE(s.settling_time_s.has_value());
}

TEST(StepInfo, RefusesBadInput) {
  const std::vector<double> t{0, 1, 2}, y{0, 1, 1};
  EXPECT_THROW(stepinfo(std::vector<double>{0, 1}, y), std::invalid_argument);
  EXPECT_THROW(stepinfo(std::vector<double>{0, 1, 1}, y), std::invalid_argument);
  EXPECT_THROW(stepinfo(t, std::vector<double>{0, NAN, 1}), std::invalid_argument);
  EXPECT_THROW(stepinfo(t, y, 0.0), std::invalid_argument);
  EXPECT_THROW(stepinfo(TransferFunction{{1.0}, {1.0, -1.0}}), std::invalid_argument);   // unstable
  EXPECT_THROW(stepinfo(TransferFunction{{1.0}, {1.0, 0.0}}), std::invalid_argument);    // integrator
  EXPECT_THROW(stepinfo(TransferFunction{{1.0, 0.0, 0.0}, {1.0, 1.0}}), std::invalid_argument);  // improper
}

}  // namespace
}  // namespace bb
