#include "balancebot/model/bifilar_pendulum.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace bb {

double bifilar_acceleration(const BifilarPendulum& p, double psi, double psi_dot) {
  const double r = 0.5 * p.separation_m;
  const double s = std::sin(0.5 * psi);
  const double h = std::sqrt(p.string_length_m * p.string_length_m - 4.0 * r * r * s * s);
  const double z1 = r * r * std::sin(psi) / h;
  const double z2 = (r * r * std::cos(psi) + z1 * z1) / h;
  const double k = p.mass_kg * p.gravity_mps2 * r * r / p.string_length_m;
  const double c = 2.0 * p.damping_ratio * std::sqrt(k * p.inertia_kgm2);
  return -(p.mass_kg * z1 * z2 * psi_dot * psi_dot + p.mass_kg * p.gravity_mps2 * z1 + c * psi_dot) /
         (p.inertia_kgm2 + p.mass_kg * z1 * z1);
}

std::vector<double> bifilar_rate_trace(const BifilarPendulum& p, double amplitude_rad, double duration_s, double dt_s,
                                       int substeps) {
  auto pos = [](double v, const char* what) {
    if (!std::isfinite(v) || v <= 0.0) throw std::invalid_argument(std::string("bifilar: ") + what + " must be > 0");
  };
  pos(p.mass_kg, "mass");
  pos(p.inertia_kgm2, "inertia");
  pos(p.string_length_m, "string length");
  pos(p.separation_m, "separation");
  pos(p.gravity_mps2, "gravity");
  pos(duration_s, "duration");
  pos(dt_s, "sample period");
  if (!(p.damping_ratio >= 0.0 && p.damping_ratio < 1.0)) throw std::invalid_argument("bifilar: damping ratio must be in [0, 1)");
  if (!(p.separation_m < p.string_length_m)) throw std::invalid_argument("bifilar: separation must be less than the string length");
  if (!(amplitude_rad > 0.0 && amplitude_rad <= std::numbers::pi / 2)) throw std::invalid_argument("bifilar: amplitude must be in (0, pi/2]");
  if (substeps < 1) throw std::invalid_argument("bifilar: substeps must be >= 1");
  const auto n = static_cast<std::size_t>(std::floor(duration_s / dt_s + 1e-9)) + 1;
  std::vector<double> rate;
  rate.reserve(n);
  double psi = amplitude_rad, w = 0.0;
  const double h = dt_s / substeps;
  for (std::size_t k = 0; k < n; ++k) {
    rate.push_back(w);
    for (int s = 0; s < substeps; ++s) {
      const double a1 = bifilar_acceleration(p, psi, w);
      const double a2 = bifilar_acceleration(p, psi + 0.5 * h * w, w + 0.5 * h * a1);
      const double a3 = bifilar_acceleration(p, psi + 0.5 * h * (w + 0.5 * h * a1), w + 0.5 * h * a2);
      const double a4 = bifilar_acceleration(p, psi + h * (w + 0.5 * h * a2), w + h * a3);
      psi += h * w + h * h / 6.0 * (a1 + a2 + a3);
      w += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
    }
  }
  return rate;
}

double bifilar_exact_period(const BifilarPendulum& p0, double amplitude_rad, int steps_per_half) {
  BifilarPendulum p = p0;
  p.damping_ratio = 0.0;
  (void)bifilar_rate_trace(p, amplitude_rad, 1e-9, 1e-9, 1);  // validates the parameters
  if (steps_per_half < 10) throw std::invalid_argument("bifilar: steps_per_half must be >= 10");
  // Small-angle period, stretched by the simple-pendulum factor, sets the step.
  const double r = 0.5 * p.separation_m;
  const double t0 = 2.0 * std::numbers::pi *
                    std::sqrt(p.inertia_kgm2 * p.string_length_m / (p.mass_kg * p.gravity_mps2 * r * r));
  const double guess = t0 * 2.0 / std::numbers::pi * std::comp_ellint_1(std::sin(0.5 * amplitude_rad));
  const double h = 0.5 * guess / steps_per_half;
  double psi = amplitude_rad, w = 0.0, t = 0.0;
  for (int k = 0; k < 4 * steps_per_half; ++k) {
    const double a1 = bifilar_acceleration(p, psi, w);
    const double a2 = bifilar_acceleration(p, psi + 0.5 * h * w, w + 0.5 * h * a1);
    const double a3 = bifilar_acceleration(p, psi + 0.5 * h * (w + 0.5 * h * a1), w + 0.5 * h * a2);
    const double a4 = bifilar_acceleration(p, psi + h * (w + 0.5 * h * a2), w + h * a3);
    const double psi_n = psi + h * w + h * h / 6.0 * (a1 + a2 + a3);
    const double w_n = w + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
    if (k > 0 && w < 0.0 && w_n >= 0.0) {
      // Turning point between t and t + h: the rate is nearly linear there
      // (psi'' is at its extreme); a cubic Hermite root would add nothing visible.
      const double frac = -w / (w_n - w);
      return 2.0 * (t + frac * h);
    }
    psi = psi_n, w = w_n, t += h;
  }
  throw std::invalid_argument("bifilar: no turning point found (amplitude too large for the geometry?)");
}

}  // namespace bb
