#pragma once
/// @file control_step.hpp
/// The 100 Hz control step (report §II.B, §III.B): the same function runs in the
/// simulator and on the robot.
///
///   sensor sample -> estimation (estimation/estimator.hpp)
///                 -> references (hold / position / velocity, heading / turn rate, RC sticks)
///                 -> controllers: balance u1 (PID cascade D1/D2, or LQR u = -K (x - x_ref))
///                                 and heading u3 (D3)
///                 -> mixing (eq. 32: left = u1 - u3, right = u1 + u3), battery
///                    compensation (x V_nominal / V_battery), saturation, motor polarity
///                 -> safety (control/safety.hpp): motors off unless armed
///
/// control_step() is a plain function of (ControlConstants, ControlState,
/// SensorSample, ControlReference): no heap allocation, no exceptions, no I/O,
/// no clock reads. Everything that can fail (configuration, filter design, the
/// LQR Riccati solution) fails once, in make_control_constants().
///
/// Signs (docs/architecture.md, Conventions): duty u > 0 drives forward; in the linear model
/// B(theta_dot) < 0, so a forward lean (theta > 0) is caught by u > 0:
///   D1: u1 = D1(theta - theta_ref)                 (Table I gains positive)
///   D2: theta_ref = D2(phi_ref - phi) + trim + theta_offset
///   D3: u3 = D3(psi_ref - psi); u3 > 0 speeds the right wheel, turning
///       counter-clockwise (REP-103 psi increases).
///   LQR: u1 = -K (x - x_ref) + u_ff, x_ref = [theta_offset, 0, phi_ref, phi_dot_ref],
///        u_ff = (damping / torque_gain V_nom) phi_dot_ref, the duty that holds a
///        constant wheel speed against the back-EMF. For a constant position
///        reference this is N̄ r with N̄ = K [0 0 1 0]' (control/lqr_gain.hpp).

#include "balancebot/control/control_params.hpp"
#include "balancebot/control/controller_config.hpp"
#include "balancebot/control/fault_detect.hpp"
#include "balancebot/control/recovery.hpp"
#include "balancebot/core/filters.hpp"
#include "balancebot/control/safety.hpp"
#include "balancebot/estimation/estimator.hpp"
#include "balancebot/estimation/odometry.hpp"
#include "balancebot/hal/hal.hpp"

#include <array>
#include <cstdint>

