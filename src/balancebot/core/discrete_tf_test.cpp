#include "balancebot/core/discrete_tf.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <stdexcept>

namespace bb {
namespace {

// Table I D1: Kp = 3, Ki = 14, Kd = 0.05, Tf = 0.02 s at Ts = 0.01 s (Ts/Tf = 0.5).
// den = (z - 1)(z - 0.5) = z^2 - 1.5 z + 0.5
// num = 3 (z^2 - 1.5 z + 0.5) + 14*0.01 (z - 0.5) + (0.05/0.02)(z - 1)^2
//     = [3 + 2.5, -4.5 + 0.14 - 5, 1.5 - 0.07 + 2.5] = [5.5, -9.36, 3.93]
TEST(PidDiscreteTf, MatchesHandDerivedCoefficientsForTableID1) {
  const DiscreteTf h = pid_discrete_tf(PidGains{3.0, 14.0, 0.05, 0.02}, 0.01);
  ASSERT_EQ(h.num.size(), 3u);
  ASSERT_EQ(h.den.size(), 3u);
  EXPECT_NEAR(h.num[0], 5.5, 1e-12);
  EXPECT_NEAR(h.num[1], -9.36, 1e-12);
  EXPECT_NEAR(h.num[2], 3.93, 1e-12);
  EXPECT_NEAR(h.den[0], 1.0, 1e-15);
  EXPECT_NEAR(h.den[1], -1.5, 1e-12);
  EXPECT_NEAR(h.den[2], 0.5, 1e-12);
  EXPECT_EQ(h.dt_s, 0.01);
}

// The parallel form Kp + Ki Ts/(z-1) + Kd/(Tf + Ts/(z-1)) evaluated directly.
std::complex<double> parallel_form(const PidGains& g, double ts, std::complex<double> z) {
  return g.kp + g.ki * ts / (z - 1.0) + g.kd / (g.tf_s + ts / (z - 1.0));
}

TEST(PidDiscreteTf, EvaluatesToTheParallelFormAnywhereInZ) {
  const PidGains g{0.005, 0.0003, 0.003, 0.02};  // Table I D2
  const double ts = 0.01;
  const DiscreteTf h = pid_discrete_tf(g, ts);
  for (const std::complex<double> z : {std::complex<double>(0.3, 0.7), std::complex<double>(-0.9, 0.1), std::complex<double>(2.0, -1.0),
                                       std::polar(1.0, 0.37)}) {
    const auto want = parallel_form(g, ts, z);
    EXPECT_NEAR(std::abs(evaluate(h, z) - want), 0.0, 1e-12 * std::abs(want)) << z;
  }
  const double w = 12.0;  // rad/s
  EXPECT_NEAR(std::abs(frequency_response(h, w) - parallel_form(g, ts, std::polar(1.0, w * ts))), 0.0, 1e-12);
}

TEST(PidDiscreteTf, DropsTermsWithZeroGain) {
  const double ts = 0.01;
  // Pure P: Kp / 1.
  DiscreteTf p = pid_discrete_tf(PidGains{2.0, 0.0, 0.0, 0.02}, ts);
  EXPECT_EQ(p.num, (Polynomial{2.0}));
  EXPECT_EQ(p.den, (Polynomial{1.0}));
  // PI: Kp + Ki Ts/(z-1) = (2 z - 2 + 0.05) / (z - 1) with Ki = 5.
  DiscreteTf pi = pid_discrete_tf(PidGains{2.0, 5.0, 0.0, 0.02}, ts);
  ASSERT_EQ(pi.num.size(), 2u);
  EXPECT_NEAR(pi.num[0], 2.0, 1e-15);
  EXPECT_NEAR(pi.num[1], -1.95, 1e-15);
  EXPECT_EQ(pi.den, (Polynomial{1.0, -1.0}));
  // PD: Kp + (Kd/Tf)(z-1)/(z - 0.5) = ((2 + 2.5) z - 1 - 2.5) / (z - 0.5) with Kd = 0.05.
  DiscreteTf pd = pid_discrete_tf(PidGains{2.0, 0.0, 0.05, 0.02}, ts);
  ASSERT_EQ(pd.num.size(), 2u);
  EXPECT_NEAR(pd.num[0], 4.5, 1e-12);
  EXPECT_NEAR(pd.num[1], -3.5, 1e-12);
  EXPECT_NEAR(pd.den[1], -0.5, 1e-15);
  for (const auto& [g, h] : {std::pair{PidGains{2.0, 5.0, 0.0, 0.02}, pi}, std::pair{PidGains{2.0, 0.0, 0.05, 0.02}, pd}}) {
    const std::complex<double> z(0.2, 0.4);
    EXPECT_NEAR(std::abs(evaluate(h, z) - parallel_form(g, ts, z)), 0.0, 1e-12);
  }
}

TEST(PidDiscreteTf, FilterPoleIsOneMinusTsOverTf) {
  const DiscreteTf h = pid_discrete_tf(PidGains{1.0, 1.0, 1.0, 0.04}, 0.01);
  // den = (z - 1)(z - 0.75): roots 1 and 0.75.
  EXPECT_NEAR(poly_eval(h.den, 0.75).real(), 0.0, 1e-15);
  EXPECT_NEAR(poly_eval(h.den, 1.0).real(), 0.0, 1e-15);
}

TEST(PidDiscreteTf, TfAtHalfTsIsAcceptedBelowIsRefused) {
  EXPECT_NO_THROW(pid_discrete_tf(PidGains{1.0, 0.0, 0.1, 0.005}, 0.01));
  EXPECT_THROW(pid_discrete_tf(PidGains{1.0, 0.0, 0.1, 0.0049}, 0.01), std::invalid_argument);
  EXPECT_THROW(pid_discrete_tf(PidGains{1.0, 0.0, 0.1, 0.0}, 0.01), std::invalid_argument);
}

TEST(PidDiscreteTf, RefusesNonFiniteInput) {
  const double nan = std::nan("");
  const double inf = INFINITY;
  EXPECT_THROW(pid_discrete_tf(PidGains{nan, 0.0, 0.0, 0.02}, 0.01), std::invalid_argument);
  EXPECT_THROW(pid_discrete_tf(PidGains{1.0, inf, 0.0, 0.02}, 0.01), std::invalid_argument);
  EXPECT_THROW(pid_discrete_tf(PidGains{1.0, 0.0, nan, 0.02}, 0.01), std::invalid_argument);
  EXPECT_THROW(pid_discrete_tf(PidGains{1.0, 0.0, 0.0, inf}, 0.01), std::invalid_argument);
  EXPECT_THROW(pid_discrete_tf(PidGains{1.0, 0.0, 0.0, 0.02}, nan), std::invalid_argument);
  EXPECT_THROW(pid_discrete_tf(PidGains{1.0, 0.0, 0.0, 0.02}, 0.0), std::invalid_argument);
}

TEST(PidDiscreteTf, DifferenceEquationMatchesForwardEulerRecursion) {
  // Forward-Euler PID in the time domain for a unit step e[k] = 1, k >= 0:
  //   integral:   I[k+1] = I[k] + Ki Ts e[k]                      (Ki Ts / (z - 1))
  //   derivative: Tf D[k+1] = (Tf - Ts) D[k] + Kd (e[k+1] - e[k])  (Kd (z-1) / (Tf z + Ts - Tf))
  //   u[k] = Kp e[k] + I[k] + D[k]
  const PidGains g{3.0, 14.0, 0.05, 0.02};
  const double ts = 0.01;
  const DiscreteTf h = pid_discrete_tf(g, ts);
  ASSERT_EQ(h.num.size(), 3u);
  ASSERT_EQ(h.den.size(), 3u);
  double integ = 0.0, deriv = 0.0, e_prev = 0.0;
  std::array<double, 3> e_hist{0.0, 0.0, 0.0};  // e[k], e[k-1], e[k-2]
  std::array<double, 2> y_hist{0.0, 0.0};       // y[k-1], y[k-2]
  for (int k = 0; k < 50; ++k) {
    const double e = 1.0;
    deriv = ((g.tf_s - ts) * deriv + g.kd * (e - e_prev)) / g.tf_s;
    const double y_ref = g.kp * e + integ + deriv;
    integ += g.ki * ts * e;
    e_prev = e;
    e_hist = {e, e_hist[0], e_hist[1]};
    const double y = h.num[0] * e_hist[0] + h.num[1] * e_hist[1] + h.num[2] * e_hist[2] - h.den[1] * y_hist[0] - h.den[2] * y_hist[1];
    y_hist = {y, y_hist[0]};
    EXPECT_NEAR(y, y_ref, 1e-10) << k;
  }
}

TEST(DiscreteTf, SeriesAndDcGain) {
  const DiscreteTf a{{1.0}, {1.0, -0.5}, 0.01};   // 1/(z - 0.5): dc 2
  const DiscreteTf b{{3.0, 0.0}, {1.0, 0.0}, 0.01};  // 3z/z: dc 3
  const DiscreteTf ab = series(a, b);
  EXPECT_NEAR(dc_gain(ab), 6.0, 1e-12);
  EXPECT_THROW(series(a, DiscreteTf{{1.0}, {1.0}, 0.02}), std::invalid_argument);
  EXPECT_EQ(dc_gain(DiscreteTf{{1.0}, {1.0, -1.0}, 0.01}), INFINITY);
}

}  // namespace
}  // namespace bb
