#include "balancebot/control/cascade.hpp"
#include "balancebot/control/design.hpp"

#include <Eigen/LU>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace bb {
namespace {

TEST(Precompensator, EqualsKPhiBecausePhiIsAPureIntegrator) {
  // The equilibrium x = [0, 0, r, 0] needs u = 0 = -K x + Nbar r, so Nbar = K[phi]; computed
  // here from the closed-loop DC gain, independently of that argument.
  const DesignResult d = design(ControllerConfig{});
  EXPECT_NEAR(d.lqr.nbar, d.lqr.K(kPhi), 1e-9 * std::abs(d.lqr.K(kPhi)));
  const auto y = linear_step_response(ControllerConfig{}, ControllerKind::lqr, StepTarget::phi, 0.5, 20.0);
  EXPECT_NEAR(y.back().phi_rad, 0.5, 1e-6);
  EXPECT_NEAR(y.back().theta_rad, 0.0, 1e-6);
  EXPECT_NEAR(y.back().u, 0.0, 1e-6);
}

TEST(Realise, MatchesTheTransferFunction) {
  const DiscreteTf h = pid_discrete_tf(PidGains{3.0, 14.0, 0.05, 0.02}, 0.01);
  const DiscreteSs s = realise(h);
  for (const std::complex<double> z : {std::complex<double>(0.3, 0.4), std::polar(1.0, 0.8)}) {
    const Eigen::MatrixXcd M = z * Eigen::MatrixXcd::Identity(s.F.rows(), s.F.rows()) - s.F.cast<std::complex<double>>();
    const std::complex<double> hz = (s.c.cast<std::complex<double>>() * M.inverse() * s.g.cast<std::complex<double>>())(0, 0) + s.d;
    EXPECT_NEAR(std::abs(hz - evaluate(h, z)), 0.0, 1e-10);
  }
}

/// The cascade simulated sample by sample with the PIDs written as forward-Euler recursions
/// (independent of realise/cascade_closed_loop): theta_ref = D2(phi_ref - phi), u = D1(theta - theta_ref).
struct EulerPid {
  PidGains g;
  double dt, integ = 0.0, deriv = 0.0, e_prev = 0.0;
  double step(double e) {
    deriv = ((g.tf_s - dt) * deriv + g.kd * (e - e_prev)) / g.tf_s;
    const double y = g.kp * e + integ + deriv;
    integ += g.ki * dt * e;
    e_prev = e;
    return y;
  }
};

TEST(Cascade, StateSpaceMatchesASampleBySampleSimulation) {
  ControllerConfig cfg;
  const DesignResult d = design(cfg);
  const auto y = linear_step_response(cfg, ControllerKind::pid, StepTarget::phi, 1.0, 30.0);
  EulerPid d1{cfg.control.pid.theta, cfg.control.dt_s}, d2{cfg.control.pid.phi, cfg.control.dt_s};
  Eigen::Vector4d x = Eigen::Vector4d::Zero();
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double theta_ref = d2.step(1.0 - x(kPhi));
    const double u = d1.step(x(kTheta) - theta_ref);
    ASSERT_NEAR(y[k].theta_rad, x(kTheta), 1e-9) << k;
    ASSERT_NEAR(y[k].phi_rad, x(kPhi), 1e-9) << k;
    ASSERT_NEAR(y[k].u, u, 1e-9) << k;
    x = d.discrete.Ad * x + d.discrete.Bd * u;
  }
}

TEST(LinearResponse, ARampIsTheSumOfShiftedSteps) {
  // Superposition (an invariant of any linear system, independent of how the
  // response is computed): the response to a ramp r[k] = min(k, N) a equals
  // sum_{j=1..N} of the unit-a step response delayed by j ticks.
  ControllerConfig cfg;
  const int n_ramp = 40, n = 600;
  const double a = 0.01;
  std::vector<double> ramp(n);
  for (int k = 0; k < n; ++k) ramp[static_cast<std::size_t>(k)] = a * std::min(k, n_ramp);
  for (const ControllerKind kind : {ControllerKind::pid, ControllerKind::lqr}) {
    const auto y = linear_response(cfg, kind, StepTarget::phi, ramp);
    const auto step = linear_step_response(cfg, kind, StepTarget::phi, a, (n - 1) * cfg.control.dt_s);
    ASSERT_EQ(y.size(), step.size());
    for (int k = 0; k < n; k += 7) {
      double phi = 0.0, theta = 0.0;
      for (int j = 1; j <= n_ramp && j <= k; ++j) {
        phi += step[static_cast<std::size_t>(k - j)].phi_rad;
        theta += step[static_cast<std::size_t>(k - j)].theta_rad;
      }
      ASSERT_NEAR(y[static_cast<std::size_t>(k)].phi_rad, phi, 1e-9) << k;
      ASSERT_NEAR(y[static_cast<std::size_t>(k)].theta_rad, theta, 1e-9) << k;
    }
    // A constant reference is the step response.
    const auto c = linear_response(cfg, kind, StepTarget::phi, std::vector<double>(50, a));
    for (std::size_t k = 0; k < c.size(); ++k) ASSERT_DOUBLE_EQ(c[k].phi_rad, step[k].phi_rad);
  }
  EXPECT_THROW((void)linear_response(cfg, ControllerKind::pid, StepTarget::phi, {}), std::invalid_argument);
  EXPECT_THROW((void)linear_response(cfg, ControllerKind::pid, StepTarget::phi, {0.0, NAN}), std::invalid_argument);
  EXPECT_THROW((void)linear_response(cfg, ControllerKind::pid, StepTarget::phi, {0.0}, {.position_loop = false}), std::invalid_argument);
}

