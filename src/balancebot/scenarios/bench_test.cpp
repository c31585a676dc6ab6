#include "balancebot/core/test_temp_dir.hpp"
#include "balancebot/scenarios/bench.hpp"

#include "balancebot/analysis/bifilar.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

namespace bb {
namespace {

std::string bench_temp_dir(const std::string& name) {
  const auto p = std::filesystem::path(test_temp_dir()) / name;
  std::filesystem::remove_all(p);
  return p.string();
}

/// End to end through the files: scenario motor-test (noise on: current sensor
/// 5 mA, battery reading 20 mV, whole encoder counts) -> motor_X.csv -> motor-id.
TEST(MotorTestScenario, MotorIdRecoversTheSimulatedMotorsWithinTwoPercent) {
  ScenarioOptions o;
  o.scenario = "motor-test";
  o.seed = 11;
  o.out_dir = bench_temp_dir("motor-test");
  o.plant_sets = {"sim.battery.sensor_noise_v=0.02"};
  const nlohmann::json s = run_scenario(o);
  for (const char* side : {"left", "right"}) {
    const auto& m = s["motor_test"]["motors"][side];
    const auto& tr = m["true"];
    const MotorLog log = read_motor_log(m["csv"].get<std::string>());
    // The noise really is on: the current reading scatters by ~5 mA.
    double mean = 0, ss = 0;
    const std::size_t n = 500;  // first rest segment
    for (std::size_t k = 0; k < n; ++k) mean += log.current_a[k] / n;
    for (std::size_t k = 0; k < n; ++k) ss += (log.current_a[k] - mean) * (log.current_a[k] - mean) / (n - 1);
    EXPECT_NEAR(std::sqrt(ss), 0.005, 0.001);
    MotorIdOptions opt;
    opt.resistance_ohm = tr["resistance_ohm"];
    opt.nominal_voltage_v = tr["nominal_voltage_v"];
    const MotorIdResult r = identify_motor(log, opt);
    auto check = [&](const MeasuredValue& e, const char* key) {
      const double truth = tr[key].get<double>();
      EXPECT_NEAR(e.value / truth, 1.0, 0.02) << side << " " << key;
      // The stated uncertainty is honest: the error is within 4 standard errors.
      EXPECT_LT(std::abs(e.value - truth), 4.0 * e.std_error + 1e-4 * std::abs(truth)) << side << " " << key;
    };
    check(r.K, "torque_constant_nm_per_a");
    check(r.b, "friction_nms_per_rad");
    check(r.inertia_kgm2, "inertia_kgm2");
    check(r.stall_torque_nm, "stall_torque_nm");
    check(r.no_load_speed_radps, "no_load_speed_radps");
    check(r.tau_m_s, "tau_m_s");
    EXPECT_EQ(r.levels, 10u);
  }
}

TEST(MotorTestScenario, ReversedEncoderAndInMemoryRunWritesNothing) {
  ScenarioOptions o;
  o.scenario = "motor-test";
  o.out_dir = bench_temp_dir("motor-test-mem");
  o.plant_sets = {"motors.left.encoder_polarity=-1", "bench.motor.hold_s=3", "bench.motor.sample_period_s=0.002"};
  const nlohmann::json s = run_scenario(o, nullptr);
  EXPECT_FALSE(s["motor_test"]["motors"]["left"].contains("csv"));
  EXPECT_FALSE(std::filesystem::exists(o.out_dir));
  Config plant = load_config("", o.plant_sets);
  SimRandom rng(1);
  const MotorLog log = simulate_motor_bench(plant, 0, rng, 1e9);
  MotorIdOptions opt;
  opt.resistance_ohm = plant.motors.left.resistance_ohm;
  const MotorIdResult r = identify_motor(log, opt);
  EXPECT_EQ(r.encoder_sign, -1);
  EXPECT_NEAR(r.K.value / plant.motors.left.torque_constant_nm_per_a, 1.0, 0.01);
}

/// End to end: scenario bifilar (nonlinear pendulum, MPU-9250 gyro noise, bias)
/// -> bifilar.csv -> period -> inertia, for each axis.
TEST(BifilarScenario, InertiaRecoversTheBodyInertiaWithinTwoPercent) {
  for (const char* axis : {"pitch", "roll", "yaw"}) {
    ScenarioOptions o;
    o.scenario = "bifilar";
    o.seed = 5;
    o.out_dir = bench_temp_dir(std::string("bifilar-") + axis);
    o.plant_sets = {std::string("bench.bifilar.axis=") + axis, "sim.imu.gyro_bias_radps=0.02",
                    "bench.bifilar.amplitude_rad=0.5"};
    const nlohmann::json s = run_scenario(o);
    const auto& b = s["bifilar"];
    const NumericColumns c = read_numeric_csv(b["csv"].get<std::string>(), {"t", "gyro"});
    const BifilarTraceFit f = fit_bifilar_trace(c.col("t"), c.col("gyro"));
    const BifilarGeometry g{b["mass_kg"], b["string_length_m"], b["separation_m"], 9.81};
    const double I = bifilar_inertia_exact(g, f).value;
    const double truth = b["true_inertia_kgm2"];
    EXPECT_NEAR(I / truth, 1.0, 0.02) << axis;
    EXPECT_NEAR(I / truth, 1.0, 5e-4) << axis;  // what it actually achieves
    EXPECT_NEAR(bifilar_inertia(g, f.period_s).value / truth, 1.0, 0.005) << axis;  // simple-pendulum correction
    EXPECT_NEAR(f.period_s.value / b["small_angle_period_s"].get<double>(), 1.0, 0.0025) << axis;
  }
}

}  // namespace
}  // namespace bb
