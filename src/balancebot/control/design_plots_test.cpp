#include "balancebot/control/design_plots.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace bb {
namespace {


// H(z) = (1 - a)^2 / (z - a)^2 at z = e^{j w T}: |H| = (1 - a)^2 / ((cos wT - a)^2 + sin^2 wT),
// arg H = -2 atan2(sin wT, cos wT - a).
TEST(DesignPlots, BodeOfASecondOrderLowPassMatchesTheFormula) {
  const double a = 0.9, T = 0.01;
  const DiscreteTf h{{(1 - a) * (1 - a)}, {1.0, -2 * a, a * a}, T};
  const std::vector<double> w = {1.0, 10.0, 50.0, 200.0};
  const BodeData b = bode([&](double om) { return frequency_response(h, om); }, w);
  for (std::size_t i = 0; i < w.size(); ++i) {
    const double c = std::cos(w[i] * T) - a, s = std::sin(w[i] * T);
    const double mag = (1 - a) * (1 - a) / (c * c + s * s);
    EXPECT_NEAR(b.magnitude_db[i], 20 * std::log10(mag), 1e-9) << w[i];
    EXPECT_NEAR(b.phase_deg[i], -2 * std::atan2(s, c) * 180 / std::numbers::pi, 1e-9) << w[i];
  }
  // At w = 10 rad/s: wT = 0.1, |e^{0.1j} - 0.9|^2 = 0.095004^2 + 0.099833^2 = 0.018993,
  // |H| = 0.01 / 0.018993 = 0.52652 (-5.572 dB).
  EXPECT_NEAR(b.magnitude_db[1], -5.572, 1e-3);
}

// 1 / (z - 0.5)^3 goes from 0 deg at DC to -540 deg at Nyquist (z = -1): the unwrapped phase
// falls without jumps; arg alone would wrap into (-180, 180].
TEST(DesignPlots, BodePhaseIsUnwrapped) {
  const double T = 0.01;
  const DiscreteTf h{{1.0}, {1.0, -1.5, 0.75, -0.125}, T};
  const std::vector<double> w = log_grid(1e-2, std::numbers::pi / T, 300);
  const BodeData b = bode([&](double om) { return frequency_response(h, om); }, w);
  EXPECT_NEAR(b.phase_deg.front(), 0.0, 0.1);
  EXPECT_NEAR(b.phase_deg.back(), -540.0, 1e-6);
  for (std::size_t i = 1; i < w.size(); ++i) EXPECT_LE(b.phase_deg[i], b.phase_deg[i - 1] + 1e-9);
  EXPECT_NEAR(b.magnitude_db.back(), 20 * std::log10(1 / 3.375), 1e-9);  // |(-1 - 0.5)^3| = 3.375
}

// L = b / (z - a): 1 + k L = 0 at z = a - k b.
TEST(DesignPlots, RootLocusOfAFirstOrderLoop) {
  const DiscreteTf l{{0.5}, {1.0, -1.2}, 0.01};
  const std::vector<double> k = {0.0, 0.4, 0.8, 3.0};
  const auto r = root_locus(l, k);
  ASSERT_EQ(r.size(), k.size());
  for (std::size_t i = 0; i < k.size(); ++i) {
    ASSERT_EQ(r[i].size(), 1u);
    EXPECT_NEAR(r[i][0].real(), 1.2 - 0.5 * k[i], 1e-12);
    EXPECT_NEAR(r[i][0].imag(), 0.0, 1e-12);
  }
}

// L = 1 / ((z - 0.5)(z - 0.7)): z^2 - 1.2 z + 0.35 + k. The sum of the roots stays 1.2 and their
// product is 0.35 + k; they meet at z = 0.6 for k = 0.01 and split into a complex pair beyond.
TEST(DesignPlots, RootLocusOfASecondOrderLoopKeepsItsInvariants) {
  const DiscreteTf l{{1.0}, {1.0, -1.2, 0.35}, 0.01};
  const std::vector<double> k = {0.0, 0.005, 0.01, 0.1, 0.5};
  const auto r = root_locus(l, k);
  for (std::size_t i = 0; i < k.size(); ++i) {
    ASSERT_EQ(r[i].size(), 2u);
    const auto sum = r[i][0] + r[i][1], prod = r[i][0] * r[i][1];
    EXPECT_NEAR(sum.real(), 1.2, 1e-9);
    EXPECT_NEAR(sum.imag(), 0.0, 1e-9);
    EXPECT_NEAR(prod.real(), 0.35 + k[i], 1e-7);
  }
  EXPECT_NEAR(r[3][0].imag(), -std::sqrt(0.1 - 0.01), 1e-9);  // 0.6 ± j sqrt(k - 0.01)
  EXPECT_THROW(root_locus(l, {-1.0}), std::invalid_argument);
  EXPECT_THROW(root_locus(DiscreteTf{{1.0, 0.0, 0.0}, {1.0, 0.5}, 0.01}, {1.0}), std::invalid_argument);
}

TEST(DesignPlots, SeedRobotLocusAtTheDesignGainIsTheInnerClosedLoop) {
  const ControllerConfig cfg;
  const DesignResult d = design(cfg);
  const DesignPlots p = design_plots(cfg, d);
  ASSERT_LT(p.locus_design_index, p.locus_gains.size());
  EXPECT_EQ(p.locus_gains[p.locus_design_index], 1.0);
  EXPECT_EQ(p.locus_gains.front(), 0.0);
  // k = 0: the open loop's poles.
  const auto& k0 = p.locus_poles.front();
  ASSERT_EQ(k0.size(), p.inner_open_poles.size());
  for (std::size_t i = 0; i < k0.size(); ++i) EXPECT_LT(std::abs(k0[i] - p.inner_open_poles[i]), 1e-9);
  // k = 1 (polynomials) against the state-space closed loop (eigenvalues): two independent routes.
  const auto& k1 = p.locus_poles[p.locus_design_index];
  ASSERT_EQ(k1.size(), p.inner_closed_poles.size());
  for (std::size_t i = 0; i < k1.size(); ++i) EXPECT_LT(std::abs(k1[i] - p.inner_closed_poles[i]), 1e-7) << i;
  // the plant's poles: the three of G1d plus the wheel angle's integrator z = 1
  ASSERT_EQ(p.plant_poles.size(), 4u);
  int at_one = 0;
  for (const auto& z : p.plant_poles) at_one += std::abs(z - 1.0) < 1e-12;
  EXPECT_EQ(at_one, 1);
}

double interp(const std::vector<double>& x, const std::vector<double>& y, double at) {
  std::size_t i = 1;
  while (i + 1 < x.size() && x[i] < at) ++i;
  const double f = (std::log(at) - std::log(x[i - 1])) / (std::log(x[i]) - std::log(x[i - 1]));
  return y[i - 1] + f * (y[i] - y[i - 1]);
}

TEST(DesignPlots, SeedRobotBodeCrossesAtTheMargins) {
  const ControllerConfig cfg;
  const DesignResult d = design(cfg);
  const DesignPlots p = design_plots(cfg, d);
  ASSERT_EQ(p.loops.size(), 3u);
  EXPECT_EQ(p.loops[0].key, "pid_inner");
  EXPECT_EQ(p.loops[0].margins.phase_margin_deg, d.pid.inner.phase_margin_deg);
  EXPECT_EQ(p.loops[0].margins.gain_margin_db, d.pid.inner.gain_margin_db);
  EXPECT_NEAR(p.omega_radps.back(), std::numbers::pi / d.dt_s, 1e-9);
  for (const DesignLoop& l : p.loops) {
    ASSERT_EQ(l.bode.magnitude_db.size(), p.omega_radps.size());
    const LoopMargins& m = l.margins;
    if (m.gain_crossover_radps) {
      // |L| = 1 there, and the phase is PM - 180 (mod 360)
      EXPECT_NEAR(interp(p.omega_radps, l.bode.magnitude_db, *m.gain_crossover_radps), 0.0, 0.5) << l.key;
      const double ph = interp(p.omega_radps, l.bode.phase_deg, *m.gain_crossover_radps);
      EXPECT_NEAR(std::remainder(ph - (*m.phase_margin_deg - 180.0), 360.0), 0.0, 1.0) << l.key;
    }
    if (m.phase_crossover_radps && *m.phase_crossover_radps < p.omega_radps.back()) {
      // L = -1/GM there: magnitude -GM dB
      EXPECT_NEAR(interp(p.omega_radps, l.bode.magnitude_db, *m.phase_crossover_radps), -*m.gain_margin_db, 0.5) << l.key;
    }
  }
  EXPECT_TRUE(p.loops[0].margins.phase_margin_deg.has_value());
  EXPECT_TRUE(p.loops[2].margins.phase_margin_deg.has_value());
  // The step responses reach the reference (both loops hold the wheel angle).
  ASSERT_FALSE(p.pid_step.empty());
  EXPECT_NEAR(p.lqr_step.back().phi_rad, p.step_reference_rad, 0.05);
}

double largest_modulus(const Eigen::MatrixXd& A) {
  double r = 0.0;
  for (const auto& z : eigenvalues_by_modulus(A)) r = std::max(r, std::abs(z));
  return r;
}

// A gain margin GM means the loop with its gain times GM has a closed-loop pole on the unit
// circle (at the phase crossover e^{j w dt}): checked on the closed-loop state space, not on L.
TEST(DesignPlots, SeedRobotGainMarginsPutAPoleOnTheUnitCircle) {
  const ControllerConfig cfg;
  const DesignResult d = design(cfg);
  const DesignPlots p = design_plots(cfg, d);
  const LoopMargins& outer = p.loops[1].margins;
  ASSERT_TRUE(outer.gain_margin_abs.has_value());
  DiscreteTf d2 = d.pid.d2;
  d2.num = poly_scale(d2.num, *outer.gain_margin_abs);
  EXPECT_NEAR(largest_modulus(cascade_closed_loop(d.discrete, d.pid.d1, d2).A), 1.0, 1e-6);
  EXPECT_LT(largest_modulus(cascade_closed_loop(d.discrete, d.pid.d1, d.pid.d2).A), 1.0);

  const LoopMargins& lqr = p.loops[2].margins;
  ASSERT_TRUE(lqr.gain_margin_abs.has_value());
  const Eigen::MatrixXd Acl = d.discrete.Ad - *lqr.gain_margin_abs * d.discrete.Bd * d.lqr.K;
  EXPECT_NEAR(largest_modulus(Acl), 1.0, 1e-6);

  const LoopMargins& inner = p.loops[0].margins;
  ASSERT_TRUE(inner.gain_margin_abs.has_value());
  const auto at_gm = root_locus(DiscreteTf{poly_scale(poly_multiply(d.pid.d1.num, theta_per_duty_tf(d.discrete).num), -1.0),
                                           poly_multiply(d.pid.d1.den, theta_per_duty_tf(d.discrete).den), d.dt_s},
                                {*inner.gain_margin_abs})[0];
  double r = 0.0;
  for (const auto& z : at_gm) r = std::max(r, std::abs(z));
  EXPECT_NEAR(r, 1.0, 1e-6);
}

}  // namespace
}  // namespace bb