TEST(LinearResponse, WithoutThePositionLoopOnlyD1Acts) {
  // step-theta runs with the position loop off: u = D1(theta - offset), checked against
  // the forward-Euler recursion of D1 alone on the plant.
  ControllerConfig cfg;
  const DesignResult d = design(cfg);
  const double offset = 0.05;
  const auto y = linear_response(cfg, ControllerKind::pid, StepTarget::theta, std::vector<double>(300, offset), {.position_loop = false});
  EulerPid d1{cfg.control.pid.theta, cfg.control.dt_s};
  Eigen::Vector4d x = Eigen::Vector4d::Zero();
  for (std::size_t k = 0; k < y.size(); ++k) {
    const double u = d1.step(x(kTheta) - offset);
    ASSERT_NEAR(y[k].theta_rad, x(kTheta), 1e-9) << k;
    ASSERT_NEAR(y[k].u, u, 1e-9) << k;
    x = d.discrete.Ad * x + d.discrete.Bd * u;
  }
  // Nothing holds the position: the robot runs off (phi grows) while D1 holds the lean.
  EXPECT_GT(std::abs(y.back().phi_rad), 1.0);
  EXPECT_NEAR(y.back().theta_rad, offset, 0.5 * offset);
  // LQR: u = -K_theta (theta - offset) - K_theta_dot theta_dot.
  const auto q = linear_response(cfg, ControllerKind::lqr, StepTarget::theta, std::vector<double>(100, offset), {.position_loop = false});
  x = Eigen::Vector4d::Zero();
  for (std::size_t k = 0; k < q.size(); ++k) {
    const double u = -d.lqr.K(kTheta) * (x(kTheta) - offset) - d.lqr.K(kThetaDot) * x(kThetaDot);
    // (without its rate feedback on phi_dot this loop is unstable in the linear model: relative tolerance)
    ASSERT_NEAR(q[k].theta_rad, x(kTheta), 1e-9 * std::max(1.0, std::abs(x(kTheta)))) << k;
    ASSERT_NEAR(q[k].u, u, 1e-9 * std::max(1.0, std::abs(u))) << k;
    x = d.discrete.Ad * x + d.discrete.Bd * u;
  }
}

TEST(LinearResponse, RateFiltersKeepTheFinalValueAndChangeTheTransient) {
  ControllerConfig cfg;
  const std::vector<double> r(2000, 0.5);
  const auto plain = linear_response(cfg, ControllerKind::lqr, StepTarget::phi, r);
  const auto filtered = linear_response(cfg, ControllerKind::lqr, StepTarget::phi, r, {.rate_filters = true});
  // A filter of unit DC gain leaves the equilibrium where it was: phi settles on the reference.
  EXPECT_NEAR(filtered.back().phi_rad, 0.5, 1e-6);
  EXPECT_NEAR(filtered.back().theta_rad, 0.0, 1e-6);
  // ... but the transient differs (the 8 Hz pitch-rate filter is a lag in the loop).
  double diff = 0.0;
  for (std::size_t k = 0; k < r.size(); ++k) diff = std::max(diff, std::abs(filtered[k].theta_rad - plain[k].theta_rad));
  EXPECT_GT(diff, 1e-4);
  // The filters are first-order low-passes y_k = a y_{k-1} + (1 - a) x_k: at the first
  // tick after a phi step the state is still at rest, so u is the same; the lag shows later.
  EXPECT_NEAR(filtered[0].u, plain[0].u, 1e-12);
  // The PID uses no rate estimate: the option changes nothing.
  const auto p1 = linear_response(cfg, ControllerKind::pid, StepTarget::phi, r);
  const auto p2 = linear_response(cfg, ControllerKind::pid, StepTarget::phi, r, {.rate_filters = true});
  EXPECT_EQ(p1.back().phi_rad, p2.back().phi_rad);
}

