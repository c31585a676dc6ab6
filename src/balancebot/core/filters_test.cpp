#include "balancebot/core/filters.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>

namespace bb {
namespace {

TEST(FirstOrderLowpass, StepMatchesAnalyticExponentialAtEverySample) {
  // 1/(tau s + 1), unit step: y(t) = 1 - exp(-t/tau); sample k holds t = (k + 1) dt.
  const double dt = 0.01, tau = 0.05;
  DiscreteFilter f = first_order_lowpass(dt, tau);
  for (int k = 0; k < 100; ++k) {
    const double y = f.march(1.0);
    EXPECT_NEAR(y, 1.0 - std::exp(-(k + 1) * dt / tau), 1e-12) << k;
  }
  EXPECT_NEAR(f.dc_gain(), 1.0, 1e-12);
}

TEST(FirstOrderLowpass, CutoffIsTheMinus3dBFrequency) {
  // tau = 1/(2 pi fc): at 5 Hz, tau = 0.0318 s; the pole is exp(-dt/tau).
  const double dt = 0.01, fc = 5.0;
  const DiscreteFilter f = first_order_lowpass_cutoff(dt, fc);
  EXPECT_NEAR(-f.den()[1], std::exp(-dt * 2.0 * std::numbers::pi * fc), 1e-12);
}

TEST(FirstOrderHighpass, IsTheComplementOfTheLowpass) {
  const double dt = 0.01, tau = 0.2;
  DiscreteFilter lp = first_order_lowpass(dt, tau);
  DiscreteFilter hp = first_order_highpass(dt, tau);
  for (int k = 0; k < 200; ++k) {
    const double u = std::sin(0.37 * k) + 0.2 * k;
    EXPECT_NEAR(lp.march(u) + hp.march(u), u, 1e-9) << k;
  }
}

TEST(FirstOrderLowpass, RefusesBadSpecifications) {
  EXPECT_THROW(first_order_lowpass(0.01, 0.0), std::invalid_argument);
  EXPECT_THROW(first_order_lowpass(0.01, -1.0), std::invalid_argument);
  EXPECT_THROW(first_order_lowpass(0.0, 0.1), std::invalid_argument);
  EXPECT_THROW(first_order_lowpass(0.01, std::nan("")), std::invalid_argument);
  EXPECT_THROW(first_order_lowpass_cutoff(0.01, 0.0), std::invalid_argument);
}

TEST(Tustin, IntegratorIsTheTrapezoidRule) {
  // 1/s -> (T/2) (z + 1)/(z - 1); a unit step integrates to y[k] = (k + 1/2) T.
  const double dt = 0.01;
  DiscreteFilter f = tustin({{1.0}, {1.0, 0.0}}, dt);
  ASSERT_EQ(f.order(), 1);
  EXPECT_NEAR(f.num()[0], dt / 2, 1e-15);
  EXPECT_NEAR(f.num()[1], dt / 2, 1e-15);
  EXPECT_NEAR(f.den()[1], -1.0, 1e-15);
  for (int k = 0; k < 50; ++k) EXPECT_NEAR(f.march(1.0), (k + 0.5) * dt, 1e-12);
}

TEST(Tustin, PrewarpMatchesTheContinuousResponseAtTheWarpFrequency) {
  // Second-order low-pass w0^2 / (s^2 + 2 zeta w0 s + w0^2) at w0 = 2 pi 10 Hz, dt = 0.01:
  // with pre-warping at w0, |H(e^{j w0 dt})| equals the continuous |H(j w0)| = 1/(2 zeta).
  const double dt = 0.01, w0 = 2 * std::numbers::pi * 10.0, zeta = 0.3;
  const TransferFunction ct{{w0 * w0}, {1.0, 2 * zeta * w0, w0 * w0}};
  const DiscreteFilter warped = tustin(ct, dt, w0);
  const DiscreteFilter plain = tustin(ct, dt);
  const std::complex<double> z = std::exp(std::complex<double>(0.0, w0 * dt));
  auto mag = [&](const DiscreteFilter& f) { return std::abs(poly_eval(f.num(), z) / poly_eval(f.den(), z)); };
  EXPECT_NEAR(mag(warped), 1.0 / (2 * zeta), 1e-9);
  EXPECT_GT(std::abs(mag(plain) - 1.0 / (2 * zeta)), 0.02);  // without pre-warping the peak moves
  EXPECT_NEAR(warped.dc_gain(), 1.0, 1e-12);
}

TEST(Tustin, RefusesImproperOrOversizedOrBadWarp) {
  EXPECT_THROW(tustin({{1.0, 0.0}, {1.0}}, 0.01), std::invalid_argument);             // s: not proper
  EXPECT_THROW(tustin({{1.0}, {1, 1, 1, 1, 1, 1}}, 0.01), std::invalid_argument);      // order 5
  EXPECT_THROW(tustin({{1.0}, {1.0, 1.0}}, 0.01, 400.0), std::invalid_argument);      // w dt > pi
  EXPECT_THROW(tustin({{1.0}, {1.0, 1.0}}, 0.01, -1.0), std::invalid_argument);
}

TEST(DiscreteFilter, RefusesNonCausalOrNonFinite) {
  const double num[] = {1.0, 2.0, 3.0};
  const double den[] = {1.0, 0.5};
  EXPECT_THROW(DiscreteFilter(num, den, 0.01), std::invalid_argument);
  const double bad[] = {std::nan(""), 1.0};
  EXPECT_THROW(DiscreteFilter(bad, den, 0.01), std::invalid_argument);
  const double zero_lead[] = {0.0, 1.0};
  EXPECT_THROW(DiscreteFilter(den, zero_lead, 0.01), std::invalid_argument);
}

TEST(Pid, StepResponseMatchesTheForwardEulerCoefficients) {
  // MATLAB pid(Kp,Ki,Kd,Tf,Ts), forward Euler, unit step error from k = 0:
  //   y[k] = Kp + Ki Ts k + (Kd/Tf) (1 - Ts/Tf)^k.
  // Table I's D1 with Tf = 0.02, Ts = 0.01: y[0] = 3 + 0 + 2.5 = 5.5, y[1] = 3 + 0.14 + 1.25 = 4.39.
  const PidGains s{3.0, 14.0, 0.05, 0.02};
  const double ts = 0.01;
  Pid pid(s, ts);
  DiscreteFilter f = pid_filter(s, ts);
  for (int k = 0; k < 60; ++k) {
    const double expected = s.kp + s.ki * ts * k + s.kd / s.tf_s * std::pow(1.0 - ts / s.tf_s, k);
    EXPECT_NEAR(pid.march(1.0), expected, 1e-12) << k;
    EXPECT_NEAR(f.march(1.0), expected, 1e-9) << k;
  }
}

TEST(Pid, ParallelFormEqualsTheTransferFunctionForAnyInput) {
  const PidGains s{0.7, 2.0, 0.03, 0.013};
  const double ts = 0.01;
  Pid pid(s, ts);
  const DiscreteTf tf = pid.transfer_function();
  DiscreteFilter f(tf.num, tf.den, ts);
  for (int k = 0; k < 500; ++k) {
    const double e = std::sin(0.05 * k) + 0.3 * std::cos(0.9 * k);
    EXPECT_NEAR(pid.march(e), f.march(e), 1e-9) << k;
  }
}

TEST(Pid, RefusesDerivativeFilterFasterThanHalfThePeriod) {
  EXPECT_THROW(Pid({1.0, 0.0, 0.1, 0.004}, 0.01), std::invalid_argument);
  EXPECT_NO_THROW(Pid({1.0, 0.0, 0.1, 0.005}, 0.01));
  EXPECT_THROW(Pid({std::nan(""), 0.0, 0.0, 0.02}, 0.01), std::invalid_argument);
}

TEST(Pid, SaturatesWithFlagAndFreezesIntegrationInTheSaturatedDirection) {
  // Pure integrator Ki = 10, Ts = 0.01: each step with e = 1 adds 0.1; limit 0.5.
  Pid pid({0.0, 10.0, 0.0, 0.02}, 0.01);
  pid.limiter().set_limits(-0.5, 0.5);
  double y = 0.0;
  for (int k = 0; k < 100; ++k) y = pid.march(1.0);
  EXPECT_DOUBLE_EQ(y, 0.5);
  EXPECT_EQ(pid.saturated(), 1);
  // Integration stopped once at the limit: I = 0.5 + at most one step, not 10.
  EXPECT_LE(pid.integral(), 0.6 + 1e-12);
  // Reversing the error leaves saturation at once (no windup to unwind).
  // I: 0.6 (clamped to 0.5, integrates down) -> 0.5 -> 0.4.
  pid.march(-1.0);
  pid.march(-1.0);
  y = pid.march(-1.0);
  EXPECT_NEAR(y, 0.4, 1e-12);
  EXPECT_EQ(pid.saturated(), 0);
}

TEST(Pid, WithoutAntiWindupTheTransferFunctionWouldWindUp) {
  // Invariant check of the test above: the same input through the unsaturated
  // parallel form gives an integral of 100 * 0.1 = 10.
  Pid pid({0.0, 10.0, 0.0, 0.02}, 0.01);
  for (int k = 0; k < 100; ++k) pid.march(1.0);
  EXPECT_NEAR(pid.integral(), 10.0, 1e-9);
}

TEST(SoftStart, RampsTheLimitsLinearlyAfterReset) {
  // Gain-1 filter, limits +-1, soft start 0.1 s at dt = 0.01 -> 10 steps: limit k/10.
  DiscreteFilter f;
  f.limiter().set_limits(-1.0, 1.0);
  f.limiter().set_soft_start(0.1, 0.01);
  for (int k = 0; k < 10; ++k) EXPECT_NEAR(f.march(5.0), k / 10.0, 1e-12) << k;
  EXPECT_DOUBLE_EQ(f.march(5.0), 1.0);
  EXPECT_EQ(f.saturated(), 1);
  f.reset();
  EXPECT_DOUBLE_EQ(f.march(5.0), 0.0);
  EXPECT_NEAR(f.march(-5.0), -0.1, 1e-12);
}

TEST(SoftStart, NeedsLimitsAndANonNegativeTime) {
  DiscreteFilter f;
  EXPECT_THROW(f.limiter().set_soft_start(0.5, 0.01), std::invalid_argument);
  f.limiter().set_limits(-1, 1);
  EXPECT_THROW(f.limiter().set_soft_start(-0.5, 0.01), std::invalid_argument);
  EXPECT_THROW(f.limiter().set_limits(1, -1), std::invalid_argument);
}

TEST(DiscreteFilter, ResetClearsStateAndPrefillHoldsSteadyState) {
  DiscreteFilter f = first_order_lowpass(0.01, 0.1);
  for (int k = 0; k < 10; ++k) f.march(1.0);
  f.reset();
  EXPECT_NEAR(f.march(0.0), 0.0, 1e-15);
  f.prefill(2.0, 2.0);
  EXPECT_NEAR(f.march(2.0), 2.0, 1e-12);
}

TEST(DiscreteFilter, SaturatedFilterDoesNotPassNaN) {
  DiscreteFilter f;
  f.limiter().set_limits(-1, 1);
  EXPECT_EQ(f.march(std::nan("")), 0.0);
}

}  // namespace
}  // namespace bb
