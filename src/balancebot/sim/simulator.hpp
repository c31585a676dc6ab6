#pragma once
/// @file simulator.hpp
/// The simulated robot behind the hardware interface of hal/hal.hpp: a Plant
/// (sim/plant.hpp) integrated with fixed-step RK4 at `sim.physics_rate_hz`,
/// sensor models (encoders, IMU at its mounting point, battery voltage, RC),
/// scheduled faults (sim/faults.hpp) and ground truth.
///
/// Use, once per control tick of length dt (SimBackend, sim/sim_backend.hpp, does this for the runtime):
///
///   bb::Simulator sim(plant_config, {.seed = 7, .control_dt_s = dt});
///   sim.reset(initial_state);                 // optional; default: upright at rest
///   for (...) {
///     const bb::SensorSample s = sim.sample(); // sensors at time t
///     sim.command(step(s));                    // held until the next command
///     sim.advance(dt);                         // physics sub-steps over [t, t + dt)
///   }
///
/// Sensors (body frame: x forward, y left, z up along the body; docs/architecture.md):
/// - encoders: counts = encoder_polarity * round((phi_i - theta) * cpr / 2 pi),
///   zeroed at reset() (wheel angle relative to the body, report eq. 25);
/// - gyro = (-sin(theta) psi_dot, theta_dot, cos(theta) psi_dot) (+ errors);
/// - accel = specific force a - g at the IMU point p = axle + R_body offset,
///   a = a_axle + alpha x p + omega x (omega x p) (+ errors); upright at rest
///   it reads (0, 0, +g), leaning forward by theta at rest accel_x = -g sin(theta);
/// - errors (sim.imu): white noise sigma = density sqrt(bandwidth), constant
///   bias, bias random walk, saturation at the full scale, 16-bit quantisation;
/// - battery voltage: open-circuit voltage minus internal-resistance drop, plus noise;
/// - RC: whatever set_rc() last gave, or link down under an rc-loss fault.
///
/// Every random draw comes from one SimRandom seeded with `seed`, in a fixed
/// order, so a run is reproducible bit for bit.
///
/// Fall-over: when |theta| reaches sim.ground_contact_angle_rad the body lies
/// on the ground: the time is recorded (interpolated between sub-steps), theta
/// is held at the contact angle, the body stays where it fell and every speed
/// is zero at the contact. The simulation goes on: the body lies still while
/// the wheels, off the ground, spin freely on their axles, each driven by its
/// motor (J_i w_dot = motor torque, the same motor model as upright, with the
/// body still), so a run shows what the motors do after a fall (encoders count
/// the spin; the IMU reads the lying pose at rest).

#include "balancebot/hal/backend.hpp"
#include "balancebot/hal/hal.hpp"
#include "balancebot/sim/faults.hpp"
#include "balancebot/sim/plant.hpp"
#include "balancebot/sim/random.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace bb {

struct SimOptions {
  std::uint64_t seed = 1;       ///< seeds every random draw
  double control_dt_s = 0.01;   ///< control period: sets the default IMU noise bandwidth (half the control rate)
  bool sensor_errors = true;    ///< false: ideal IMU and battery readings (no noise, bias, saturation, quantisation)
};

class Simulator {
 public:
  /// @param plant_config the simulated robot: `robot`, `motors` and `sim` sections.
  explicit Simulator(const PlantConfig& plant_config, const SimOptions& options = {});

  /// Starts over at `initial` (time 0, encoders zeroed at this pose, faults kept).
  void reset(const PlantState& initial);

  /// All sensors at the current time (call once per control tick, before command()).
  SensorSample sample();

  /// Command held over the following advance() calls.
  void command(const ActuatorCommand& cmd);

  /// Integrates the physics over dt_s with round(dt_s * physics_rate_hz)
  /// (at least 1) equal RK4 sub-steps, the command held.
  void advance(double dt_s);

  /// Ground truth now.
  [[nodiscard]] GroundTruth truth() const;
  [[nodiscard]] const PlantState& state() const { return state_; }
  /// Replaces the mechanical state (encoders not re-zeroed). A state off the
  /// ground (|theta| below the contact angle) after a fall is the robot picked
  /// up: the full dynamics run again (fall_time_s() keeps the first fall).
  void set_state(const PlantState& s) {
    state_ = s;
    trig_age_ = kTrigRefresh;
    if (fallen_ && std::abs(s.theta_rad) < sp_.ground_contact_angle_rad) fallen_ = false;
  }
  /// The body held by a hand at `s` (set_state), still in the world but for
  /// the hand's pitch acceleration `theta_ddot_radps2`: until the next
  /// advance() the IMU reads the held motion (axle at rest, the body turning
  /// as the hand turns it), not the free dynamics' acceleration of a body that
  /// is let go. A robot held at 0.85 rad reads gravity, as a real one does.
  void hold(const PlantState& s, double theta_ddot_radps2) {
    set_state(s);
    held_ = true;
    held_theta_ddot_ = theta_ddot_radps2;
  }
  [[nodiscard]] double time_s() const { return t_; }

