#include "balancebot/core/filters.hpp"
#include "balancebot/core/text.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace bb {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

void require_dt(double dt_s) {
  require(std::isfinite(dt_s) && dt_s > 0.0, "filter: sample period must be finite and > 0, got " + num_text(dt_s));
}

}  // namespace

// ---------------------------------------------------------------- OutputLimiter

void OutputLimiter::set_limits(double lo, double hi) {
  require(std::isfinite(lo) && std::isfinite(hi), "filter: saturation limits must be finite");
  require(lo < hi, "filter: saturation needs lo < hi, got [" + num_text(lo) + ", " + num_text(hi) + "]");
  require(lo <= 0.0 && hi >= 0.0, "filter: saturation limits must bracket 0 (soft start ramps from 0)");
  enabled_ = true;
  lo_ = lo;
  hi_ = hi;
}

void OutputLimiter::set_soft_start(double seconds, double dt_s) {
  require_dt(dt_s);
  require(std::isfinite(seconds) && seconds >= 0.0, "filter: soft start time must be finite and >= 0");
  require(enabled_ || seconds == 0.0, "filter: soft start needs saturation limits (it ramps them)");
  ss_steps_ = static_cast<int>(std::lround(seconds / dt_s));
  step_ = 0;
}

double OutputLimiter::current_hi() const noexcept {
  if (step_ >= ss_steps_) return hi_;
  return hi_ * static_cast<double>(step_) / static_cast<double>(ss_steps_);
}

double OutputLimiter::current_lo() const noexcept {
  if (step_ >= ss_steps_) return lo_;
  return lo_ * static_cast<double>(step_) / static_cast<double>(ss_steps_);
}

double OutputLimiter::apply(double y) noexcept {
  saturated_ = 0;
  if (enabled_) {
    const double hi = current_hi();
    const double lo = current_lo();
    if (y > hi) {
      y = hi;
      saturated_ = 1;
    } else if (y < lo) {
      y = lo;
      saturated_ = -1;
    } else if (!(y == y)) {  // NaN: refuse to pass it to an actuator
      y = 0.0;
      saturated_ = 0;
    }
  }
  if (step_ < ss_steps_) ++step_;
  return y;
}

// ---------------------------------------------------------------- DiscreteFilter

DiscreteFilter::DiscreteFilter() {
  b_[0] = 1.0;
  a_[0] = 1.0;
}

DiscreteFilter::DiscreteFilter(std::span<const double> num, std::span<const double> den, double dt_s) {
  require_dt(dt_s);
  require(!den.empty() && den.size() <= static_cast<std::size_t>(kMaxFilterOrder + 1),
          "filter: denominator must have 1 to " + std::to_string(kMaxFilterOrder + 1) + " coefficients, got " +
              std::to_string(den.size()));
  require(!num.empty(), "filter: numerator is empty");
  require(num.size() <= den.size(), "filter: numerator of higher degree than denominator (not causal)");
  for (double c : num) require(std::isfinite(c), "filter: non-finite numerator coefficient");
  for (double c : den) require(std::isfinite(c), "filter: non-finite denominator coefficient");
  require(den[0] != 0.0, "filter: leading denominator coefficient is zero");
  n_ = static_cast<int>(den.size()) - 1;
  dt_ = dt_s;
  const std::size_t pad = den.size() - num.size();
  for (std::size_t i = 0; i < den.size(); ++i) {
    a_[i] = den[i] / den[0];
    b_[i] = i < pad ? 0.0 : num[i - pad] / den[0];
  }
}

double DiscreteFilter::march(double u) noexcept {
  for (int i = n_; i > 0; --i) {
    u_[static_cast<std::size_t>(i)] = u_[static_cast<std::size_t>(i - 1)];
    y_[static_cast<std::size_t>(i)] = y_[static_cast<std::size_t>(i - 1)];
  }
  u_[0] = u;
  double y = b_[0] * u;
  for (int i = 1; i <= n_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    y += b_[k] * u_[k] - a_[k] * y_[k];
  }
  y = lim_.apply(y);
  y_[0] = y;
  return y;
}

void DiscreteFilter::reset() noexcept {
  u_.fill(0.0);
  y_.fill(0.0);
  lim_.restart();
}

void DiscreteFilter::prefill(double u, double y) noexcept {
  u_.fill(u);
  y_.fill(y);
}

void DiscreteFilter::retune_from(const DiscreteFilter& proto) noexcept {
  const bool same_order = proto.n_ == n_;
  const double u = u_[0], y = y_[0];
  const auto uh = u_, yh = y_;
  const OutputLimiter lim = lim_;
  *this = proto;
  lim_ = lim;
  lim_.retune_from(proto.lim_);
  if (same_order) {
    u_ = uh;
    y_ = yh;
  } else {
    prefill(u, y);
  }
}

Polynomial DiscreteFilter::num() const { return Polynomial(b_.begin(), b_.begin() + n_ + 1); }
Polynomial DiscreteFilter::den() const { return Polynomial(a_.begin(), a_.begin() + n_ + 1); }

