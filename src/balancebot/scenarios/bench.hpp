#pragma once
/// @file bench.hpp
/// Simulated identification experiments (issue 6), run by `balancebot sim`:
///
/// - `motor-test`: each motor on the bench with its wheel off the ground, as
///   the lab procedure is run on the real robot. The plant is one wheel-shaft
///   inertia I (motors.X.inertia_kgm2) driven by the motor
///       L di/dt = u V - R i - K w,    I dw/dt = K i - b w - tau_c sgn(w)
///   with R, K, b of motors.X (the electrical model: stall torque and no-load
///   speed follow as K V / R and K V / (K^2 + R b)), tau_c = sim.drive.coulomb_friction_nm,
///   the duty deadband sim.drive.deadband_duty, and the battery of sim.battery
///   (terminal voltage V_oc - R_int |u i|). The duty is held over each sample;
///   the linear part is integrated exactly (zero-order hold). The log has the
///   battery reading with sim.battery.sensor_noise_v, the current with
///   bench.motor.current_noise_a and .current_resolution_a, and the encoder
///   quantised to whole counts (direction motor_polarity x encoder_polarity).
///   Schedule (bench.motor): rest, levels max_duty k / levels stepped up,
///   a step down to max_duty / 2, rest, the same backwards, rest.
///   Writes DIR/motor_left.csv and DIR/motor_right.csv (`motor-id` input).
/// - `bifilar`: the body hung from two strings (bench.bifilar), released at
///   rest from the amplitude; the nonlinear pendulum (model/bifilar_pendulum.hpp)
///   seen by the gyro axis along the vertical with the sim.imu noise density
///   (bandwidth: half the logging rate unless sim.imu.bandwidth_hz), bias,
///   full scale and quantisation. Writes DIR/bifilar.csv (t,gyro; `inertia` input).
/// Both write their files only when the run has an output (a telemetry sink);
/// summary.json gets the true values to compare with.

#include "balancebot/analysis/motor_id.hpp"
#include "balancebot/config/config.hpp"
#include "balancebot/sim/random.hpp"
#include "balancebot/scenarios/scenario.hpp"

#include <utility>
#include <vector>

namespace bb {

/// (duty, duration) pairs of the bench run.
std::vector<std::pair<double, double>> motor_bench_schedule(const MotorBenchParams& p);

/// One motor's bench log; `side` 0 left, 1 right; stops at `max_duration_s`.
/// @throws std::invalid_argument for a motor the model cannot run (I <= 0, ...).
MotorLog simulate_motor_bench(const Config& plant, int side, SimRandom& rng, double max_duration_s);

/// The true values motor-id should recover, at the motor's nominal voltage.
struct MotorBenchTruth {
  double K = 0.0, R = 0.0, b = 0.0, I = 0.0;
  double tau_m_s = 0.0;             ///< I / (b + K^2/R)
  double stall_torque_nm = 0.0;     ///< K V / R
  double no_load_speed_radps = 0.0; ///< K V / (K^2 + R b)
};
MotorBenchTruth motor_bench_truth(const MotorParams& m);

/// The gyro trace of the bifilar test: {t, gyro} columns.
struct BifilarBenchRun {
  std::vector<double> t_s, gyro_radps;
  double true_inertia_kgm2 = 0.0;
  double mass_kg = 0.0;
};
BifilarBenchRun simulate_bifilar_bench(const Config& plant, SimRandom& rng, double duration_s);

ScenarioOutcome run_motor_test(ScenarioContext& ctx);
ScenarioOutcome run_bifilar(ScenarioContext& ctx);

}  // namespace bb