TEST(Damp, AnalyticSecondOrderPairAndRealPoles) {
  // A continuous pair s = -zeta wn +- j wn sqrt(1 - zeta^2) sampled at Ts maps to z = exp(s Ts);
  // damp must give wn, zeta and tau = 1 / (zeta wn) back (analytic, independent of the log).
  const double wn = 12.0, zeta = 0.3, ts = 0.01;
  const std::complex<double> s(-zeta * wn, wn * std::sqrt(1.0 - zeta * zeta));
  const std::vector<std::complex<double>> poles = {std::exp(s * ts), std::exp(std::conj(s) * ts), {std::exp(-2.0 * ts), 0.0}, {1.0, 0.0},
                                                   {1.02, 0.0}, {0.0, 0.0}};
  const auto rows = damp(poles, ts);
  ASSERT_EQ(rows.size(), 6u);
  // sorted by natural frequency: z = 1 (wn 0), 1.02 (wn 1.98), exp(-2 ts) (wn 2), the pair (12), z = 0 (inf)
  EXPECT_EQ(rows[0].pole, std::complex<double>(1.0, 0.0));
  EXPECT_EQ(rows[0].natural_frequency_radps, 0.0);
  EXPECT_TRUE(std::isinf(rows[0].time_constant_s));
  EXPECT_NEAR(rows[1].natural_frequency_radps, std::log(1.02) / ts, 1e-9);
  EXPECT_NEAR(rows[1].damping, -1.0, 1e-12);  // unstable real pole
  EXPECT_LT(rows[1].time_constant_s, 0.0);
  EXPECT_NEAR(rows[2].natural_frequency_radps, 2.0, 1e-9);
  EXPECT_NEAR(rows[2].damping, 1.0, 1e-12);
  EXPECT_NEAR(rows[2].time_constant_s, 0.5, 1e-9);
  for (int k : {3, 4}) {
    EXPECT_NEAR(rows[static_cast<std::size_t>(k)].natural_frequency_radps, wn, 1e-9);
    EXPECT_NEAR(rows[static_cast<std::size_t>(k)].damping, zeta, 1e-12);
    EXPECT_NEAR(rows[static_cast<std::size_t>(k)].time_constant_s, 1.0 / (zeta * wn), 1e-9);
  }
  EXPECT_LT(rows[3].pole.imag(), 0.0);
  EXPECT_TRUE(std::isinf(rows[5].natural_frequency_radps));
  EXPECT_THROW((void)damp(poles, 0.0), std::invalid_argument);
}

TEST(Cascade, ShippedGainsBalanceTheSeedModel) {
  const DesignResult d = design(ControllerConfig{});
  ASSERT_EQ(d.pid.closed_loop_poles.size(), 8u);  // 4 plant + 2 (D1) + 2 (D2)
  EXPECT_TRUE(d.pid.stable);
  // slow: a lightly damped pair close to z = 1 (time constant 70 s at dt = 0.01 s)
  EXPECT_GT(std::abs(d.pid.closed_loop_poles.front()), 0.999);
  // The verdict agrees with a simulation: the phi step settles on the reference
  // (its last part at the slow pair's pace), overshooting by less than the report's 20 %.
  const auto y = linear_step_response(ControllerConfig{}, ControllerKind::pid, StepTarget::phi, 1.0, 600.0);
  EXPECT_NEAR(y.back().phi_rad, 1.0, 1e-3);
  double peak = 0.0;
  for (const auto& p : y) peak = std::max(peak, p.phi_rad);
  EXPECT_LT(peak, 1.2);
}

TEST(Cascade, TableIGainsAreUnstableOnTheCorrectedModel) {
  // Report Table I's D1 with the D2 shipped before the rotors were placed
  // (docs/model.md): on the model with the rotors turning with the motors the
  // cascade's closed loop has a pole outside the unit circle.
  ControllerConfig cfg;
  cfg.control.pid.theta = {3.0, 14.0, 0.05, 0.02};
  cfg.control.pid.phi = {0.005, 0.001, 0.01, 0.05};
  EXPECT_FALSE(design(cfg).pid.stable);
  cfg.robot.gear_ratio = 1.0;  // the rotors on the absolute wheel angle: stable, as it was
  EXPECT_TRUE(design(cfg).pid.stable);
}

TEST(Cascade, AGainTooLargeToResolveThePolesIsUnstable) {
  ControllerConfig cfg;
  cfg.control.pid.theta.kp = 1e308;  // the eigenvalue solver returned poles near 0: "stable"
  const DesignResult d = design(cfg);
  EXPECT_FALSE(d.pid.resolvable);
  EXPECT_FALSE(d.pid.stable);
  cfg.control.pid.theta.kp = 3.0;
  EXPECT_TRUE(design(cfg).pid.resolvable);
}