namespace bb {

/// How the forward channel is referenced.
enum class LinearRef : std::uint8_t {
  hold,      ///< stay where the robot was when this mode began (or when armed)
  position,  ///< wheel travel position_m = r phi (from where the encoders read 0), approached at drive.max_speed_mps
  velocity,  ///< forward speed velocity_mps, reached at drive.max_accel_mps2 (phi_ref integrates it)
  none,      ///< no position loop: body-angle reference theta_offset_rad only (step-theta)
  path,      ///< travelled distance d of odometry (report eq. 44, §II.C.4): position_m is the
             ///< reference of d and velocity_mps its rate (a planner's profile); the outer loop
             ///< acts on (position_m - d) / r in place of phi_ref - phi
};

/// How the heading channel is referenced.
enum class TurnRef : std::uint8_t {
  hold,     ///< keep the heading of when this mode began (or when armed)
  heading,  ///< heading_rad (estimator frame, 0 where the encoders read 0)
  rate,     ///< turn rate turn_rate_radps, + counter-clockwise
  path,     ///< odometry heading (model odometry.model, eq. 45): heading_rad is the reference of
            ///< the odometry heading and turn_rate_radps its rate; the loop is planning.heading
            ///< (plus the yaw-rate feedforward) in place of D3 on the estimator's heading
};

/// What the robot is asked to do this tick (planning, RC or a scenario sets it).
struct ControlReference {
  LinearRef linear = LinearRef::hold;
  double position_m = 0.0;
  double velocity_mps = 0.0;
  double theta_offset_rad = 0.0;  ///< added to the body-angle reference
  TurnRef turn = TurnRef::hold;
  double heading_rad = 0.0;
  double turn_rate_radps = 0.0;
  bool use_rc = false;  ///< RC sticks give velocity and turn rate (overriding the above); link loss -> hold
  bool arm = false;     ///< arm command (level; acts on the rising edge)
  bool disarm = false;  ///< disarm command (level)
  bool deadline_fault = false;  ///< the runtime saw too many consecutive overruns: disarm (reason deadline_overrun)
  /// A ground station driving the robot went silent mid-drive (its deadman ran
  /// out after a moving command): the same reaction as an RC link loss (rc_hold,
  /// reasons rc_link_lost, rc_timeout; rc_link_restored when it is cleared).
  bool remote_lost = false;
};

/// Everything derived once from the configuration.
struct ControlConstants {
  double dt_s = 0.01;
  ControllerKind controller = ControllerKind::pid;
  EstimatorConstants estimator;
  SafetyConstants safety;
  FaultDetectConstants detect;      ///< redundancy detectors (control/fault_detect.hpp)
  double stop_dv_radps = 0.0;       ///< controlled stop: wheel-speed reference change per tick
  double stop_dw_radps = 0.0;       ///< controlled stop: turn-rate reference change per tick
  Pid d1, d2, d3;                   ///< prototypes with limits (copied into the state)
  double theta_trim_rad = 0.0;
  std::array<double, 4> lqr_k{};    ///< u = -K x, state order [theta, theta_dot, phi, phi_dot]
  double lqr_nbar = 0.0;            ///< N̄ for a wheel-angle reference (rad)
  double velocity_ff = 0.0;         ///< duty per rad/s of wheel speed at V_nom
  double duty_max = 1.0;
  double turn_duty_max = 0.5;       ///< |u3| limit: balance keeps at least half the duty range
  double max_lean_rad = 0.25;       ///< |theta_ref| limit of the PID outer loop
  double v_nominal = 12.0;
  int motor_polarity_left = 1, motor_polarity_right = 1;
  double wheel_radius_m = 0.04;
  double rc_deadzone = 0.05;
  double max_speed_mps = 0.5;
  double max_accel_mps2 = 1.0;
  double max_turn_rate_radps = 2.0;
  DiscreteFilter accel_angle_lp;    ///< for the estimate-vs-accelerometer check
  WheelGeometry odo_geometry;       ///< odometry's wheel geometry (odometry section)
  OdometryParams odo_params;
  int encoder_polarity_left = 1, encoder_polarity_right = 1;
  Pid d3_path;                      ///< heading loop on the odometry heading (planning.heading)
  Pid d2_path;                      ///< PID outer loop on the travelled distance (planning.distance)
  double yaw_ff = 0.0;              ///< differential duty per rad/s of planned yaw rate (0 = off)
  RecoveryConstants recovery;       ///< large-angle recovery (control/recovery.hpp)
  PlanarCoefficients model;         ///< the planar model: the IMU bridge's prediction (safety.imu_bridge_s)
};

/// Everything derived from the controller's sections of the configuration:
/// the estimator's (make_estimator_constants), the safety machine's, the
/// filters and PIDs, and the LQR of upright_lqr() (control/lqr_gain.hpp).
/// @throws std::invalid_argument / std::runtime_error (DareError) if the
///         configuration cannot give working filters or the LQR design fails.
ControlConstants make_control_constants(const ControllerConfig& config);

/// All state of the control step.
struct ControlState {
  EstimatorState est;
  SafetyState safety;
  Pid d1, d2, d3;
  OutputLimiter balance_limit;  ///< |u1| <= duty_max with the soft-start ramp
  DiscreteFilter accel_angle_lp;
  double phi_ref_rad = 0.0;
  double phi_dot_ref_radps = 0.0;
  double psi_ref_rad = 0.0;
  double theta_ref_rad = 0.0;
  LinearRef last_linear = LinearRef::hold;
  TurnRef last_turn = TurnRef::hold;
  double last_imu_t_s = -1e300;
  std::array<double, 3> last_gyro{}, last_accel{};
  bool have_last_imu = false;
  double u1 = 0.0, u3 = 0.0;
  std::uint64_t ticks = 0;
  OdometryTracker odo;              ///< the three odometry models, all updated every tick
  Pid d3_path, d2_path;
  FaultDetectState detect;
  std::array<double, 2> duty_forward_prev{};  ///< last command per wheel, + forward (0 when off)
  bool motors_enabled_prev = false;
  double ref_speed_radps = 0.0;     ///< rate of phi_ref last tick (where a controlled stop starts from)
  double ref_turn_radps = 0.0;      ///< rate of psi_ref last tick
  bool stopping = false;            ///< a hold's controlled stop is under way (or done)
  double stop_v_radps = 0.0, stop_w_radps = 0.0;
  bool recovering = false;          ///< the recovery law has the balance channel (control/recovery.hpp)
  bool one_wheel = false;           ///< the LQR balances on one wheel (a dead motor): its references were moved to the robot
  double settle_v_radps = 0.0;      ///< after a recovery: wheel-speed reference falling to 0 (hold)
};

ControlState make_control_state(const ControlConstants& c);

/// Starts the state already armed (no soft start) with the estimator initialised
/// on the next sample: for simulated scenarios that begin with the robot balancing
/// (e.g. tilt-recovery). The gyro bias is taken as calibrated at its current value.
void force_armed(const ControlConstants& c, ControlState& s) noexcept;

/// RC stick with dead zone: 0 inside |x| < dz, then (|x| - dz)/(1 - dz) with
/// the sign of x, clamped to [-1, 1]; NaN reads 0.
double rc_stick(double x, double deadzone) noexcept;

/// What one tick computed: the command and everything the runtime logs
/// (runtime/telemetry_map.hpp maps it to telemetry columns).
struct ControlOutputs {
  ActuatorCommand command;   ///< duties as wired (polarity applied); motors_enabled false when disarmed
  Estimate estimate;         ///< the estimator's state after this tick
  Pose2 pose;                ///< odometry, model in use (odometry.model)
  double distance_m = 0.0;   ///< odometry travelled distance d (report eq. 44)
  Pose2 arc, icr, gyro;      ///< odometry, each of the three models
  double u_balance = 0.0;    ///< u1, before mixing and battery compensation
  double u_turn = 0.0;       ///< u3 (left = u1 - u3, right = u1 + u3)
  SafetyMode mode = SafetyMode::disarmed;
  SafetyReason reason = SafetyReason::startup;
  unsigned warnings = 0;     ///< SafetyWarning bits
  std::uint32_t detected = 0;  ///< reason_bit of every fault detected this tick
  double ref_theta_rad = 0.0;
  double ref_phi_rad = 0.0;
  double ref_psi_rad = 0.0;
  double ref_v_mps = 0.0;
  double ref_d_m = __builtin_nan("");  ///< travelled-distance reference; NaN unless following a path
  bool recovering = false;   ///< the balance duty came from the recovery law this tick
};

/// One control tick.
ControlOutputs control_step(const ControlConstants& c, ControlState& s, const SensorSample& in,
                            const ControlReference& ref) noexcept;

}  // namespace bb