  /// Instantaneous horizontal push on the body (N s, + forward) at `height_m`
  /// above the axle (default: the centre of mass).
  void apply_impulse(double impulse_ns);
  void apply_impulse(double impulse_ns, double height_m);

  /// Schedules a fault (times relative to the run's start).
  void schedule(const FaultEvent& event);
  /// Bit mask (fault_bit) of the faults active at the current tick.
  [[nodiscard]] std::uint32_t active_faults() const;

  /// RC channels the next samples report (clamped to [-1, 1]) and the link state.
  void set_rc(const std::array<double, kRcChannels>& channels, bool link_valid);

  [[nodiscard]] bool fallen() const { return fallen_; }
  /// The integration broke down (a state not finite, or moving faster than
  /// any robot of this class can: see kBreakdown*): from then on the state is
  /// held and truth().diverged is set, so the run ends as a failure.
  [[nodiscard]] bool diverged() const { return diverged_; }
  [[nodiscard]] double diverged_at_s() const { return diverged_at_s_; }

  /// Rates past which a sub-step's result is a numerical breakdown, not
  /// motion: the seed motors spin a free wheel at about 40 rad/s, a body
  /// falling from upright reaches about 12 rad/s.
  static constexpr double kBreakdownBodyRateRadps = 1000.0;
  static constexpr double kBreakdownWheelRateRadps = 10000.0;
  static constexpr double kBreakdownSpeedMps = 1000.0;
  /// Time at which the body touched the ground (NaN if it has not).
  [[nodiscard]] double fall_time_s() const { return fall_time_s_; }
  /// Battery voltage the motors see now (open circuit minus internal drop).
  [[nodiscard]] double battery_voltage_v() const;
  /// Energy of the mechanical state [J] (Plant::energy).
  [[nodiscard]] double energy_j() const { return plant_.energy(state_); }
  [[nodiscard]] const Plant& plant() const { return plant_; }
  [[nodiscard]] const ActuatorCommand& last_command() const { return cmd_; }

 private:
  struct Scheduled {
    FaultEvent event;
    bool fired = false;
  };
  [[nodiscard]] bool active(const FaultEvent& e) const;
  [[nodiscard]] DriveInput drive_input() const;
  void lying_wheels_step(const DriveInput& in, double h);
  [[nodiscard]] double open_circuit_v() const;
  void imu_reading(SensorSample& s);
  double imu_channel(double truth, double sigma, double& bias, double walk_sigma, double full_scale);

  static constexpr int kTrigRefresh = 32;  // sub-steps between exact sin/cos of theta, psi

  Plant plant_;
  Plant::Trig trig_{};
  int trig_age_ = kTrigRefresh;  // >= kTrigRefresh: trig_ must be recomputed
  bool held_ = false;             // hold(): the IMU sees the hand's motion until advance()
  double held_theta_ddot_ = 0.0;
  SimParams sp_;
  SimOptions opt_;
  SimRandom rng_;
  PlantState state_;
  ActuatorCommand cmd_;
  double t_ = 0.0;
  double last_sample_t_ = 0.0;
  bool sampled_ = false;
  bool fallen_ = false;
  bool diverged_ = false;
  double diverged_at_s_ = 0.0;
  /// The sub-step from (x0_m, y0_m) to `after` over `h` s is a breakdown.
  static bool breaks_down(double x0_m, double y0_m, const PlantState& after, double h);
  double fall_time_s_ = __builtin_nan("");
  std::array<double, 2> enc_zero_rad_{};
  std::array<std::int64_t, 2> enc_jump_{};
  std::array<std::int64_t, 2> enc_last_{};
  std::array<double, 3> gyro_bias_{};
  std::array<double, 3> accel_bias_{};
  SensorSample last_good_{};
  SensorSample stuck_{};
  bool stuck_captured_ = false;
  std::array<double, kRcChannels> rc_{};
  bool rc_valid_ = false;
  double charge_used_c_ = 0.0;
  double battery_current_a_ = 0.0;
  std::vector<Scheduled> faults_;
};

/// The hand of a held start: pins the body at `held` (upright at rest unless
/// given) on every tick before `release_s`, then lets go.
inline void hold_before_release(Simulator& sim, double t_s, double release_s, const PlantState& held = PlantState{}) {
  if (t_s < release_s - 1e-9) sim.hold(held, 0.0);
}

}  // namespace bb
