#pragma once
/// @file profile.hpp
/// Smooth point-to-point motion profile in one coordinate (distance or heading):
/// a trapezoid in velocity whose ramps are half-cosines, so the acceleration is
/// continuous (sinusoidal, peak a_max) and the jerk bounded.
///
/// Ramp of duration T to speed v: v(t) = v (1 - cos(pi t / T)) / 2, peak
/// acceleration pi v / (2 T) = a_max, so T = pi v / (2 a_max), distance v T / 2.
/// A move of length D reaches the cruise speed v_max when D >= v_max T; otherwise
/// its peak speed is v_p = sqrt(2 a_max D / pi) (two ramps, no cruise).

namespace bb {

struct ProfileSample {
  double position = 0.0;      ///< displacement from the start (signed like the move)
  double velocity = 0.0;
  double acceleration = 0.0;
};

class SmoothProfile {
 public:
  SmoothProfile() = default;
  /// A move of signed length `distance` with limits v_max > 0, a_max > 0.
  /// Non-positive or non-finite limits give a zero-length move.
  SmoothProfile(double distance, double v_max, double a_max);

  /// Sample at time t since the start (clamped to [0, duration]).
  [[nodiscard]] ProfileSample at(double t) const;
  [[nodiscard]] double duration() const { return 2.0 * t_ramp_ + t_cruise_; }
  [[nodiscard]] double distance() const { return sign_ * length_; }
  [[nodiscard]] double peak_velocity() const { return v_peak_; }

 private:
  double sign_ = 1.0;
  double length_ = 0.0;
  double v_peak_ = 0.0;
  double t_ramp_ = 0.0;
  double t_cruise_ = 0.0;
};

}  // namespace bb
