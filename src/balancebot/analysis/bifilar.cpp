#include "balancebot/analysis/bifilar.hpp"

#include "balancebot/analysis/numeric_csv.hpp"

#include "balancebot/model/bifilar_pendulum.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace bb {
namespace {

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

struct Crossings {
  std::vector<double> t;     ///< zero-crossing times
  std::vector<double> peak;  ///< signed peak rate of the half cycle after crossing j (size t.size() - 1)
};

/// Zero crossings of x (bias already removed), with hysteresis h, each placed by
/// a straight-line fit of the samples with |x| < band around it.
Crossings find_crossings(const std::vector<double>& t, const std::vector<double>& x, double h, double a0) {
  Crossings c;
  const std::size_t n = t.size();
  int state = 0;            // -1 below -h, +1 above +h
  std::size_t last_out = 0;  // last index outside the band on the current side
  double a_loc = a0;
  for (std::size_t k = 0; k < n; ++k) {
    const int s = x[k] > h ? 1 : (x[k] < -h ? -1 : 0);
    if (s == 0) continue;
    if (state != 0 && s != state) {
      const double band = std::max(0.3 * a_loc, 2.0 * h);
      std::size_t lo = last_out, hi = k;
      while (lo > 0 && std::abs(x[lo - 1]) < band && (x[lo - 1] > 0) == (x[lo] > 0)) --lo;
      while (lo < last_out && std::abs(x[lo]) >= band) ++lo;
      while (hi + 1 < n && std::abs(x[hi + 1]) < band && (x[hi + 1] > 0) == (x[hi] > 0)) ++hi;
      while (hi > k && std::abs(x[hi]) >= band) --hi;
      // Straight line through (t, x) on [lo, hi]; its root is the crossing.
      double tm = 0.0, xm = 0.0;
      const double m = static_cast<double>(hi - lo + 1);
      for (std::size_t i = lo; i <= hi; ++i) tm += t[i], xm += x[i];
      tm /= m, xm /= m;
      double stt = 0.0, stx = 0.0;
      for (std::size_t i = lo; i <= hi; ++i) stt += (t[i] - tm) * (t[i] - tm), stx += (t[i] - tm) * (x[i] - xm);
      double tc = stt > 0.0 && stx != 0.0 ? tm - xm * stt / stx : 0.5 * (t[last_out] + t[k]);
      if (!(tc >= t[lo] && tc <= t[hi])) {  // fall back to interpolation between the two outside samples
        tc = t[last_out] + (t[k] - t[last_out]) * (-x[last_out]) / (x[k] - x[last_out]);
      }
      if (!c.t.empty()) {
        // Peak of the half cycle just finished: least-squares half-sine.
        const double t0 = c.t.back(), t1 = tc;
        double sxs = 0.0, sss = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
          if (t[i] <= t0 || t[i] >= t1) continue;
          const double sn = std::sin(std::numbers::pi * (t[i] - t0) / (t1 - t0));
          sxs += x[i] * sn, sss += sn * sn;
        }
        const double p = sss > 0.0 ? sxs / sss : 0.0;
        c.peak.push_back(p);
        a_loc = std::max(std::abs(p), 2.0 * h);
      }
      c.t.push_back(tc);
    }
    state = s;
    last_out = k;
  }
  return c;
}

/// Complete elliptic integral of the first kind, modulus k in [0, 1).
double ellip_k(double k) { return std::comp_ellint_1(k); }

}  // namespace

double bifilar_inertia(const BifilarGeometry& g, double period_s) {
  require_positive(g.mass_kg, "mass");
  require_positive(g.string_length_m, "string length");
  require_positive(g.separation_m, "string separation");
  require_positive(g.gravity_mps2, "gravity");
  require_positive(period_s, "period");
  const double pi = std::numbers::pi;
  return g.mass_kg * g.gravity_mps2 * g.separation_m * g.separation_m * period_s * period_s /
         (16.0 * pi * pi * g.string_length_m);
}

MeasuredValue bifilar_inertia(const BifilarGeometry& g, const MeasuredValue& period_s) {
  const double I = bifilar_inertia(g, period_s.value);
  return {I, 2.0 * I * period_s.std_error / period_s.value};
}

double small_amplitude_period(double period_s, double amplitude_rad) {
  require_positive(period_s, "period");
  if (!std::isfinite(amplitude_rad) || amplitude_rad < 0.0 || amplitude_rad >= std::numbers::pi)
    throw std::invalid_argument("amplitude must be in [0, pi) rad, got " + measurement_number_text(amplitude_rad));
  return period_s * std::numbers::pi / (2.0 * ellip_k(std::sin(amplitude_rad / 2.0)));
}

