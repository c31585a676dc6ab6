#include "balancebot/planning/profile.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bb {

SmoothProfile::SmoothProfile(double distance, double v_max, double a_max) {
  if (!std::isfinite(distance) || !(v_max > 0.0) || !(a_max > 0.0) || !std::isfinite(v_max) || !std::isfinite(a_max)) return;
  sign_ = distance < 0.0 ? -1.0 : 1.0;
  length_ = std::abs(distance);
  if (length_ == 0.0) return;
  constexpr double pi = std::numbers::pi;
  const double t_full = pi * v_max / (2.0 * a_max);
  if (length_ >= v_max * t_full) {
    v_peak_ = v_max;
    t_ramp_ = t_full;
    t_cruise_ = (length_ - v_max * t_full) / v_max;
  } else {
    v_peak_ = std::sqrt(2.0 * a_max * length_ / pi);
    t_ramp_ = pi * v_peak_ / (2.0 * a_max);
    t_cruise_ = 0.0;
  }
}

ProfileSample SmoothProfile::at(double t) const {
  ProfileSample s;
  if (length_ == 0.0 || !(t > 0.0)) return s;
  constexpr double pi = std::numbers::pi;
  const double T = t_ramp_, v = v_peak_;
  const double ramp_len = 0.5 * v * T;
  const double w = pi / T;
  if (t >= duration()) {
    s.position = length_;
  } else if (t < T) {  // accelerating
    s.position = 0.5 * v * (t - std::sin(w * t) / w);
    s.velocity = 0.5 * v * (1.0 - std::cos(w * t));
    s.acceleration = 0.5 * v * w * std::sin(w * t);
  } else if (t < T + t_cruise_) {  // cruising
    s.position = ramp_len + v * (t - T);
    s.velocity = v;
  } else {  // decelerating: mirror image of the ramp
    const double u = duration() - t;
    s.position = length_ - 0.5 * v * (u - std::sin(w * u) / w);
    s.velocity = 0.5 * v * (1.0 - std::cos(w * u));
    s.acceleration = -0.5 * v * w * std::sin(w * u);
  }
  s.position = std::min(s.position, length_) * sign_;
  s.velocity *= sign_;
  s.acceleration *= sign_;
  return s;
}

}  // namespace bb