double DiscreteFilter::dc_gain() const {
  double nb = 0.0, na = 0.0;
  for (int i = 0; i <= n_; ++i) {
    nb += b_[static_cast<std::size_t>(i)];
    na += a_[static_cast<std::size_t>(i)];
  }
  if (na == 0.0) return nb >= 0.0 ? HUGE_VAL : -HUGE_VAL;
  return nb / na;
}

// ---------------------------------------------------------------- designs

DiscreteFilter tustin(const TransferFunction& continuous, double dt_s, std::optional<double> prewarp_radps) {
  require_dt(dt_s);
  Polynomial num = poly_trim(continuous.num);
  Polynomial den = poly_trim(continuous.den);
  require(!den.empty() && !(den.size() == 1 && den[0] == 0.0), "tustin: denominator is zero");
  require(num.size() <= den.size(), "tustin: continuous transfer function is not proper");
  require(den.size() <= static_cast<std::size_t>(kMaxFilterOrder + 1),
          "tustin: order " + std::to_string(den.size() - 1) + " exceeds " + std::to_string(kMaxFilterOrder));
  for (double c : num) require(std::isfinite(c), "tustin: non-finite numerator coefficient");
  for (double c : den) require(std::isfinite(c), "tustin: non-finite denominator coefficient");
  double c = 2.0 / dt_s;
  if (prewarp_radps) {
    const double w = *prewarp_radps;
    require(std::isfinite(w) && w > 0.0 && w * dt_s < std::numbers::pi,
            "tustin: pre-warp frequency must be in (0, pi/dt) rad/s, got " + num_text(w));
    c = w / std::tan(w * dt_s / 2.0);
  }
  // s^p -> c^p (z-1)^p (z+1)^(n-p) / (z+1)^n; the common (z+1)^n cancels.
  const std::size_t n = den.size() - 1;
  auto substitute = [&](const Polynomial& p) {
    Polynomial out(n + 1, 0.0);
    const std::size_t deg = p.size() - 1;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const std::size_t power = deg - i;
      Polynomial term{p[i] * std::pow(c, static_cast<double>(power))};
      for (std::size_t k = 0; k < power; ++k) term = poly_multiply(term, {1.0, -1.0});
      for (std::size_t k = 0; k < n - power; ++k) term = poly_multiply(term, {1.0, 1.0});
      out = poly_add(out, term);
    }
    return out;
  };
  const Polynomial nz = substitute(num);
  const Polynomial dz = substitute(den);
  require(dz[0] != 0.0, "tustin: transfer function has a pole at s = c (the Nyquist map's point at infinity)");
  return DiscreteFilter(nz, dz, dt_s);
}

namespace {
double lowpass_pole(double dt_s, double tau_s) {
  require_dt(dt_s);
  require(std::isfinite(tau_s) && tau_s > 0.0, "low-pass: time constant must be finite and > 0, got " + num_text(tau_s));
  return std::exp(-dt_s / tau_s);
}
}  // namespace

DiscreteFilter first_order_lowpass(double dt_s, double time_constant_s) {
  const double a = lowpass_pole(dt_s, time_constant_s);
  const double num[] = {1.0 - a, 0.0};
  const double den[] = {1.0, -a};
  return DiscreteFilter(num, den, dt_s);
}

DiscreteFilter first_order_lowpass_cutoff(double dt_s, double cutoff_hz) {
  require(std::isfinite(cutoff_hz) && cutoff_hz > 0.0, "low-pass: cut-off must be finite and > 0 Hz, got " + num_text(cutoff_hz));
  return first_order_lowpass(dt_s, 1.0 / (2.0 * std::numbers::pi * cutoff_hz));
}

DiscreteFilter first_order_highpass(double dt_s, double time_constant_s) {
  const double a = lowpass_pole(dt_s, time_constant_s);
  const double num[] = {a, -a};
  const double den[] = {1.0, -a};
  return DiscreteFilter(num, den, dt_s);
}

// ---------------------------------------------------------------- PID

DiscreteFilter pid_filter(const PidGains& gains, double dt_s) {
  const DiscreteTf h = pid_discrete_tf(gains, dt_s);
  return DiscreteFilter(h.num, h.den, dt_s);
}

Pid::Pid(const PidGains& gains, double dt_s) : spec_(gains), dt_(dt_s) {
  (void)pid_discrete_tf(gains, dt_s);  // validates: throws on a bad specification
}

double Pid::march(double e) noexcept {
  const double ts = dt_, tf = spec_.tf_s;
  const double p = spec_.kp * e;
  if (tf > 0.0) d_ = ((tf - ts) * d_ + spec_.kd * (e - e_prev_)) / tf;
  const double y = lim_.apply(p + i_ + d_);
  // Integrate for the next step unless that pushes further into saturation.
  const double di = spec_.ki * ts * e;
  const int sat = lim_.saturated();
  if (!((sat > 0 && di > 0.0) || (sat < 0 && di < 0.0))) i_ += di;
  e_prev_ = e;
  return y;
}

void Pid::reset() noexcept {
  i_ = 0.0;
  d_ = 0.0;
  e_prev_ = 0.0;
  lim_.restart();
}

}  // namespace bb
