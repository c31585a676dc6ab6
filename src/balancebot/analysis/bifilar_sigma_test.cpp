// The bifilar pendulum's standard errors (issue 16): the inertia's error is the
// period's propagated through I ~ T^2 (checked against a numerical derivative,
// not the formula), and the reported errors of the period and the inertia match
// the scatter of the estimates over seeded noisy traces.
#include "balancebot/analysis/bifilar.hpp"
#include "balancebot/analysis/test_spread.hpp"

#include "balancebot/model/bifilar_pendulum.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace bb {
namespace {

const BifilarGeometry kGeo{1.062, 0.8, 0.15, 9.81};

TEST(BifilarUncertainty, InertiaErrorIsThePeriodErrorPropagated) {
  // sigma_I = |dI/dT| sigma_T, dI/dT by central difference of bifilar_inertia itself.
  for (double T : {1.2, 2.0, 3.5}) {
    const double sT = 1e-3 * T;
    const double h = 1e-6 * T;
    const double dIdT = (bifilar_inertia(kGeo, T + h) - bifilar_inertia(kGeo, T - h)) / (2 * h);
    const MeasuredValue I = bifilar_inertia(kGeo, MeasuredValue{T, sT});
    EXPECT_DOUBLE_EQ(I.value, bifilar_inertia(kGeo, T));
    EXPECT_NEAR(I.std_error, std::abs(dIdT) * sT, 1e-6 * I.std_error) << "T " << T;
  }
}

/// The spread of f(0) ... f(n - 1).
template <class F>
Spread spread_over(int n, F&& f) {
  std::vector<MeasuredValue> v;
  for (int i = 0; i < n; ++i) v.push_back(f(i));
  return spread(v);
}

TEST(BifilarUncertainty, ReportedErrorsMatchTheScatterOverSeededTraces) {
  // One noise-free swing of the exact model (0.3 rad, light damping), 40 traces
  // with independent white gyro noise of 0.02 rad/s added.
  const BifilarPendulum p{kGeo.mass_kg, 0.00376, kGeo.string_length_m, kGeo.separation_m, kGeo.gravity_mps2, 0.003};
  const double dt = 0.01;
  const std::vector<double> clean = bifilar_rate_trace(p, 0.3, 40.0, dt);
  std::vector<double> t(clean.size());
  for (std::size_t k = 0; k < t.size(); ++k) t[k] = static_cast<double>(k) * dt;
  std::vector<BifilarTraceFit> fits;
  const int runs = 40;
  for (int seed = 1; seed <= runs; ++seed) {
    std::mt19937 rng(static_cast<unsigned>(seed));
    std::normal_distribution<double> nd(0.0, 0.02);
    std::vector<double> g = clean;
    for (double& x : g) x += nd(rng);
    fits.push_back(fit_bifilar_trace(t, g));
  }
  const Spread period = spread_over(runs, [&](int i) { return fits[static_cast<std::size_t>(i)].period_s; });
  const Spread inertia = spread_over(runs, [&](int i) { return bifilar_inertia(kGeo, fits[static_cast<std::size_t>(i)].period_s); });
  const Spread exact = spread_over(runs, [&](int i) { return bifilar_inertia_exact(kGeo, fits[static_cast<std::size_t>(i)]); });
  // 40 runs: the sample standard deviation is known to about 11 %; accept [0.6, 1.7].
  for (const auto& [name, s] : {std::pair{"period", period}, std::pair{"inertia", inertia}, std::pair{"exact inertia", exact}}) {
    const double ratio = s.mean_reported / s.sd;
    EXPECT_GT(ratio, 0.6) << name << ": reported " << s.mean_reported << ", scatter " << s.sd;
    EXPECT_LT(ratio, 1.7) << name << ": reported " << s.mean_reported << ", scatter " << s.sd;
  }
  EXPECT_NEAR(exact.mean / p.inertia_kgm2, 1.0, 5 * exact.sd / std::sqrt(runs) / p.inertia_kgm2 + 2e-4);
}

}  // namespace
}  // namespace bb
