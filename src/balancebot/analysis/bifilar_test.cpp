#include "balancebot/analysis/bifilar.hpp"

#include "balancebot/model/bifilar_pendulum.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace bb {
namespace {

TEST(Bifilar, SmallAngleFormula) {
  // m = 1.062 kg, g = 9.81, d = 0.15 m, L = 1.0 m, T = 2.0 s:
  // I = 1.062 * 9.81 * 0.0225 * 4 / (16 pi^2 * 1.0) = 0.937640 / 157.9137 = 5.93767e-3 kg m^2.
  const BifilarGeometry g{1.062, 1.0, 0.15, 9.81};
  EXPECT_NEAR(bifilar_inertia(g, 2.0), 5.93767e-3, 1e-8);
  // Inverting: the small-angle period of a given inertia, T0 = 2 pi sqrt(4 L I / (m g d^2)).
  const double I = 0.00376;
  const double T0 = 2 * std::numbers::pi * std::sqrt(4 * 1.0 * I / (1.062 * 9.81 * 0.0225));
  EXPECT_NEAR(bifilar_inertia(g, T0), I, 1e-15);
  EXPECT_THROW(bifilar_inertia(BifilarGeometry{-1.0, 1.0, 0.15, 9.81}, 2.0), std::invalid_argument);
  EXPECT_THROW(bifilar_inertia(g, 0.0), std::invalid_argument);
}

TEST(Bifilar, LargeAmplitudeCorrectionMatchesSeries) {
  // T / T0 = 1 + psi0^2/16 + 11 psi0^4/3072 + O(psi0^6).
  for (double a : {0.05, 0.2, 0.4}) {
    const double series = 1 + a * a / 16 + 11 * std::pow(a, 4) / 3072;
    EXPECT_NEAR(2.0 / small_amplitude_period(2.0, a), series, 2e-4 * std::pow(a, 6) / 0.004 + 1e-12) << a;
  }
  EXPECT_DOUBLE_EQ(small_amplitude_period(2.0, 0.0), 2.0);
  EXPECT_THROW(small_amplitude_period(2.0, 4.0), std::invalid_argument);
}

TEST(Bifilar, ExactPeriodInversion) {
  // At small amplitude the exact model's period is the formula's T0.
  const BifilarPendulum p{1.062, 0.00376, 0.8, 0.15, 9.81, 0.0};
  const BifilarGeometry g{1.062, 0.8, 0.15, 9.81};
  const double T0 = 2 * std::numbers::pi * std::sqrt(4 * 0.8 * 0.00376 / (1.062 * 9.81 * 0.0225));
  EXPECT_NEAR(bifilar_exact_period(p, 1e-3) / T0, 1.0, 1e-6);
  // At 0.5 rad it is close to the simple pendulum's (2/pi) K(sin 0.25) T0, and
  // inverting it gives back the inertia.
  const double T = bifilar_exact_period(p, 0.5);
  EXPECT_NEAR(T / (T0 * 2 / std::numbers::pi * std::comp_ellint_1(std::sin(0.25))), 1.0, 2e-3);
  EXPECT_NEAR(bifilar_inertia_exact(g, T, 0.5) / 0.00376, 1.0, 1e-9);
  EXPECT_DOUBLE_EQ(bifilar_inertia_exact(g, 2.0, 0.0), bifilar_inertia(g, 2.0));
}

TEST(Bifilar, NonlinearOdeSmallAngleFrequency) {
  // At small amplitude the ODE's stiffness is m g r^2 / L: check it by finite difference.
  const BifilarPendulum p{1.062, 0.00376, 1.0, 0.15, 9.81, 0.0};
  const double h = 1e-6;
  const double k = -(bifilar_acceleration(p, h, 0.0) - bifilar_acceleration(p, -h, 0.0)) / (2 * h) * p.inertia_kgm2;
  EXPECT_NEAR(k, 1.062 * 9.81 * 0.075 * 0.075 / 1.0, 1e-9);
}

struct TraceCase {
  double amplitude_rad;
  double damping;
  double noise;
  double bias;
};

class BifilarTrace : public ::testing::TestWithParam<TraceCase> {};

TEST_P(BifilarTrace, RecoversInertiaFromNoisyNonlinearTrace) {
  const TraceCase tc = GetParam();
  const BifilarPendulum p{1.062, 0.00376, 0.8, 0.15, 9.81, tc.damping};
  const double dt = 0.01;
  std::vector<double> rate = bifilar_rate_trace(p, tc.amplitude_rad, 60.0, dt);
  std::mt19937 rng(3);
  std::normal_distribution<double> nd(0.0, 1.0);
  std::vector<double> t(rate.size());
  for (std::size_t k = 0; k < rate.size(); ++k) {
    t[k] = static_cast<double>(k) * dt;
    rate[k] += tc.bias + tc.noise * nd(rng);
  }
  const BifilarTraceFit f = fit_bifilar_trace(t, rate);
  const BifilarGeometry geo{p.mass_kg, p.string_length_m, p.separation_m, 9.81};
  const Estimate I = bifilar_inertia(geo, f.period_s);
  EXPECT_NEAR(I.value / p.inertia_kgm2, 1.0, 0.005) << "amplitude " << tc.amplitude_rad;
  // Inverting the exact model removes what the simple-pendulum correction leaves.
  const Estimate Ix = bifilar_inertia_exact(geo, f);
  EXPECT_NEAR(Ix.value / p.inertia_kgm2, 1.0, 5e-4) << "amplitude " << tc.amplitude_rad;
  EXPECT_LE(std::abs(Ix.value / p.inertia_kgm2 - 1.0), std::abs(I.value / p.inertia_kgm2 - 1.0) + 1e-4);
  EXPECT_NEAR(f.gyro_bias_radps, tc.bias, 5e-4 + 5 * tc.noise / std::sqrt(static_cast<double>(rate.size())));
  // The first full cycle is centred ~0.75 T after release: the damping has taken
  // ~exp(-2 pi zeta 0.75) off the amplitude by then.
  EXPECT_NEAR(f.first_amplitude_rad, tc.amplitude_rad * std::exp(-2 * std::numbers::pi * tc.damping * 0.75),
              0.02 * tc.amplitude_rad + 0.01);
  EXPECT_NEAR(f.damping_ratio, tc.damping, 0.3 * tc.damping + 2e-3);
  EXPECT_GE(f.cycles, 5);
  // Without the amplitude correction the large swings would be off by ~psi0^2/8 on I.
  if (tc.amplitude_rad >= 0.4) {
    const double naive = bifilar_inertia(BifilarGeometry{p.mass_kg, p.string_length_m, p.separation_m, 9.81},
                                         f.measured_period_s.value);
    EXPECT_GT(naive / p.inertia_kgm2 - 1.0, 0.015);
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, BifilarTrace,
                         ::testing::Values(TraceCase{0.1, 0.0, 0.0, 0.0}, TraceCase{0.5, 0.0, 0.002, 0.01},
                                           TraceCase{0.35, 0.01, 0.005, -0.02}, TraceCase{0.7, 0.005, 0.003, 0.0}),
                         [](const ::testing::TestParamInfo<TraceCase>& i) {
                           return "amplitude_mrad_" + std::to_string(static_cast<int>(i.param.amplitude_rad * 1000)) +
                                  "_case" + std::to_string(i.index);
                         });

TEST(Bifilar, TooFewCyclesIsRefused) {
  std::vector<double> t, g;
  // 1.5 cycles of a 2 s oscillation: three half cycles, one short of two full cycles.
  for (int k = 0; k < 300; ++k) t.push_back(k * 0.01), g.push_back(std::sin(std::numbers::pi * k * 0.01));
  try {
    (void)fit_bifilar_trace(t, g, "x.csv");
    FAIL();
  } catch (const MeasurementError& e) {
    EXPECT_NE(std::string(e.what()).find("x.csv: found"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bb