namespace {

// ---- the stages of fit_bifilar_trace, in the order it runs them.

void check_trace(const std::vector<double>& t, const std::vector<double>& gyro, const std::string& source) {
  const std::size_t n = t.size();
  if (gyro.size() != n) throw MeasurementError(source + ": time and gyro columns differ in length");
  if (n < 20) throw MeasurementError(source + ": too few samples: " + std::to_string(n) + " (need at least 20)");
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(t[k]) || !std::isfinite(gyro[k]))
      throw MeasurementError(source + ": sample " + std::to_string(k + 1) + " is not a finite number");
    if (k > 0 && !(t[k] > t[k - 1]))
      throw MeasurementError(source + ": time does not increase at sample " + std::to_string(k + 1) + " (t = " + measurement_number_text(t[k]) +
                             " s)");
  }
}

/// The rate's noise from second differences (robust: median absolute value).
double trace_noise(const std::vector<double>& gyro) {
  std::vector<double> d2;
  for (std::size_t k = 1; k + 1 < gyro.size(); ++k) d2.push_back(std::abs(gyro[k + 1] - 2.0 * gyro[k] + gyro[k - 1]));
  return 1.4826 * median_of(d2) / std::sqrt(6.0);
}

/// The swing's true mean rate over whole cycles, (psi(end) - psi(start)) /
/// duration. The rate's zero crossings are the swing's turning points, psi =
/// +-(peak rate)/omega there; with damping they shrink, so it is not zero.
double true_mean_rate(const Crossings& c, std::size_t last) {
  const double omega = std::numbers::pi * static_cast<double>(last) / (c.t[last] - c.t[0]);
  // psi at crossing j: the lobe after it has the sign of the rate, so psi is
  // at the opposite turning point: psi_j = -sign(P_j) |P|/omega.
  auto turning = [&](std::size_t j) {
    const double p_after = j < c.peak.size() ? c.peak[j] : -c.peak[j - 1];
    const double mag = j == 0 ? std::abs(c.peak[0])
                              : (j < c.peak.size() ? 0.5 * (std::abs(c.peak[j - 1]) + std::abs(c.peak[j])) : std::abs(c.peak[j - 1]));
    return -(p_after > 0 ? 1.0 : -1.0) * mag / omega;
  };
  return (turning(last) - turning(0)) / (c.t[last] - c.t[0]);
}

/// The gyro bias and the half cycles well above the noise, in three passes
/// (each removes the bias left over whole cycles). `x` is the rate less the bias.
Crossings debiased_crossings(const std::vector<double>& t, const std::vector<double>& gyro, double sigma, double& bias,
                             std::vector<double>& x) {
  const std::size_t n = t.size();
  bias = median_of(gyro);
  x.assign(n, 0.0);
  Crossings c;
  for (int pass = 0; pass < 3; ++pass) {
    double a0 = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      x[k] = gyro[k] - bias;
      a0 = std::max(a0, std::abs(x[k]));
    }
    const double h = std::max(4.0 * sigma, 0.02 * a0);
    c = find_crossings(t, x, h, a0);
    // Keep the half cycles whose peak stands well above the noise.
    std::size_t keep = 0;
    while (keep < c.peak.size() && std::abs(c.peak[keep]) >= std::max(20.0 * sigma, 3.0 * h)) ++keep;
    c.peak.resize(keep);
    c.t.resize(keep > 0 ? keep + 1 : std::min<std::size_t>(c.t.size(), 1));
    if (c.peak.size() < 4) break;
    // Remaining bias: the mean rate over whole cycles, less the true mean rate.
    const std::size_t last = c.t.size() - 1 - ((c.t.size() - 1) % 2);
    double s = 0.0;
    std::size_t m = 0;
    for (std::size_t k = 0; k < n; ++k)
      if (t[k] >= c.t[0] && t[k] < c.t[last]) s += x[k], ++m;
    if (m > 0) bias += s / static_cast<double>(m) - true_mean_rate(c, last);
  }
  return c;
}

/// The decay rate sigma_d from the peaks: ln|P| = c - sigma_d t.
double decay_rate(const Crossings& c) {
  double tm = 0.0, lm = 0.0;
  const double m = static_cast<double>(c.peak.size());
  for (std::size_t j = 0; j < c.peak.size(); ++j) tm += 0.5 * (c.t[j] + c.t[j + 1]), lm += std::log(std::abs(c.peak[j]));
  tm /= m, lm /= m;
  double stt = 0.0, stl = 0.0;
  for (std::size_t j = 0; j < c.peak.size(); ++j) {
    const double tj = 0.5 * (c.t[j] + c.t[j + 1]) - tm;
    stt += tj * tj, stl += tj * (std::log(std::abs(c.peak[j])) - lm);
  }
  return stt > 0.0 ? -stl / stt : 0.0;
}

