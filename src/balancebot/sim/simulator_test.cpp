#include "balancebot/sim/simulator.hpp"
#include "balancebot/sim/test_plant_inputs.hpp"

#include "balancebot/model/planar_model.hpp"
#include "balancebot/sim/faults.hpp"

#include "balancebot/config/config.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace bb {
namespace {

constexpr double kG = 9.81;

Config seed_with(const std::vector<std::string>& sets) { return load_config("", sets); }

SimOptions ideal() {
  SimOptions o;
  o.sensor_errors = false;
  return o;
}

/// Released at 0.5 rad and left to fall, 2 s at the most; whether it lies on the ground.
bool fall_over(Simulator& sim) {
  PlantState init;
  init.theta_rad = 0.5;
  sim.reset(init);
  for (int i = 0; i < 200 && !sim.fallen(); ++i) sim.advance(0.01);
  return sim.fallen();
}

struct Stats {
  double mean = 0.0, sd = 0.0;
};
Stats stats(const std::vector<double>& v) {
  Stats s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(s.sd / static_cast<double>(v.size() - 1));
  return s;
}

TEST(SimulatorSensors, UprightAtRestReadsGravityOnZ) {
  Simulator sim(PlantConfig{}, ideal());
  const SensorSample s = sim.sample();
  EXPECT_EQ(s.gyro_radps[0], 0.0);
  EXPECT_EQ(s.gyro_radps[1], 0.0);
  EXPECT_EQ(s.gyro_radps[2], 0.0);
  EXPECT_NEAR(s.accel_mps2[0], 0.0, 1e-15);
  EXPECT_NEAR(s.accel_mps2[1], 0.0, 1e-15);
  EXPECT_NEAR(s.accel_mps2[2], kG, 1e-12);
  EXPECT_EQ(s.battery_v, 12.0);
  EXPECT_TRUE(s.imu_valid);
  EXPECT_FALSE(s.rc_valid);
}

TEST(SimulatorSensors, LyingOnTheGroundReadsTiltedGravity) {
  Simulator sim(PlantConfig{}, ideal());
  ASSERT_TRUE(fall_over(sim));
  const double th = Config{}.sim.ground_contact_angle_rad;
  const SensorSample s = sim.sample();
  // At rest, specific force is +g up; in the body frame (x forward tilted down
  // by theta) that is (-g sin theta, 0, g cos theta).
  EXPECT_NEAR(s.accel_mps2[0], -kG * std::sin(th), 1e-12);
  EXPECT_NEAR(s.accel_mps2[2], kG * std::cos(th), 1e-12);
  EXPECT_EQ(s.gyro_radps[1], 0.0);
}

TEST(SimulatorFall, LyingTheWheelsSpinUpToTheMotorsSteadySpeedAndTheBodyStaysPut) {
  // Fallen, the body lies still; a driven wheel, off the ground, reaches the
  // speed where the motor torque balances its damping:
  //   (tau_s / V_nom) d V = (tau_s / omega_NL) w  ->  w = d omega_NL at V = V_nom.
  Simulator sim(PlantConfig{}, ideal());
  ASSERT_TRUE(fall_over(sim));
  const GroundTruth g0 = sim.truth();
  const SensorSample s0 = sim.sample();
  sim.command(ActuatorCommand{0.5, -0.25, true});
  for (int i = 0; i < 200; ++i) sim.advance(0.01);  // 2 s: about 20 time constants J / damping
  const MotorPair m = Config{}.motors;
  const PlantState& st = sim.state();
  EXPECT_NEAR(st.phi_left_dot_radps, 0.5 * m.left.no_load_speed_radps, 0.02 * m.left.no_load_speed_radps);
  EXPECT_NEAR(st.phi_right_dot_radps, -0.25 * m.right.no_load_speed_radps, 0.02 * m.right.no_load_speed_radps);
  const GroundTruth g = sim.truth();
  EXPECT_TRUE(g.fallen);
  EXPECT_EQ(g.theta_rad, g0.theta_rad);
  EXPECT_EQ(g.x_m, g0.x_m);
  EXPECT_EQ(g.psi_rad, g0.psi_rad);
  EXPECT_EQ(g.v_mps, 0.0);
  EXPECT_EQ(g.psi_dot_radps, 0.0);
  // The encoders count the spin; the IMU still reads the lying body at rest.
  const SensorSample s = sim.sample();
  EXPECT_GT(s.enc_left - s0.enc_left, 100);
  EXPECT_LT(s.enc_right - s0.enc_right, -50);
  EXPECT_EQ(s.gyro_radps[2], 0.0);
  EXPECT_NEAR(s.accel_mps2[0], s0.accel_mps2[0], 1e-12);
  // Motors off: the spin decays on friction alone (slowly) and never grows.
  sim.command(ActuatorCommand{0.0, 0.0, false});
  const double w0 = sim.state().phi_left_dot_radps;
  sim.advance(0.5);
  EXPECT_LT(sim.state().phi_left_dot_radps, w0);
  EXPECT_GT(sim.state().phi_left_dot_radps, 0.0);
}

TEST(SimulatorSensors, ReleasedFromATiltTheImuFeelsTheBodysAngularAcceleration) {
  // At rest at theta with the IMU z up the body from the axle, the specific
  // force in the body frame is (cos(theta) v_dot + z theta_dd - g sin(theta),
  // 0, sin(theta) v_dot + g cos(theta)), with v_dot = r phi_dd and theta_dd from
  // the planar model of model/ (motors off: no torque at rest).
  Config cfg;
  const double z = cfg.sim.imu.offset_z_m, th = 0.3;
  Simulator sim(plant_config(cfg), ideal());
  PlantState init;
  init.theta_rad = th;
  sim.reset(init);
  const SensorSample s = sim.sample();
  const State4 f = planar_dynamics(planar_coefficients(cfg.robot, cfg.motors), State4(th, 0.0, 0.0, 0.0), 0.0, 12.0);
  const double vdot = cfg.robot.wheel_radius_m * f[kPhiDot], thdd = f[kThetaDot];
  EXPECT_NEAR(s.accel_mps2[0], std::cos(th) * vdot + z * thdd - kG * std::sin(th), 1e-12);
  EXPECT_NEAR(s.accel_mps2[1], 0.0, 1e-15);
  EXPECT_NEAR(s.accel_mps2[2], std::sin(th) * vdot + kG * std::cos(th), 1e-12);
}

TEST(SimulatorSensors, TurningInPlaceTheImuFeelsCentripetalAcceleration) {
  // IMU 5 cm ahead of the axle: turning at yaw rate w about the axle midpoint,
  // it accelerates w^2 x 0.05 m/s^2 towards the axis (backwards in the body
  // frame); gyro z reads w.
  Config cfg = seed_with(equal_motor_sets());
  cfg.sim.imu.offset_x_m = 0.05;
  cfg.sim.imu.offset_z_m = 0.0;
  Simulator turn(plant_config(cfg), ideal());
  turn.command({-0.5, 0.5, true});
  for (int i = 0; i < 1000; ++i) turn.advance(0.01);  // 10 s: steady
  const GroundTruth g = turn.truth();
  const SensorSample s = turn.sample();
  EXPECT_GT(g.psi_dot_radps, 1.0);
  EXPECT_NEAR(s.gyro_radps[2], g.psi_dot_radps, 1e-12);
  EXPECT_NEAR(s.accel_mps2[0], -g.psi_dot_radps * g.psi_dot_radps * 0.05, 1e-9);
  EXPECT_NEAR(s.accel_mps2[1], 0.0, 1e-9);
  EXPECT_NEAR(s.accel_mps2[2], kG, 1e-9);
}

TEST(SimulatorSensors, EncodersCountWheelMinusBodyWithPolarity) {
  Config cfg = seed_with({"motors.left.encoder_polarity=-1"});
  Simulator sim(plant_config(cfg), ideal());
  PlantState s;
  s.theta_rad = 0.2;
  s.phi_left_rad = 0.2 + 2.0 * std::numbers::pi;  // one revolution relative to the body
  s.phi_right_rad = 0.2 + std::numbers::pi;       // half a revolution
  sim.set_state(s);
  const SensorSample m = sim.sample();
  EXPECT_EQ(m.enc_left, -980);   // round(979.62)
  EXPECT_EQ(m.enc_right, 490);   // round(489.81)
}

TEST(SimulatorSensors, NoiseStatisticsMatchTheConfiguration) {
  // Upright at rest is an equilibrium, so the readings are truth + bias + noise.
  Config cfg;
  cfg.sim.imu.quantize = false;
  cfg.sim.imu.gyro_bias_radps = 0.01;
  cfg.sim.imu.accel_bias_mps2 = 0.2;
  cfg.sim.battery.sensor_noise_v = 0.05;
  SimOptions o;
  o.seed = 11;
  o.control_dt_s = 0.01;
  Simulator sim(plant_config(cfg), o);
  const int n = 20000;
  std::vector<double> gx, gy, az, vb;
  for (int i = 0; i < n; ++i) {
    const SensorSample s = sim.sample();
    gx.push_back(s.gyro_radps[0]);
    gy.push_back(s.gyro_radps[1]);
    az.push_back(s.accel_mps2[2]);
    vb.push_back(s.battery_v);
    sim.advance(0.01);
  }
  // sigma = density sqrt(bandwidth), bandwidth = 50 Hz (half of 100 Hz).
  const double sg = cfg.sim.imu.gyro_noise_density_radps_rthz * std::sqrt(50.0);
  const double sa = cfg.sim.imu.accel_noise_density_mps2_rthz * std::sqrt(50.0);
  // Standard error of a standard deviation from n samples: sigma / sqrt(2n) = 0.5 %;
  // of a mean: sigma / sqrt(n) = 0.7 % of sigma. Allow 4 standard errors.
  const Stats a = stats(gx), b = stats(gy), c = stats(az), d = stats(vb);
  EXPECT_NEAR(a.sd, sg, 0.02 * sg);
  EXPECT_NEAR(b.sd, sg, 0.02 * sg);
  EXPECT_NEAR(c.sd, sa, 0.02 * sa);
  EXPECT_NEAR(d.sd, 0.05, 0.02 * 0.05);
  EXPECT_NEAR(a.mean, 0.01, 4 * sg / std::sqrt(n));
  EXPECT_NEAR(b.mean, -0.01, 4 * sg / std::sqrt(n));
  EXPECT_NEAR(c.mean, kG + 0.2, 4 * sa / std::sqrt(n));
  EXPECT_NEAR(d.mean, 12.0, 4 * 0.05 / std::sqrt(n));
}

TEST(SimulatorSensors, QuantisationIsSixteenBitsOverTheFullScale) {
  Config cfg;
  Simulator sim(plant_config(cfg), SimOptions{});
  const double lsb_g = cfg.sim.imu.gyro_full_scale_radps / 32768.0;
  const double lsb_a = cfg.sim.imu.accel_full_scale_mps2 / 32768.0;
  std::vector<double> gx;
  for (int i = 0; i < 5000; ++i) {
    const SensorSample s = sim.sample();
    for (int k = 0; k < 3; ++k) {
      const double qg = s.gyro_radps[static_cast<std::size_t>(k)] / lsb_g;
      const double qa = s.accel_mps2[static_cast<std::size_t>(k)] / lsb_a;
      ASSERT_NEAR(qg, std::round(qg), 1e-6);
      ASSERT_NEAR(qa, std::round(qa), 1e-6);
    }
    gx.push_back(s.gyro_radps[0]);
    sim.advance(0.01);
  }
  // Quantisation adds lsb^2 / 12 to the variance.
  const double sg = cfg.sim.imu.gyro_noise_density_radps_rthz * std::sqrt(50.0);
  EXPECT_NEAR(stats(gx).sd, std::sqrt(sg * sg + lsb_g * lsb_g / 12.0), 0.04 * sg);
}

TEST(SimulatorSensors, ReadingsSaturateAtTheFullScale) {
  Config cfg = seed_with(equal_motor_sets());
  cfg.sim.imu.gyro_full_scale_radps = 0.5;
  cfg.sim.imu.accel_full_scale_mps2 = 5.0;
  Simulator sim(plant_config(cfg), SimOptions{});
  sim.command({-0.5, 0.5, true});
  for (int i = 0; i < 300; ++i) sim.advance(0.01);
  ASSERT_GT(sim.truth().psi_dot_radps, 1.0);
  const SensorSample s = sim.sample();
  EXPECT_LE(s.gyro_radps[2], 0.5);
  EXPECT_GE(s.gyro_radps[2], 0.5 - 2 * 0.5 / 32768.0);
  EXPECT_LE(s.accel_mps2[2], 5.0);
  EXPECT_GE(s.accel_mps2[2], 5.0 - 2 * 5.0 / 32768.0);
}

TEST(SimulatorSensors, BiasRandomWalkGrowsWithTheSquareRootOfTime) {
  // No white noise, no quantisation: the reading after T seconds minus the
  // first one is the bias walk, N(0, q^2 T). Over 400 seeds its spread must
  // be q sqrt(T) (standard error 3.5 %).
  Config cfg;
  cfg.sim.imu.quantize = false;
  cfg.sim.imu.gyro_noise_density_radps_rthz = 0.0;
  cfg.sim.imu.gyro_bias_walk_radps_rts = 0.002;
  std::vector<double> d;
  for (std::uint64_t seed = 1; seed <= 400; ++seed) {
    SimOptions o;
    o.seed = seed;
    Simulator sim(plant_config(cfg), o);
    const double first = sim.sample().gyro_radps[1];
    for (int i = 0; i < 100; ++i) {
      sim.advance(0.01);
      (void)sim.sample();
    }
    sim.advance(0.01);
    d.push_back(sim.sample().gyro_radps[1] - first);
  }
  // 101 walk steps of 0.01 s each were added after the first reading.
  EXPECT_NEAR(stats(d).sd, 0.002 * std::sqrt(1.01), 0.15 * 0.002);
}

TEST(SimulatorFaults, EachFaultActsAndShowsItsBit) {
  Config cfg = seed_with(equal_motor_sets());
  SimOptions o;
  o.sensor_errors = false;
  Simulator sim(plant_config(cfg), o);
  sim.schedule(parse_fault("imu-dropout@0.10:0.05"));
  sim.schedule(parse_fault("imu-nan@0.20:0.02"));
  sim.schedule(parse_fault("imu-stuck@0.30:0.05"));
  sim.schedule(parse_fault("enc-left-stuck@0.40:0.05"));
  sim.schedule(parse_fault("enc-right-jump@0.50::-37"));
  sim.schedule(parse_fault("battery-sag@0.60:0.05:1.5"));
  sim.schedule(parse_fault("rc-loss@0.70:0.05"));
  sim.set_rc({0.5, 0, 0, 0, 0, 0}, true);
  sim.command({0.3, 0.3, true});  // rolling: encoders and IMU change every tick
  SensorSample prev = sim.sample();
  std::int64_t right_before_jump = 0, right_step_before = 0;
  for (int k = 1; k < 80; ++k) {
    sim.advance(0.01);
    const double t = k * 0.01;
    const std::uint32_t mask = sim.active_faults();
    const SensorSample s = sim.sample();
    const auto in = [&](double a, double b) { return t >= a - 1e-9 && t < b - 1e-9; };
    EXPECT_EQ(bool(mask & fault_bit(FaultKind::imu_dropout)), in(0.10, 0.15)) << t;
    EXPECT_EQ(s.imu_valid, !in(0.10, 0.15)) << t;
    if (in(0.10, 0.15)) { EXPECT_EQ(s.gyro_radps, prev.gyro_radps) << t; }
    EXPECT_EQ(bool(mask & fault_bit(FaultKind::imu_nan)), in(0.20, 0.22)) << t;
    EXPECT_EQ(std::isnan(s.accel_mps2[0]), in(0.20, 0.22)) << t;
    EXPECT_EQ(bool(mask & fault_bit(FaultKind::imu_stuck)), in(0.30, 0.35)) << t;
    if (in(0.31, 0.35)) { EXPECT_EQ(s.accel_mps2, prev.accel_mps2) << t; }
    EXPECT_EQ(bool(mask & fault_bit(FaultKind::enc_left_stuck)), in(0.40, 0.45)) << t;
    if (in(0.40, 0.45)) { EXPECT_EQ(s.enc_left, prev.enc_left) << t; }
    EXPECT_EQ(bool(mask & fault_bit(FaultKind::enc_right_jump)), in(0.50, 0.51)) << t;
    // Fallen by now, the wheels spin on under the duty: the jump is measured
    // against the count's change over the tick before.
    if (in(0.49, 0.50)) {
      right_before_jump = s.enc_right;
      right_step_before = s.enc_right - prev.enc_right;
    }
    if (in(0.50, 0.51)) { EXPECT_NEAR(static_cast<double>(s.enc_right - right_before_jump - right_step_before), -37.0, 5.0) << t; }
    EXPECT_EQ(bool(mask & fault_bit(FaultKind::battery_sag)), in(0.60, 0.65)) << t;
    EXPECT_DOUBLE_EQ(s.battery_v, in(0.60, 0.65) ? 10.5 : 12.0) << t;
    EXPECT_EQ(bool(mask & fault_bit(FaultKind::rc_loss)), in(0.70, 0.75)) << t;
    EXPECT_EQ(s.rc_valid, !in(0.70, 0.75)) << t;
    EXPECT_EQ(s.rc[0], in(0.70, 0.75) ? 0.0 : 0.5) << t;
    prev = s;
  }
}

TEST(SimulatorFaults, AFailedMotorTurnsTheRobotAWeakOneSlowsItsWheel) {
  auto run = [](const char* fault) {
    Simulator sim(plant_config(seed_with(equal_motor_sets())), ideal());
    if (fault) sim.schedule(parse_fault(fault));
    sim.command({0.2, 0.2, true});
    for (int i = 0; i < 20; ++i) sim.advance(0.01);
    return sim.truth();
  };
  const GroundTruth healthy = run(nullptr);
  const GroundTruth left_failed = run("motor-left-fail@0");
  const GroundTruth right_weak = run("motor-right-weak@0:0:0.5");
  EXPECT_NEAR(healthy.psi_dot_radps, 0.0, 1e-12);
  EXPECT_GT(left_failed.psi_dot_radps, 0.1);   // only the right wheel drives: turns left (CCW)
  EXPECT_LT(right_weak.psi_dot_radps, -0.05);  // right weaker: turns right
}

TEST(SimulatorFaults, PushChangesThePitchRateAtItsTick) {
  Simulator sim(PlantConfig{}, ideal());
  sim.schedule(parse_fault("push@0.05::0.3"));
  for (int k = 0; k < 5; ++k) {
    (void)sim.sample();
    sim.advance(0.01);
  }
  EXPECT_EQ(sim.truth().theta_dot_radps, 0.0);
  EXPECT_TRUE(sim.active_faults() & fault_bit(FaultKind::push));
  sim.advance(0.01);
  EXPECT_FALSE(sim.active_faults() & fault_bit(FaultKind::push));
  // A push forward at the centre of mass: the wheels roll forward and the
  // body, its base dragged back by the wheels' inertia, pitches forward.
  EXPECT_GT(sim.truth().v_mps, 0.0);
  EXPECT_NE(sim.truth().theta_dot_radps, 0.0);
}

TEST(SimulatorDrive, CoulombFrictionLowersTheSteadyTurnRate) {
  // Turning in place the wheels settle where drive balances the losses:
  // g u V - beta w - tau_c tanh(w / 0.05) = 0, with w >> 0.05: w = (g u V - tau_c) / beta.
  Config cfg = seed_with(equal_motor_sets());
  cfg.sim.drive.coulomb_friction_nm = 0.02;
  Simulator sim(plant_config(cfg), ideal());
  sim.command({-0.5, 0.5, true});
  for (int i = 0; i < 2000; ++i) sim.advance(0.01);
  const double gain = 0.56 / 12.0, beta = 0.56 / 42.76;
  const double w = (gain * 0.5 * 12.0 - 0.02) / beta;
  const double want = 2.0 * cfg.robot.wheel_radius_m * w / cfg.robot.baseline_m;
  EXPECT_NEAR(sim.truth().psi_dot_radps, want, 1e-6 * want);
}

TEST(SimulatorDrive, DutyInsideTheDeadbandDoesNothing) {
  Config cfg = seed_with(equal_motor_sets());
  cfg.sim.drive.deadband_duty = 0.1;
  Simulator sim(plant_config(cfg), ideal());
  sim.command({0.05, -0.09, true});
  for (int i = 0; i < 100; ++i) sim.advance(0.01);
  EXPECT_EQ(sim.truth().x_m, 0.0);
  EXPECT_EQ(sim.truth().psi_rad, 0.0);
}

TEST(SimulatorBreakdown, AStateThatIsNotFiniteOrFasterThanARobotIsHeldAndFlagged) {
  Simulator sim(PlantConfig{}, ideal());
  PlantState init;
  init.theta_rad = 0.05;
  sim.reset(init);
  sim.advance(0.01);
  EXPECT_FALSE(sim.truth().diverged);
  PlantState bad = sim.state();
  bad.phi_left_dot_radps = 2.0 * Simulator::kBreakdownWheelRateRadps;  // no motor spins a wheel this fast
  sim.set_state(bad);
  sim.advance(0.01);
  EXPECT_TRUE(sim.diverged());
  EXPECT_TRUE(sim.truth().diverged);
  const PlantState held = sim.state();
  sim.advance(0.01);  // nothing moves any more: the run that sees the flag ends
  EXPECT_EQ(sim.state().x_m, held.x_m);
  Simulator nan_sim(PlantConfig{}, ideal());
  nan_sim.reset(init);
  PlantState n = nan_sim.state();
  n.theta_dot_radps = std::nan("");
  nan_sim.set_state(n);
  nan_sim.advance(0.01);
  EXPECT_TRUE(nan_sim.truth().diverged);
}

TEST(SimulatorBattery, InternalResistanceSagsUnderLoadAndTheChargeRunsDown) {
  Config cfg = seed_with(equal_motor_sets());
  cfg.sim.battery.internal_resistance_ohm = 0.5;
  cfg.sim.battery.capacity_ah = 0.0005;  // 1.8 C
  cfg.sim.battery.empty_voltage_v = 9.0;
  Simulator sim(plant_config(cfg), ideal());
  EXPECT_EQ(sim.sample().battery_v, 12.0);
  sim.command({-1.0, 1.0, true});  // stall current ~2 A per motor at first
  sim.advance(0.001);
  const double loaded = sim.sample().battery_v;
  // Battery current = sum duty x motor current; at stall each motor draws
  // about V / R_coil = 2 A, so the sag is at most 0.5 ohm x 4 A.
  EXPECT_LT(loaded, 12.0 - 1.5);
  EXPECT_GT(loaded, 12.0 - 2.1);  // tau_s / K = 2.01 A per motor at stall
  auto open_after = [&](int ticks) {
    sim.command({-1.0, 1.0, true});
    for (int i = 0; i < ticks; ++i) sim.advance(0.01);
    sim.command({0.0, 0.0, false});
    sim.advance(0.01);
    return sim.sample().battery_v;  // no load: the open-circuit voltage
  };
  const double v1 = open_after(50);
  const double v2 = open_after(50);
  EXPECT_LT(v1, 12.0);
  EXPECT_LT(v2, v1);
  EXPECT_GE(v2, 9.0);
}

TEST(SimulatorDeterminism, SameSeedSameSamples) {
  Config cfg;
  cfg.sim.imu.gyro_bias_walk_radps_rts = 1e-3;
  cfg.sim.battery.sensor_noise_v = 0.01;
  auto run = [&](std::uint64_t seed) {
    SimOptions o;
    o.seed = seed;
    Simulator sim(plant_config(cfg), o);
    std::vector<double> v;
    sim.command({0.1, 0.1, true});
    for (int i = 0; i < 50; ++i) {
      const SensorSample s = sim.sample();
      v.insert(v.end(), {s.gyro_radps[0], s.gyro_radps[1], s.accel_mps2[2], s.battery_v, static_cast<double>(s.enc_left)});
      sim.advance(0.01);
    }
    return v;
  };
  EXPECT_EQ(run(5), run(5));
  EXPECT_NE(run(5), run(6));
}

TEST(SimRandom, NormalDrawsHaveUnitVarianceAndFixedValues) {
  SimRandom r(123);
  std::vector<double> v;
  for (int i = 0; i < 40000; ++i) v.push_back(r.normal());
  const Stats s = stats(v);
  EXPECT_NEAR(s.mean, 0.0, 4.0 / std::sqrt(40000.0));
  EXPECT_NEAR(s.sd, 1.0, 4.0 / std::sqrt(80000.0));
  // mt19937_64's 10000th output for the default seed is fixed by the standard.
  std::mt19937_64 e;
  e.discard(9999);
  EXPECT_EQ(e(), 9981545732273789042ull);
}

}  // namespace
}  // namespace bb
