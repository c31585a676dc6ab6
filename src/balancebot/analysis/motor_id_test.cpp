#include "balancebot/analysis/motor_id.hpp"
#include "balancebot/core/test_thrown.hpp"
#include "balancebot/core/test_temp_dir.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <random>

namespace bb {
namespace {

constexpr double kCpr = 979.62;

struct TrueMotor {
  double R = 6.1, K = 0.278, b = 2.82e-5, I = 0.0012, V = 12.0;
};

/// Bench log of a voltage-driven motor, integrated with classical RK4 at 1/20 of
/// the sample period directly from the ODE I w' = K i - b w, i = (u V - K w)/R:
/// independent of the closed form tau_m = I / (b + K^2/R) the analysis relies on.
MotorLog rk4_log(const TrueMotor& m, const std::vector<std::pair<double, double>>& schedule, double dt,
                 double current_noise_a = 0.0, double voltage_noise_v = 0.0, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> ni(0.0, current_noise_a > 0 ? current_noise_a : 1.0);
  std::normal_distribution<double> nv(0.0, voltage_noise_v > 0 ? voltage_noise_v : 1.0);
  MotorLog log;
  log.source = "rk4";
  double th = 0.0, w = 0.0, t = 0.0;
  int line = 2;
  auto f = [&](double ww, double u) { return (m.K * (u * m.V - m.K * ww) / m.R - m.b * ww) / m.I; };
  for (const auto& [u, dur] : schedule) {
    const int steps = static_cast<int>(std::lround(dur / dt));
    for (int k = 0; k < steps; ++k) {
      log.t_s.push_back(t);
      log.duty.push_back(u);
      log.voltage_v.push_back(m.V + (voltage_noise_v > 0 ? nv(rng) : 0.0));
      log.current_a.push_back((u * m.V - m.K * w) / m.R + (current_noise_a > 0 ? ni(rng) : 0.0));
      log.encoder_counts.push_back(std::floor(th * kCpr / (2 * std::numbers::pi)));
      log.line.push_back(line++);
      const double h = dt / 20;
      for (int s = 0; s < 20; ++s) {
        const double k1 = f(w, u), k2 = f(w + h / 2 * k1, u), k3 = f(w + h / 2 * k2, u), k4 = f(w + h * k3, u);
        const double l1 = w, l2 = w + h / 2 * k1, l3 = w + h / 2 * k2, l4 = w + h * k3;
        w += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
        th += h / 6 * (l1 + 2 * l2 + 2 * l3 + l4);
      }
      t += dt;
    }
  }
  return log;
}

const std::vector<std::pair<double, double>> kSchedule = {{0.0, 1.0},  {0.3, 4.0},  {0.6, 4.0},  {0.9, 4.0},
                                                          {0.45, 4.0}, {0.0, 1.0},  {-0.5, 4.0}, {-0.8, 4.0}};

MotorIdOptions opts(const TrueMotor& m) {
  MotorIdOptions o;
  o.resistance_ohm = m.R;
  o.nominal_voltage_v = m.V;
  return o;
}

TEST(MotorDerived, ReproducesTableIIIDerivedValues) {
  // Table III measured values (R, K, b per side) at V = 12 V (Table IV).
  // Left:  tau_s = 0.278 * 12 / 6.1 = 0.54689 N m    (report: 0.56,  -2.3 %)
  //        omega_NL = 0.278*12 / (0.278^2 + 6.1*2.82e-5) = 3.336 / 0.077456 = 43.069 rad/s (report: 42.76, +0.7 %)
  // Right: tau_s = 0.281 * 12 / 5.9 = 0.57153 N m    (report: 0.54,  +5.8 %)
  //        omega_NL = 3.372 / (0.078961 + 1.6461e-4) = 42.616 rad/s (report: 42.56, +0.13 %)
  // The report's stall torques do not follow from its own K and R at 12 V
  // (left needs 12.3 V, right 11.3 V); the no-load speeds do within 1 %.
  const MotorDerived l = motor_derived(0.278, 6.1, 2.82e-5, 12.0);
  const MotorDerived r = motor_derived(0.281, 5.9, 2.79e-5, 12.0);
  EXPECT_NEAR(l.stall_torque_nm, 0.278 * 12 / 6.1, 1e-12);
  EXPECT_NEAR(l.stall_torque_nm, 0.54689, 1e-5);
  EXPECT_NEAR(l.no_load_speed_radps, 43.069, 1e-3);
  EXPECT_NEAR(r.stall_torque_nm, 0.57153, 1e-5);
  EXPECT_NEAR(r.no_load_speed_radps, 42.616, 1e-3);
  // Against the printed values: omega_NL within 1 %; tau_s within the
  // discrepancies documented above (3 % left, 6 % right).
  EXPECT_NEAR(l.no_load_speed_radps / 42.76, 1.0, 0.01);
  EXPECT_NEAR(r.no_load_speed_radps / 42.56, 1.0, 0.01);
  EXPECT_NEAR(l.stall_torque_nm / 0.56, 1.0, 0.03);
  EXPECT_NEAR(r.stall_torque_nm / 0.54, 1.0, 0.06);
  EXPECT_GT(std::abs(r.stall_torque_nm / 0.54 - 1.0), 0.05);  // the right column really is inconsistent
  // The damping that sets tau_m: K^2/R dominates b by ~470x (reading notes on eq. 14).
  EXPECT_NEAR(l.damping_nms_per_rad, 2.82e-5 + 0.278 * 0.278 / 6.1, 1e-15);
  EXPECT_GT(l.damping_nms_per_rad / 2.82e-5, 400.0);
  EXPECT_THROW(motor_derived(0.28, -6.0, 2.8e-5, 12.0), std::invalid_argument);
  EXPECT_THROW(motor_derived(0.28, 6.0, -1.0, 12.0), std::invalid_argument);
}

TEST(FirstOrderStep, RecoversAnalyticTimeConstant) {
  // omega(s) = w1 + (w2 - w1)(1 - e^{-s/tau}); angle integrated in closed form.
  const double tau = 0.0931, w1 = 5.0, w2 = 25.0, dt = 0.01;
  std::vector<double> t, th;
  for (int k = -50; k <= 200; ++k) {
    const double s = k * dt;
    t.push_back(1.0 + s);
    th.push_back(s < 0 ? 3.0 + w1 * s : 3.0 + w2 * s + (w1 - w2) * tau * (1 - std::exp(-s / tau)));
  }
  const FirstOrderFit f = fit_first_order_step(t, th, 1.0, 0.002, 2.0);
  EXPECT_NEAR(f.tau_s.value, tau, 1e-7);
  EXPECT_NEAR(f.omega_before, w1, 1e-7);
  EXPECT_NEAR(f.omega_after, w2, 1e-7);
  EXPECT_NEAR(f.theta0_rad, 3.0, 1e-7);
  // I = tau_m (b + K^2/R): for K = 0.278, R = 6.1, b = 2.82e-5:
  // 0.0931 * (2.82e-5 + 0.0126695) = 0.0931 * 0.0126977 = 1.18216e-3 kg m^2.
  EXPECT_NEAR(inertia_from_time_constant(tau, 0.278, 6.1, 2.82e-5), 1.18216e-3, 1e-8);
  // Not the report's eq. 14 (I = tau b), which is ~450x smaller.
  EXPECT_GT(inertia_from_time_constant(tau, 0.278, 6.1, 2.82e-5) / (tau * 2.82e-5), 400.0);
}

TEST(MotorId, InertiaFormulaMatchesOdeIntegration) {
  // Noise-free bench run integrated from the ODE: the identified I equals the true one.
  const TrueMotor m;
  const MotorIdResult r = identify_motor(rk4_log(m, kSchedule, 0.01), opts(m));
  EXPECT_NEAR(r.K.value / m.K, 1.0, 1e-4);
  EXPECT_NEAR(r.b.value / m.b, 1.0, 2e-3);
  EXPECT_NEAR(r.tau_m_s.value, m.I / (m.b + m.K * m.K / m.R), 2e-4);
  EXPECT_NEAR(r.inertia_kgm2.value / m.I, 1.0, 2e-3);
  const MotorDerived d = motor_derived(m.K, m.R, m.b, m.V);
  EXPECT_NEAR(r.stall_torque_nm.value / d.stall_torque_nm, 1.0, 1e-4);
  EXPECT_NEAR(r.no_load_speed_radps.value / d.no_load_speed_radps, 1.0, 1e-4);
  EXPECT_EQ(r.levels, 6u);
  int used = 0;
  for (const auto& s : r.steps) used += s.used ? 1 : 0;
  EXPECT_GE(used, 4);
  EXPECT_EQ(r.encoder_sign, 1);
}

TEST(MotorId, NoisyLogWithinTwoPercentAndHonestErrors) {
  TrueMotor m;
  m.R = 5.9, m.K = 0.281, m.b = 2.79e-5;
  std::vector<std::pair<double, double>> sched;
  for (double u : {0.25, 0.5, 0.75, 1.0, -0.4, -0.8}) sched.push_back({u, 30.0}), sched.push_back({u * 0.5, 30.0});
  const MotorIdResult r = identify_motor(rk4_log(m, sched, 0.001, 0.002, 0.02, 7), opts(m));
  EXPECT_NEAR(r.K.value / m.K, 1.0, 0.02);
  EXPECT_NEAR(r.b.value / m.b, 1.0, 0.02);
  EXPECT_NEAR(r.inertia_kgm2.value / m.I, 1.0, 0.02);
  // The reported errors are consistent with the actual ones (within 4 sigma).
  EXPECT_LT(std::abs(r.b.value - m.b), 4 * r.b.std_error);
  EXPECT_LT(std::abs(r.K.value - m.K), 4 * r.K.std_error + 1e-6);
  EXPECT_GT(r.b.std_error, 0.0);
}

TEST(MotorId, EncoderCountingBackwardsIsDetected) {
  const TrueMotor m;
  MotorLog log = rk4_log(m, kSchedule, 0.01);
  for (double& c : log.encoder_counts) c = -c;
  const MotorIdResult r = identify_motor(log, opts(m));
  EXPECT_EQ(r.encoder_sign, -1);
  EXPECT_NEAR(r.K.value / m.K, 1.0, 1e-3);
  EXPECT_FALSE(r.warnings.empty());
}

TEST(MotorId, CoulombTermSeparatesConstantFriction) {
  // A constant friction torque tau_c sgn(w) shows as a current offset K i = b w + tau_c.
  const TrueMotor m;
  MotorLog log = rk4_log(m, kSchedule, 0.01);
  // Add the friction current tau_c / K at steady state only changes i; emulate
  // with an exact offset on the current (speeds barely move: R tau_c / K^2).
  const double tau_c = 2e-4;
  for (std::size_t k = 0; k < log.size(); ++k)
    log.current_a[k] += log.duty[k] == 0 ? 0.0 : (log.duty[k] > 0 ? 1 : -1) * tau_c / m.K;
  MotorIdOptions o = opts(m);
  o.coulomb = true;
  const MotorIdResult r = identify_motor(log, o);
  EXPECT_NEAR(r.coulomb_torque_nm.value, tau_c, 0.02 * tau_c);
  EXPECT_NEAR(r.b.value / m.b, 1.0, 0.05);
}

std::string bad(const MotorLog& log, const MotorIdOptions& o) {
  return what_thrown<std::exception>([&] { (void)identify_motor(log, o); });
}

TEST(MotorId, BadInputIsNamed) {
  const TrueMotor m;
  // Too few samples.
  MotorLog small = rk4_log(m, {{0.5, 0.05}}, 0.01);
  EXPECT_NE(bad(small, opts(m)).find("too few samples"), std::string::npos);
  // No steady segment: the duty changes faster than the wheel settles.
  std::vector<std::pair<double, double>> fast;
  for (int k = 0; k < 20; ++k) fast.push_back({k % 2 ? 0.5 : 0.7, 0.15});
  EXPECT_NE(bad(rk4_log(m, fast, 0.01), opts(m)).find("no steady segment"), std::string::npos);
  // All rows at rest.
  EXPECT_NE(bad(rk4_log(m, {{0.0, 3.0}}, 0.01), opts(m)).find("every row has duty 0"), std::string::npos);
  // A level where the wheel does not turn (stalled wheel).
  MotorLog stalled = rk4_log(m, {{0.5, 3.0}, {0.3, 3.0}}, 0.01);
  for (std::size_t k = 300; k < stalled.size(); ++k) stalled.encoder_counts[k] = stalled.encoder_counts[299];
  const std::string msg = bad(stalled, opts(m));
  EXPECT_NE(msg.find("does not turn"), std::string::npos) << msg;
  EXPECT_NE(msg.find("duty 0.3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("rk4:302-"), std::string::npos) << msg;
  // Non-finite value, with its line.
  MotorLog nan_log = rk4_log(m, kSchedule, 0.01);
  nan_log.current_a[10] = std::nan("");
  EXPECT_NE(bad(nan_log, opts(m)).find("rk4:12: column 'current': not a finite"), std::string::npos);
  // Time going backwards.
  MotorLog back = rk4_log(m, kSchedule, 0.01);
  back.t_s[20] = back.t_s[19];
  EXPECT_NE(bad(back, opts(m)).find("rk4:22: time"), std::string::npos);
  // Negative resistance.
  MotorIdOptions o = opts(m);
  o.resistance_ohm = -6.0;
  EXPECT_NE(bad(rk4_log(m, kSchedule, 0.01), o).find("resistance (R) must be a finite number > 0, got -6"),
            std::string::npos);
}

/// What read_motor_log says of the file `path` holding `text` ("" if it reads it).
std::string log_error(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return what_thrown<MeasurementError>([&] { (void)read_motor_log(path); });
}

TEST(MotorLogCsv, MissingColumnsAndBadNumbersAreNamed) {
  const std::string dir = test_temp_dir();
  const std::string m1 = log_error(dir + "/m1.csv", "t,duty,voltage\n0,0,12\n");
  ASSERT_FALSE(m1.empty());
  EXPECT_NE(m1.find("m1.csv:1: missing column(s) 'current', 'encoder'"), std::string::npos) << m1;
  const std::string m2 = log_error(dir + "/m2.csv", "t,duty,voltage,current,encoder\n0,0,12,0,0\n0.01,0.1,12,abc,0\n");
  ASSERT_FALSE(m2.empty());
  EXPECT_NE(m2.find("m2.csv:3: column 'current': not a number ('abc')"), std::string::npos) << m2;
  {
    std::ofstream(dir + "/m3.csv") << "# bench run\nencoder, current ,voltage,duty,t\n";
    for (int k = 0; k < 12; ++k) std::ofstream(dir + "/m3.csv", std::ios::app) << k * 3 << ",0.01,+12," << 0.5 << "," << k * 0.01 << "\n";
  }
  const MotorLog ok = read_motor_log(dir + "/m3.csv");
  ASSERT_EQ(ok.size(), 12u);
  EXPECT_EQ(ok.encoder_counts[2], 6.0);
  EXPECT_EQ(ok.voltage_v[0], 12.0);
  EXPECT_EQ(ok.line[0], 3);
  EXPECT_THROW((void)read_motor_log(dir + "/does-not-exist.csv"), MeasurementError);
}

}  // namespace
}  // namespace bb

namespace bb {
namespace {

TEST(MotorId, WithoutCurrentSensorKStillFitsAndBIsFlagged) {
  const TrueMotor m;
  MotorLog log = rk4_log(m, kSchedule, 0.01);
  for (double& i : log.current_a) i = 0.0;
  const MotorIdResult r = identify_motor(log, opts(m));
  // V = K w (1 + R b / K^2) when R i is missing: K comes out 0.22 % high.
  EXPECT_NEAR(r.K.value / m.K, 1.0 + m.R * m.b / (m.K * m.K), 2e-4);
  EXPECT_TRUE(std::isfinite(r.K.std_error));
  EXPECT_EQ(r.b.value, 0.0);
  EXPECT_TRUE(std::isfinite(r.inertia_kgm2.value));
  bool flagged = false;
  for (const auto& w : r.warnings) flagged = flagged || w.find("current column is zero") != std::string::npos;
  EXPECT_TRUE(flagged);
}

TEST(MotorId, DutyRampGivesNoSteadySegmentAndFewStepRecords) {
  const TrueMotor m;
  std::vector<std::pair<double, double>> ramp;
  for (int k = 0; k < 300; ++k) ramp.push_back({k / 300.0, 0.01});
  const std::string msg = bad(rk4_log(m, ramp, 0.01), opts(m));
  EXPECT_NE(msg.find("no steady segment"), std::string::npos) << msg;
}

}  // namespace
}  // namespace bb
