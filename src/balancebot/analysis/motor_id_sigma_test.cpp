// Motor identification's standard errors against the true spread (issue 16):
// over many bench logs that differ only in their measurement noise (seeded), the
// standard deviation of the estimates of K and b must match the standard error
// identify_motor reports for each, within the sampling error of a standard
// deviation from that many runs. An ordinary (unweighted) least-squares fit, or
// a covariance not scaled by the data's errors, reports errors thousands of
// times too large (or small) and fails here.
#include "balancebot/analysis/motor_id.hpp"
#include "balancebot/analysis/test_spread.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <tuple>

namespace bb {
namespace {

constexpr double kSigmaCpr = 979.62;

struct Motor {
  double R = 6.1, K = 0.278, b = 2.82e-5, I = 0.0012, V = 12.0;
};

/// A bench log in closed form: each constant-duty segment is the exact first-order
/// response omega(t) = w_ss + (w_0 - w_ss) e^(-t/tau), tau = I / (b + K^2/R),
/// w_ss = K u V / (K^2 + R b), its angle integrated analytically; the current
/// (u V - K omega) / R. Gaussian noise on the logged current and battery voltage only.
MotorLog closed_form_log(const Motor& m, const std::vector<std::pair<double, double>>& schedule, double dt, double sigma_i,
                         double sigma_v, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  MotorLog log;
  log.source = "closed-form";
  const double tau = m.I / (m.b + m.K * m.K / m.R);
  double w0 = 0.0, th0 = 0.0, t = 0.0;
  int line = 2;
  for (const auto& [u, dur] : schedule) {
    const double wss = m.K * u * m.V / (m.K * m.K + m.R * m.b);
    const int n = static_cast<int>(std::lround(dur / dt));
    for (int k = 0; k < n; ++k) {
      const double s = k * dt;
      const double e = std::exp(-s / tau);
      const double w = wss + (w0 - wss) * e;
      const double th = th0 + wss * s + (w0 - wss) * tau * (1.0 - e);
      log.t_s.push_back(t + s);
      log.duty.push_back(u);
      log.voltage_v.push_back(m.V + sigma_v * nd(rng));
      log.current_a.push_back((u * m.V - m.K * w) / m.R + sigma_i * nd(rng));
      log.encoder_counts.push_back(std::floor(th * kSigmaCpr / (2 * std::numbers::pi)));
      log.line.push_back(line++);
    }
    const double T = n * dt;
    const double e = std::exp(-T / tau);
    th0 += wss * T + (w0 - wss) * tau * (1.0 - e);
    w0 = wss + (w0 - wss) * e;
    t += T;
  }
  return log;
}

TEST(MotorIdUncertainty, ReportedStandardErrorsMatchTheScatterOverSeededRuns) {
  const Motor m;
  std::vector<std::pair<double, double>> schedule = {{0.0, 0.5}};
  for (double u : {0.3, 0.6, 0.9, -0.4, -0.8, 0.45}) schedule.push_back({u, 3.0});
  MotorIdOptions o;
  o.resistance_ohm = m.R;
  o.nominal_voltage_v = m.V;
  const int runs = 40;
  std::vector<MeasuredValue> K, b;
  for (int seed = 1; seed <= runs; ++seed) {
    const MotorIdResult r = identify_motor(closed_form_log(m, schedule, 0.01, 0.003, 0.03, static_cast<unsigned>(seed)), o);
    ASSERT_EQ(r.levels, 6u);
    K.push_back(r.K);
    b.push_back(r.b);
  }
  // The sample standard deviation of n runs has a relative standard error of
  // 1/sqrt(2 (n - 1)) = 11 % for n = 40; the reported error may also be scaled up
  // by sqrt(chi^2/dof) in some runs (5 degrees of freedom). Accept a ratio within
  // [0.6, 1.7], about 4 sampling errors either way.
  for (const auto& [name, v, truth] : {std::tuple{"K", K, m.K}, std::tuple{"b", b, m.b}}) {
    const Spread s = spread(v);
    const double ratio = s.mean_reported / s.sd;
    EXPECT_GT(ratio, 0.6) << name << ": reported " << s.mean_reported << ", scatter " << s.sd;
    EXPECT_LT(ratio, 1.7) << name << ": reported " << s.mean_reported << ", scatter " << s.sd;
    // And the estimates are centred on the truth within a few standard errors of the mean
    // (plus the encoder quantisation's systematic part, far smaller).
    EXPECT_LT(std::abs(s.mean - truth), 5.0 * s.sd / std::sqrt(static_cast<double>(runs)) + 2e-3 * truth)
        << name << ": mean " << s.mean << ", truth " << truth;
  }
}

}  // namespace
}  // namespace bb
