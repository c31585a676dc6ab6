#pragma once
/// @file design.hpp
/// Everything `balancebot design` computes from a configuration: the linear
/// model, its discretisation, transfer functions and the controllers the robot
/// will run. Replaces the report's MATLAB design work (§II.B, Table IV).

#include "balancebot/control/cascade.hpp"
#include "balancebot/control/dare.hpp"
#include "balancebot/core/discrete_tf.hpp"
#include "balancebot/control/controller_config.hpp"
#include "balancebot/control/lqr_gain.hpp"
#include "balancebot/core/linear_system.hpp"
#include "balancebot/model/planar_model.hpp"

#include <complex>
#include <vector>

namespace bb {

/// The largest closed-loop matrix entry whose eigenvalues still decide |z| < 1
/// (an error of about 1e-16 of the entry: 1e-4 here).
inline constexpr double kResolvableClosedLoop = 1e12;

/// The PID cascade of report Fig. 1 / Table I on the discrete model (signs: cascade.hpp).
struct PidDesign {
  PidParams gains;                 ///< the gains in use (control.pid)
  DiscreteTf d1, d2, d3;           ///< pid(Kp, Ki, Kd, Tf, Ts) of theta, phi and heading
  std::vector<std::complex<double>> closed_loop_poles;  ///< plant + D1 + D2, discrete, descending modulus
  bool stable = false;             ///< all |z| < 1, and resolvable
  /// The largest |entry| of the closed loop's matrix. Double precision finds
  /// its eigenvalues to about 1e-16 of it, so past kResolvableClosedLoop (or
  /// not finite: a gain such as 1e308) the poles say nothing about |z| < 1
  /// and the verdict is UNSTABLE: no such gain is a design.
  double closed_loop_size = 0.0;
  bool resolvable = true;
  LoopMargins inner;               ///< of L(z) = -D1(z) G1d(z)
};

struct DesignResult {
  double dt_s = 0.0;
  LinearModel continuous;                          ///< A, B about upright
  DiscreteSystem discrete;                         ///< Ad, Bd (zero-order hold at dt)
  std::vector<std::complex<double>> open_loop_poles;  ///< eigenvalues of A (continuous)
  TransferFunction g1;                             ///< theta / u
  TransferFunction g2;                             ///< phi / theta
  LqrDesign lqr;
  PidDesign pid;
};

/// Runs the whole design for `config`.
/// @throws std::runtime_error when a design step fails: DareError (e.g. the LQR problem has
///   no stabilising solution), std::invalid_argument for a PID filter with Tf < dt/2.
DesignResult design(const ControllerConfig& config);

/// One row of MATLAB's `damp` for a discrete pole z at sample period Ts: the
/// equivalent continuous pole s = ln(z) / Ts, its natural frequency wn = |s|,
/// damping zeta = -Re(s) / |s| and time constant tau = 1 / (zeta wn) = -1 / Re(s).
/// z = 0 (a pure delay) has wn = inf, zeta = 1, tau = 0.
struct DampRow {
  std::complex<double> pole;   ///< z
  double magnitude = 0.0;      ///< |z|
  double damping = 0.0;        ///< zeta
  double natural_frequency_radps = 0.0;
  double time_constant_s = 0.0;  ///< inf for |z| = 1, negative for |z| > 1 (unstable)
};

/// damp(z, Ts) for each pole, sorted by natural frequency (then by imaginary part), as MATLAB.
/// @throws std::invalid_argument if dt_s is not finite and > 0.
std::vector<DampRow> damp(const std::vector<std::complex<double>>& poles, double dt_s);

/// Reference of a linear step response.
enum class StepTarget {
  theta,  ///< body-angle reference offset [rad] (PID: added to D2's output; LQR: u = -K (x - r e_theta))
  phi,    ///< wheel-position reference [rad] (PID: into D2; LQR: u = -K x + Nbar r)
};

/// One sample of the linear closed loop (the "linear model prediction").
struct LinearStepSample {
  double t_s = 0.0;
  double theta_rad = 0.0;
  double theta_dot_radps = 0.0;
  double phi_rad = 0.0;
  double phi_dot_radps = 0.0;
  double u = 0.0;          ///< duty, unsaturated (linear model)
  double reference = 0.0;  ///< the reference in use (the step starts at t = 0)
};

/// Step response of the discrete linear closed loop (ZOH model at control.dt_s with the
/// chosen controller) to a reference step of `amplitude` at t = 0 from rest, sampled every
/// dt for `duration_s` (inclusive of t = 0). Heading is not modelled (the planar model has no yaw).
/// @throws std::invalid_argument if duration_s is not finite and > 0 or amplitude non-finite;
///   std::runtime_error as design().
std::vector<LinearStepSample> linear_step_response(const ControllerConfig& config, ControllerKind controller, StepTarget target, double amplitude,
                                                   double duration_s);

/// How linear_response models the run.
struct LinearResponseOptions {
  /// false: the position loop is open, as in the step-theta scenario (PID: D2 gives
  /// no lean; LQR: no feedback of phi and phi_dot).
  bool position_loop = true;
  /// true: the LQR feeds back the estimator's rates as the control step does: the
  /// pitch rate through its first-order low-pass (estimation.theta_dot_cutoff_hz) and
  /// the wheel rate differenced and low-passed (phi_dot_cutoff_hz). The angles are
  /// exact (ideal sensors make the complementary filter exact). No effect on the PID,
  /// which uses no rate estimate.
  bool rate_filters = false;
};

/// Response of the same discrete linear closed loop from rest to a reference
/// sequence: `reference[k]` is the reference at tick k (t = k dt), e.g. the ramp
/// a run's control step made of its step (telemetry column ref_phi).
/// @throws std::invalid_argument if `reference` is empty or has a non-finite value,
///   or for a phi reference without the position loop; std::runtime_error as design().
std::vector<LinearStepSample> linear_response(const ControllerConfig& config, ControllerKind controller, StepTarget target,
                                              const std::vector<double>& reference, const LinearResponseOptions& options = {});

}  // namespace bb
