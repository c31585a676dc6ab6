#include "balancebot/core/discrete_tf.hpp"
#include "balancebot/core/text.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace bb {

DiscreteTf pid_discrete_tf(const PidGains& g, double dt_s) {
  const double kp = g.kp, ki = g.ki, kd = g.kd, tf = g.tf_s, ts = dt_s;
  if (!std::isfinite(kp) || !std::isfinite(ki) || !std::isfinite(kd))
    throw std::invalid_argument("pid_discrete_tf: gains must be finite");
  if (!std::isfinite(ts) || !(ts > 0.0)) throw std::invalid_argument("pid_discrete_tf: sample period must be finite and > 0");
  if (!std::isfinite(tf) || tf < ts / 2.0)
    throw std::invalid_argument("pid_discrete_tf: derivative filter Tf = " + num_text(tf) +
                                " s must be finite and at least Ts/2 = " + num_text(ts / 2.0) + " s");

  DiscreteTf h;
  h.dt_s = ts;
  const Polynomial integ_den{1.0, -1.0};              // z - 1
  const Polynomial filt_den{1.0, ts / tf - 1.0};      // (Tf z + Ts - Tf) / Tf
  if (kd == 0.0 && ki == 0.0) {
    h.num = {kp};
    h.den = {1.0};
  } else if (kd == 0.0) {
    // Kp + Ki Ts / (z - 1)
    h.num = {kp, ki * ts - kp};
    h.den = integ_den;
  } else if (ki == 0.0) {
    // Kp + (Kd/Tf)(z - 1) / (z + Ts/Tf - 1)
    h.num = poly_add(poly_scale(filt_den, kp), poly_scale(integ_den, kd / tf));
    h.den = filt_den;
  } else {
    // [Kp (z-1)(z + Ts/Tf - 1) + Ki Ts (z + Ts/Tf - 1) + (Kd/Tf)(z-1)^2] / ((z-1)(z + Ts/Tf - 1))
    const Polynomial both = poly_multiply(integ_den, filt_den);
    h.num = poly_add(poly_add(poly_scale(both, kp), poly_scale(filt_den, ki * ts)),
                     poly_scale(poly_multiply(integ_den, integ_den), kd / tf));
    h.den = both;
  }
  return h;
}

std::complex<double> evaluate(const DiscreteTf& h, std::complex<double> z) { return poly_eval(h.num, z) / poly_eval(h.den, z); }

std::complex<double> frequency_response(const DiscreteTf& h, double omega_radps) {
  return evaluate(h, std::polar(1.0, omega_radps * h.dt_s));
}

DiscreteTf series(const DiscreteTf& h1, const DiscreteTf& h2) {
  if (h1.dt_s != h2.dt_s) throw std::invalid_argument("series: transfer functions have different sample periods");
  return {poly_multiply(h1.num, h2.num), poly_multiply(h1.den, h2.den), h1.dt_s};
}

double dc_gain(const DiscreteTf& h) {
  const double n = poly_eval(h.num, 1.0).real();
  const double d = poly_eval(h.den, 1.0).real();
  if (d == 0.0) return n == 0.0 ? std::numeric_limits<double>::quiet_NaN() : std::copysign(std::numeric_limits<double>::infinity(), n);
  return n / d;
}

}  // namespace bb
