#pragma once
/// @file bench_params.hpp
/// The optional `bench` section: the simulated laboratory measurements of
/// issue 6 (scenarios `motor-test` and `bifilar` of `balancebot sim`). Read
/// from the plant configuration, like `sim`. Noise the simulator already
/// models is taken from `sim` (battery-voltage noise sim.battery.sensor_noise_v,
/// the gyro's sim.imu.* noise density, bias, full scale and quantisation); the
/// current sensor, which the robot itself does not have, is declared here.

#include "balancebot/core/param_visitor.hpp"

namespace bb {

/// `bench.motor`: one motor on the bench, wheel off the ground.
struct MotorBenchParams {
  double sample_period_s = 0.001;       ///< logging period of the bench program
  int levels = 4;                       ///< duty levels per direction: max_duty k / levels, k = 1..levels
  double max_duty = 1.0;
  double hold_s = 15.0;                 ///< each level is held this long
  double rest_s = 1.0;                  ///< duty 0 (brake) at the start and between the directions
  double inductance_h = 0.0005;         ///< coil inductance (L / R = 0.08 ms: negligible next to tau_m)
  double current_noise_a = 0.005;       ///< white noise (1 sigma) of the current sensor
  double current_resolution_a = 0.001;  ///< current sensor quantisation step (0 = none)

  template <class V>
  void visit(V& v) {
    v.num("sample_period_s", sample_period_s, "s", Range::open_closed(0.0, 0.1), "Logging period of the simulated bench run.");
    v.integer("levels", levels, "", Range::closed(1, 20),
              "Duty levels per direction, max_duty k/levels for k = 1..levels, each stepped up from the last, then one step down to max_duty/2.");
    v.num("max_duty", max_duty, "", Range::open_closed(0.0, 1.0), "Largest |duty| of the bench run.");
    v.num("hold_s", hold_s, "s", Range::open_closed(0.0, kMaxConfiguredTimeS), "How long each duty level is held (long levels average the current noise down).");
    v.num("rest_s", rest_s, "s", Range::closed(0.0, kMaxConfiguredTimeS), "Duty 0 (brake) at the start, between the two directions and at the end.");
    v.num("inductance_h", inductance_h, "H", Range::non_negative(), "Coil inductance of the simulated motor (0 = none).");
    v.num("current_noise_a", current_noise_a, "A", Range::non_negative(), "White noise (standard deviation) of the motor-current reading.");
    v.num("current_resolution_a", current_resolution_a, "A", Range::non_negative(), "Quantisation step of the motor-current reading (0 = none).");
  }
};

enum class BenchAxis { pitch, roll, yaw };

/// The configuration key that holds the body's moment of inertia about `axis`
/// (through the centre of mass): what `balancebot inertia` tells the user to set.
inline const char* inertia_config_key(BenchAxis axis) {
  switch (axis) {
    case BenchAxis::pitch: return "robot.body_pitch_inertia_kgm2";
    case BenchAxis::roll: return "sim.body_roll_inertia_kgm2";
    case BenchAxis::yaw: return "robot.body_yaw_inertia_kgm2";
  }
  return "";
}

/// `bench.bifilar`: the body hung from two strings (scenario `bifilar`).
struct BifilarBenchParams {
  BenchAxis axis = BenchAxis::pitch;    ///< which body axis is vertical
  double mass_kg = 0.0;                 ///< hung mass; 0 = robot.body_mass_kg
  double string_length_m = 0.8;
  double separation_m = 0.15;
  double amplitude_rad = 0.35;          ///< initial twist
  double damping_ratio = 0.005;
  double sample_period_s = 0.01;        ///< gyro logging period

  template <class V>
  void visit(V& v) {
    v.choice("axis", axis, {{"pitch", BenchAxis::pitch}, {"roll", BenchAxis::roll}, {"yaw", BenchAxis::yaw}},
             "Body axis made vertical: pitch (true inertia robot.body_pitch_inertia_kgm2, gyro y), roll "
             "(sim.body_roll_inertia_kgm2, gyro x) or yaw (robot.body_yaw_inertia_kgm2, gyro z).");
    v.num("mass_kg", mass_kg, "kg", Range::non_negative(), "Hung mass; 0 = robot.body_mass_kg.");
    v.num("string_length_m", string_length_m, "m", Range::positive(), "Length L of each string.");
    v.num("separation_m", separation_m, "m", Range::positive(), "Distance d between the two strings (less than L).");
    v.num("amplitude_rad", amplitude_rad, "rad", Range::open_closed(0.0, 1.5), "Initial twist, released at rest.");
    v.num("damping_ratio", damping_ratio, "", Range::closed(0.0, 0.5), "Viscous damping ratio of the swing (air drag, string twist).");
    v.num("sample_period_s", sample_period_s, "s", Range::open_closed(0.0, 0.1), "Gyro logging period.");
  }
};

/// `bench`: simulated identification experiments.
struct BenchParams {
  MotorBenchParams motor;
  BifilarBenchParams bifilar;

  template <class V>
  void visit(V& v) {
    v.section("motor", motor, "Motor bench run of scenario motor-test (wheels off the ground).", Presence::optional);
    v.section("bifilar", bifilar, "Bifilar pendulum of scenario bifilar.", Presence::optional);
  }
};

}  // namespace bb
