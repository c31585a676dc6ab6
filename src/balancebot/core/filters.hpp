#pragma once
/// @file filters.hpp
/// Discrete filters designed from physical specifications, in the manner of
/// librobotcontrol's rc_filter: a transfer function in z that carries its own
/// fixed-capacity state, built by Tustin discretisation of a continuous transfer
/// function, as a first-order low-/high-pass from a time constant or cut-off, or
/// as a PID with a filtered derivative (MATLAB `pid(Kp, Ki, Kd, Tf, Ts)`, forward
/// Euler). Every filter offers output saturation with a saturated flag, soft
/// start and reset.
///
/// Construction validates the specification and throws std::invalid_argument
/// for anything that cannot be a working filter (non-finite coefficients, a
/// non-causal transfer function, Tf < Ts/2, ...). After construction, march()
/// never throws, never allocates and never reads a clock: it is safe in the
/// 100 Hz control step.

#include "balancebot/core/discrete_tf.hpp"
#include "balancebot/core/linear_system.hpp"

#include <array>
#include <optional>
#include <span>

namespace bb {

/// Largest filter order (degree of the denominator in z) a DiscreteFilter holds.
inline constexpr int kMaxFilterOrder = 4;

/// Output limits, soft start and the saturated flag shared by every filter.
///
/// Saturation clamps the output to [lo, hi] and sets saturated() to +1 (clamped
/// at hi) or -1 (clamped at lo), 0 otherwise. Soft start (as rc_filter) ramps the
/// limits linearly from 0 to [lo, hi] over the first `steps` marches after a reset,
/// so a controller's output grows gently after arming.
class OutputLimiter {
 public:
  /// @throws std::invalid_argument unless lo < hi, both finite, lo <= 0 <= hi.
  void set_limits(double lo, double hi);
  /// Ramp over `seconds` (rounded to whole periods of `dt_s`); 0 disables it.
  /// @throws std::invalid_argument if seconds < 0 or non-finite, dt_s <= 0, or no limits are set.
  void set_soft_start(double seconds, double dt_s);
  [[nodiscard]] bool has_limits() const { return enabled_; }
  [[nodiscard]] double lo() const { return lo_; }
  [[nodiscard]] double hi() const { return hi_; }
  /// Clamps y; counts one step of soft start.
  double apply(double y) noexcept;
  [[nodiscard]] int saturated() const { return saturated_; }
  /// True while the soft start ramp is still below the full limits.
  [[nodiscard]] bool soft_starting() const { return step_ < ss_steps_; }
  /// Ends a soft start now (full limits from the next apply()).
  void skip_soft_start() noexcept { step_ = ss_steps_; }
  void restart() noexcept {
    step_ = 0;
    saturated_ = 0;
  }
  /// Takes the limits and soft-start length of `proto`, keeping this one's
  /// progress through the soft start and its saturated flag (live tuning).
  void retune_from(const OutputLimiter& proto) noexcept {
    const int step = step_, sat = saturated_;
    *this = proto;
    step_ = step;
    saturated_ = sat;
  }
  /// Limits that would apply to the next call of apply().
  [[nodiscard]] double current_hi() const noexcept;
  [[nodiscard]] double current_lo() const noexcept;

 private:
  bool enabled_ = false;
  double lo_ = 0.0;
  double hi_ = 0.0;
  int ss_steps_ = 0;
  int step_ = 0;
  int saturated_ = 0;
};

/// A linear filter y/u = (b0 z^n + ... + bn) / (a0 z^n + ... + an), coefficients
/// in descending powers of z (MATLAB order), n <= kMaxFilterOrder, normalised to
/// a0 = 1. Difference equation: y[k] = sum_i b_i u[k-i] - sum_{i>=1} a_i y[k-i].
/// The output history holds the saturated output (as rc_filter), which keeps a
/// saturated filter from winding up.
class DiscreteFilter {
 public:
  /// y = u (order 0, gain 1): a placeholder, stated explicitly.
  DiscreteFilter();

  /// @param num numerator in z, descending; may be shorter than den (leading zeros implied)
  /// @param den denominator in z, descending; den[0] != 0, size in [1, kMaxFilterOrder + 1]
  /// @param dt_s sample period
  /// @throws std::invalid_argument for empty/oversized/non-finite coefficients,
  ///         num longer than den (not causal), den[0] == 0, or dt_s not > 0.
  DiscreteFilter(std::span<const double> num, std::span<const double> den, double dt_s);

  /// One step: feeds u[k], returns y[k] (saturated and soft-started if enabled).
  double march(double u) noexcept;
  /// Zero state, restart soft start, clear the saturated flag.
  void reset() noexcept;
  /// Sets the state as if input `u` and output `y` had held forever.
  void prefill(double u, double y) noexcept;

  OutputLimiter& limiter() { return lim_; }
  [[nodiscard]] const OutputLimiter& limiter() const { return lim_; }
  [[nodiscard]] int saturated() const { return lim_.saturated(); }