/// omega_0 of a full cycle from T = (4/omega_0) K(Omega/(2 omega_0)).
double small_amplitude_w0(double T, double Omega) {
  double w0 = 2.0 * std::numbers::pi / T;
  for (int it = 0; it < 100; ++it) {
    const double k = std::min(Omega / (2.0 * w0), 0.999);
    const double w_new = 4.0 * ellip_k(k) / T;
    if (std::abs(w_new - w0) < 1e-14 * w0) break;
    w0 = w_new;
  }
  return w0;
}

/// Each full cycle (non-overlapping): its small-amplitude period, measured
/// period, amplitude and the small-amplitude period's error from the peak rate's.
struct Cycles {
  std::vector<double> t0s, tms, amps, t0_amp_err;
};

Cycles full_cycles(const Crossings& c, double sigma, double sigma_d, double dt_mean, BifilarTraceFit& fit) {
  Cycles cy;
  for (std::size_t j = 0; j + 1 < c.peak.size(); j += 2) {
    const double T = c.t[j + 2] - c.t[j];
    const double Omega = 0.5 * (std::abs(c.peak[j]) + std::abs(c.peak[j + 1]));
    const double w0 = small_amplitude_w0(T, Omega);
    auto t0_of = [&](double w) { return 2.0 * std::numbers::pi / std::sqrt(w * w + sigma_d * sigma_d); };
    cy.t0s.push_back(t0_of(w0));
    cy.tms.push_back(T);
    cy.amps.push_back(2.0 * std::asin(std::min(Omega / (2.0 * w0), 1.0)));
    // The peak rate's error: a least-squares half sine over m samples has variance
    // 2 sigma^2 / m; Omega averages two half cycles.
    const double m1 = std::max(1.0, (c.t[j + 1] - c.t[j]) / dt_mean), m2 = std::max(1.0, (c.t[j + 2] - c.t[j + 1]) / dt_mean);
    const double s_omega = 0.5 * std::sqrt(2.0 * sigma * sigma / m1 + 2.0 * sigma * sigma / m2);
    cy.t0_amp_err.push_back(0.5 * std::abs(t0_of(small_amplitude_w0(T, Omega + s_omega)) -
                                           t0_of(small_amplitude_w0(T, std::max(Omega - s_omega, 0.0)))));
    const double wd = 2.0 * std::numbers::pi / T;
    fit.cycle_period_s.push_back(2.0 * std::numbers::pi / std::sqrt(wd * wd + sigma_d * sigma_d));
    fit.cycle_amplitude_rad.push_back(cy.amps.back());
  }
  return cy;
}

MeasuredValue mean_se(const std::vector<double>& v) {
  const double m = static_cast<double>(v.size());
  double s = 0.0;
  for (double a : v) s += a;
  const double mean = s / m;
  double ss = 0.0;
  for (double a : v) ss += (a - mean) * (a - mean);
  return MeasuredValue{mean, v.size() > 1 ? std::sqrt(ss / (m - 1) / m) : std::numeric_limits<double>::quiet_NaN()};
}

/// Standard errors of the mean periods. Cycle j runs from crossing 2j to 2j+2:
/// consecutive cycles share a crossing, so the mean of the measured periods
/// telescopes to (c_2n - c_0)/n and its error is that of two crossings over n,
/// not the cycles' scatter over sqrt(n) (which overstates it about sqrt(n)-fold).
/// The crossing error sigma_c comes from the second differences of the measured
/// periods, T_{j+1} - 2 T_j + T_{j-1} = c_{2j+4} - 3 c_{2j+2} + 3 c_{2j} - c_{2j-2}
/// (variance 20 sigma_c^2; a steady drift of the period as the swing decays cancels). The small-amplitude
/// period t0_j = k_j T_j moves with each crossing c_2j by k_{j-1} - k_j, and each
/// cycle's amplitude correction adds its own, independent peak-rate error.
/// Fewer than 5 cycles: the cycles' scatter (conservative), left as it is.
void period_errors(const Cycles& cy, BifilarTraceFit& fit) {
  const std::size_t nc = cy.t0s.size();
  if (nc < 5) return;
  double s3 = 0.0;
  for (std::size_t j = 1; j + 1 < nc; ++j) {
    const double dd = cy.tms[j + 1] - 2.0 * cy.tms[j] + cy.tms[j - 1];
    s3 += dd * dd;
  }
  const double var_c = s3 / (20.0 * static_cast<double>(nc - 2));
  const double n2 = static_cast<double>(nc) * static_cast<double>(nc);
  auto k = [&](std::size_t j) { return cy.t0s[j] / cy.tms[j]; };
  double kk = k(0) * k(0) + k(nc - 1) * k(nc - 1);
  for (std::size_t j = 1; j < nc; ++j) kk += (k(j) - k(j - 1)) * (k(j) - k(j - 1));
  double amp = 0.0;
  for (double e : cy.t0_amp_err) amp += e * e;
  fit.period_s.std_error = std::sqrt(var_c * kk / n2 + amp / n2);
  fit.measured_period_s.std_error = std::sqrt(2.0 * var_c / n2);
}

}  // namespace