TEST(Cascade, WrongSignInnerLoopIsUnstable) {
  ControllerConfig cfg;
  cfg.control.pid.theta.kp = -3.0;
  cfg.control.pid.theta.ki = -14.0;
  cfg.control.pid.theta.kd = -0.05;
  EXPECT_FALSE(design(cfg).pid.stable);
}

TEST(LoopMargins, ThirdOrderLagAnalytic) {
  // L(jw) = 2 / (jw + 1)^3: arg L = -180 deg at w = sqrt(3), |L| = 2/8, GM = 4 (12.04 dB);
  // |L| = 1 at w^2 = 2^(2/3) - 1, PM = 180 - 3 atan(w) deg.
  const auto loop = [](double w) { return 2.0 / std::pow(std::complex<double>(1.0, w), 3); };
  const LoopMargins m = loop_margins(loop, 0.01);
  ASSERT_TRUE(m.gain_margin_abs && m.phase_margin_deg);
  EXPECT_NEAR(*m.gain_margin_abs, 4.0, 1e-8);
  EXPECT_NEAR(*m.gain_margin_db, 20.0 * std::log10(4.0), 1e-7);
  EXPECT_NEAR(*m.phase_crossover_radps, std::sqrt(3.0), 1e-8);
  const double wc = std::sqrt(std::pow(2.0, 2.0 / 3.0) - 1.0);
  EXPECT_NEAR(*m.gain_crossover_radps, wc, 1e-8);
  EXPECT_NEAR(*m.phase_margin_deg, 180.0 - 3.0 * std::atan(wc) * 180.0 / std::numbers::pi, 1e-6);
}

TEST(LoopMargins, G1dPolynomialsMatchTheResolvent) {
  const DesignResult d = design(ControllerConfig{});
  const DiscreteTf g = theta_per_duty_tf(d.discrete);
  for (const double w : {0.01, 1.0, 18.0, 88.0, 300.0})
    EXPECT_NEAR(std::abs(frequency_response(g, w) - theta_per_duty_response(d.discrete, w)), 0.0,
                1e-9 * std::abs(theta_per_duty_response(d.discrete, w))) << w;
}

TEST(LoopMargins, InnerLoopOfTheSeedRobotHasFiniteMargins) {
  const DesignResult d = design(ControllerConfig{});
  ASSERT_TRUE(d.pid.inner.gain_margin_abs.has_value());
  ASSERT_TRUE(d.pid.inner.phase_margin_deg.has_value());
  // At the reported crossings the loop really is at -1 / |L| = 1.
  const auto L = [&](double w) { return -frequency_response(d.pid.d1, w) * theta_per_duty_response(d.discrete, w); };
  const std::complex<double> lp = L(*d.pid.inner.phase_crossover_radps);
  EXPECT_NEAR(lp.imag(), 0.0, 1e-6 * std::abs(lp));
  EXPECT_LT(lp.real(), 0.0);
  EXPECT_NEAR(std::abs(L(*d.pid.inner.gain_crossover_radps)), 1.0, 1e-8);
  // Scaling D1 by the gain margin puts a closed-loop pole on the unit circle (the inner loop
  // alone has the phi integrator, so check max |z| of plant + D1 only, theta_ref = 0).
  ControllerConfig cfg;
  const double gm = *d.pid.inner.gain_margin_abs;
  for (const double f : {0.98, 1.02}) {
    cfg.control.pid.theta = ControllerConfig{}.control.pid.theta;
    cfg.control.pid.theta.kp *= gm * f;
    cfg.control.pid.theta.ki *= gm * f;
    cfg.control.pid.theta.kd *= gm * f;
    const DesignResult df = design(cfg);
    const DiscreteTf zero{{0.0}, {1.0}, df.dt_s};
    const CascadeClosedLoop cl = cascade_closed_loop(df.discrete, df.pid.d1, zero);
    double radius_theta = 0.0;  // ignore the marginal phi integrator at z = 1 (unobservable from theta)
    for (auto z : eigenvalues_by_modulus(cl.A))
      if (std::abs(z - 1.0) > 1e-6) radius_theta = std::max(radius_theta, std::abs(z));
    // An upper margin (> 1) loses stability above it; a lower one (< 1, the
    // open-loop unstable plant's) below it.
    const bool stable = (f < 1.0) == (gm > 1.0);
    if (stable) EXPECT_LT(radius_theta, 1.0) << f; else EXPECT_GT(radius_theta, 1.0) << f;
  }
}

}  // namespace
}  // namespace bb