  [[nodiscard]] int order() const { return n_; }
  [[nodiscard]] double dt() const { return dt_; }
  /// Coefficients, descending powers of z, both of size order() + 1, den[0] = 1.
  [[nodiscard]] Polynomial num() const;
  [[nodiscard]] Polynomial den() const;
  /// H(z = 1); infinite for a pole at z = 1.
  [[nodiscard]] double dc_gain() const;
  [[nodiscard]] double last_output() const { return y_[0]; }
  /// Takes the coefficients and limits of `proto` (live tuning), keeping the
  /// input and output history, so the output continues without a jump; a
  /// filter of another order is prefilled with the last input and output.
  void retune_from(const DiscreteFilter& proto) noexcept;

 private:
  std::array<double, kMaxFilterOrder + 1> b_{};
  std::array<double, kMaxFilterOrder + 1> a_{};
  std::array<double, kMaxFilterOrder + 1> u_{};  ///< u[k], u[k-1], ...
  std::array<double, kMaxFilterOrder + 1> y_{};  ///< y[k], y[k-1], ...
  int n_ = 0;
  double dt_ = 1.0;
  OutputLimiter lim_;
};

/// Tustin (bilinear) discretisation of a continuous transfer function
/// num(s)/den(s): s = c (z - 1)/(z + 1) with c = 2/dt, or, with pre-warping at
/// omega (rad/s), c = omega / tan(omega dt / 2) so the discrete response matches
/// the continuous one exactly at omega.
/// @throws std::invalid_argument if the TF is not proper, its order exceeds
///         kMaxFilterOrder, dt <= 0, or omega is not in (0, pi/dt).
DiscreteFilter tustin(const TransferFunction& continuous, double dt_s,
                      std::optional<double> prewarp_radps = std::nullopt);

/// First-order low-pass 1/(tau s + 1), discretised with a matched pole so the
/// step response is exact at the samples: y[k] = a y[k-1] + (1 - a) u[k],
/// a = exp(-dt/tau), hence y[k] = 1 - exp(-(k+1) dt / tau) for a unit step.
/// @throws std::invalid_argument unless dt_s > 0 and time_constant_s > 0, both finite.
DiscreteFilter first_order_lowpass(double dt_s, double time_constant_s);
/// Same, from the -3 dB cut-off frequency: tau = 1 / (2 pi f_c).
DiscreteFilter first_order_lowpass_cutoff(double dt_s, double cutoff_hz);
/// First-order high-pass tau s/(tau s + 1), the complement of first_order_lowpass:
/// y[k] = a (y[k-1] + u[k] - u[k-1]); lowpass + highpass = 1 exactly.
/// @throws std::invalid_argument as first_order_lowpass.
DiscreteFilter first_order_highpass(double dt_s, double time_constant_s);

/// The PID's transfer function is design's pid_discrete_tf (core/discrete_tf.hpp):
/// MATLAB pid(Kp, Ki, Kd, Tf, Ts) with forward-Euler integrator and derivative,
///   C(z) = Kp + Ki Ts / (z - 1) + Kd (z - 1) / (Tf z + Ts - Tf),
/// refusing Tf < Ts/2 (the derivative pole z = 1 - Ts/Tf would leave the unit circle).

/// A DiscreteFilter holding pid_discrete_tf(gains, dt_s).
/// @throws std::invalid_argument as pid_discrete_tf.
DiscreteFilter pid_filter(const PidGains& gains, double dt_s);

/// A PID controller with the linear response of pid_discrete_tf, computed
/// in parallel form so integration can be frozen in the saturated direction
/// (anti-windup): with e the input (error),
///   P[k] = Kp e[k]
///   I[k] = I[k-1] + Ki Ts e[k-1]            (forward Euler, frozen while saturated in that direction)
///   D[k] = ((Tf - Ts) D[k-1] + Kd (e[k] - e[k-1])) / Tf
///   y[k] = clamp(P[k] + I[k] + D[k])
/// While the output is within its limits, y equals the TF's response exactly.
class Pid {
 public:
  Pid() = default;  ///< all gains zero: output 0
  /// @throws std::invalid_argument as pid_discrete_tf (non-finite gains, dt_s <= 0, Tf < Ts/2).
  Pid(const PidGains& gains, double dt_s);

  double march(double error) noexcept;
  void reset() noexcept;
  OutputLimiter& limiter() { return lim_; }
  [[nodiscard]] const OutputLimiter& limiter() const { return lim_; }
  [[nodiscard]] int saturated() const { return lim_.saturated(); }
  [[nodiscard]] double integral() const { return i_; }
  [[nodiscard]] const PidGains& gains() const { return spec_; }
  [[nodiscard]] double dt() const { return dt_; }
  [[nodiscard]] DiscreteTf transfer_function() const { return pid_discrete_tf(spec_, dt_); }
  /// Takes the gains, period and limits of `proto` (live tuning), keeping the
  /// integral and derivative terms and the last error: the integral term I is
  /// already scaled by Ki, so a gain change does not make the output jump.
  void retune_from(const Pid& proto) noexcept {
    spec_ = proto.spec_;
    dt_ = proto.dt_;
    lim_.retune_from(proto.lim_);
  }

 private:
  PidGains spec_{0.0, 0.0, 0.0, 1.0};
  double dt_ = 1.0;
  double i_ = 0.0;       ///< integral term I[k] (already multiplied by Ki Ts)
  double d_ = 0.0;       ///< derivative term D[k-1]
  double e_prev_ = 0.0;  ///< e[k-1]
  OutputLimiter lim_;
};

}  // namespace bb