BifilarTraceFit fit_bifilar_trace(const std::vector<double>& t, const std::vector<double>& gyro, const std::string& source) {
  check_trace(t, gyro, source);
  const std::size_t n = t.size();
  BifilarTraceFit fit;
  const double sigma = trace_noise(gyro);
  fit.noise_radps = sigma;
  double bias = 0.0;
  std::vector<double> x;
  const Crossings c = debiased_crossings(t, gyro, sigma, bias, x);
  fit.gyro_bias_radps = bias;
  if (c.peak.size() < 4) {
    double a0 = 0.0;
    for (double v : x) a0 = std::max(a0, std::abs(v));
    throw MeasurementError(source + ": found " + std::to_string(c.t.size()) +
                           " usable zero crossing(s) of the rate (amplitude " + measurement_number_text(a0) + " rad/s, noise " + measurement_number_text(sigma) +
                           " rad/s): need at least 2 full cycles of oscillation well above the noise");
  }
  const double sigma_d = std::max(decay_rate(c), 0.0);
  const double dt_mean = (t.back() - t.front()) / static_cast<double>(n - 1);
  const Cycles cy = full_cycles(c, sigma, sigma_d, dt_mean, fit);
  fit.period_s = mean_se(cy.t0s);
  fit.measured_period_s = mean_se(cy.tms);
  period_errors(cy, fit);
  fit.amplitude_rad = mean_se(cy.amps).value;
  fit.first_amplitude_rad = cy.amps.front();
  fit.last_amplitude_rad = cy.amps.back();
  fit.cycles = static_cast<int>(cy.t0s.size());
  fit.damping_ratio = sigma_d * fit.period_s.value / (2.0 * std::numbers::pi);
  fit.t_first_s = c.t.front();
  fit.t_last_s = c.t[2 * cy.t0s.size()];
  return fit;
}

double bifilar_inertia_exact(const BifilarGeometry& g, double period_s, double amplitude_rad) {
  if (amplitude_rad == 0.0) return bifilar_inertia(g, period_s);
  double I = bifilar_inertia(g, small_amplitude_period(period_s, amplitude_rad));
  BifilarPendulum p{g.mass_kg, I, g.string_length_m, g.separation_m, g.gravity_mps2, 0.0};
  for (int it = 0; it < 30; ++it) {
    p.inertia_kgm2 = I;
    const double ratio = period_s / bifilar_exact_period(p, amplitude_rad);
    I *= ratio * ratio;
    if (std::abs(ratio - 1.0) < 1e-12) break;
  }
  return I;
}

MeasuredValue bifilar_inertia_exact(const BifilarGeometry& g, const BifilarTraceFit& fit) {
  const std::size_t n = fit.cycle_period_s.size();
  if (n == 0 || fit.cycle_amplitude_rad.size() != n) throw std::invalid_argument("bifilar_inertia_exact: no cycles in the fit");
  std::vector<double> v;
  for (std::size_t j = 0; j < n; ++j) v.push_back(bifilar_inertia_exact(g, fit.cycle_period_s[j], fit.cycle_amplitude_rad[j]));
  double m = 0.0;
  for (double a : v) m += a;
  m /= static_cast<double>(n);
  // The per-cycle inertias share the cycles' crossings (fit_bifilar_trace), so
  // their scatter over sqrt(n) overstates the error of their mean: propagate the
  // period's error instead, I ~ T^2 at a given amplitude.
  if (std::isfinite(fit.period_s.std_error) && fit.period_s.value > 0.0 && fit.cycles >= 5)
    return {m, 2.0 * m * fit.period_s.std_error / fit.period_s.value};
  double ss = 0.0;
  for (double a : v) ss += (a - m) * (a - m);
  const double se = n > 1 ? std::sqrt(ss / static_cast<double>(n - 1) / static_cast<double>(n)) : std::numeric_limits<double>::quiet_NaN();
  return {m, se};
}

}  // namespace bb
