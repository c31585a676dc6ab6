#include "balancebot/analysis/stepinfo.hpp"
#include "balancebot/core/bisect.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <vector>

namespace bb {

namespace {

void check_options(const StepInfoOptions& o) {
  if (!(o.rise_low >= 0.0 && o.rise_low < o.rise_high && o.rise_high <= 1.0))
    throw std::invalid_argument("stepinfo: rise-time limits must satisfy 0 <= low < high <= 1");
  if (!(o.settling_threshold > 0.0 && o.settling_threshold < 1.0))
    throw std::invalid_argument("stepinfo: settling threshold must be in (0, 1)");
}

/// Time where the segment (t0, y0)-(t1, y1) reaches level.
double interp(double t0, double y0, double t1, double y1, double level) {
  if (y1 == y0) return t1;
  return t0 + (level - y0) * (t1 - t0) / (y1 - y0);
}

/// Shared core. `refine_level(guess, level, _)` may improve an interpolated crossing of the
/// normalised response with `level` (identity for data); `refine_peak(k)` returns the peak
/// (time, |y - y_init|) near sample k.
StepInfo compute(std::span<const double> t, std::span<const double> y, double yf, double yi, const StepInfoOptions& o,
                 const std::function<double(double, double, double)>& refine_level,
                 const std::function<std::pair<double, double>(std::size_t)>& refine_peak) {
  const double dy = yf - yi;
  const std::size_t n = t.size();
  if (n < 2 || y.size() != n) throw std::invalid_argument("stepinfo: needs at least 2 samples of t and y");
  StepInfo s;
  s.steady_state = yf;
  s.initial = yi;
  // Normalised response: 0 before the step, 1 at steady state.
  std::vector<double> z;
  z.reserve(n);
  for (const double v : y) z.push_back((v - yi) / dy);
  // Peak, overshoot, undershoot.
  std::size_t ipk = 0;
  double zmax = -INFINITY, zmin = INFINITY;
  for (std::size_t k = 0; k < n; ++k) {
    if (std::abs(y[k] - yi) > std::abs(y[ipk] - yi)) ipk = k;
    zmax = std::max(zmax, z[k]);
    zmin = std::min(zmin, z[k]);
  }
  const auto [pk_t, pk_v] = refine_peak(ipk);
  s.peak = pk_v;
  s.peak_time_s = pk_t;
  // The refined peak as a value of y (same side of y_init as the sampled one).
  const double y_peak = yi + std::copysign(pk_v, y[ipk] - yi);
  if ((y_peak - yi) / dy > zmax) zmax = (y_peak - yi) / dy;
  if ((y_peak - yi) / dy < zmin) zmin = (y_peak - yi) / dy;
  s.overshoot_pct = 100.0 * std::max(0.0, zmax - 1.0);
  s.undershoot_pct = 100.0 * std::max(0.0, -zmin);
  // Rise time.
  auto cross = [&](double level, std::size_t from) -> std::optional<std::pair<double, std::size_t>> {
    for (std::size_t k = from; k < n; ++k) {
      if (z[k] >= level) {
        if (k == 0) return std::pair{t[0], k};
        const double guess = interp(t[k - 1], z[k - 1], t[k], z[k], level);
        return std::pair{refine_level(guess, level, 0.0), k};
      }
    }
    return std::nullopt;
  };
  const auto lo = cross(o.rise_low, 0);
  if (lo) {
    const auto hi = cross(o.rise_high, lo->second);
    if (hi) {
      s.rise_time_s = hi->first - lo->first;
      double mn = INFINITY, mx = -INFINITY;
      for (std::size_t k = hi->second; k < n; ++k) {
        mn = std::min(mn, y[k]);
        mx = std::max(mx, y[k]);
      }
      if (pk_t >= hi->first) {
        mn = std::min(mn, y_peak);
        mx = std::max(mx, y_peak);
      }
      s.settling_min = mn;
      s.settling_max = mx;
    }
  }
  // Settling time: last sample outside the band.
  const double band = o.settling_threshold;
  std::optional<std::size_t> last_out;
  for (std::size_t k = n; k-- > 0;)
    if (std::abs(z[k] - 1.0) > band) {
      last_out = k;
      break;
    }
  if (!last_out) {
    s.settling_time_s = t[0];
  } else if (*last_out + 1 < n) {
    const std::size_t k = *last_out;
    const double edge = z[k] > 1.0 ? 1.0 + band : 1.0 - band;
    const double guess = interp(t[k], z[k], t[k + 1], z[k + 1], edge);
    s.settling_time_s = refine_level(guess, edge, 1.0);
  }
  return s;
}

}  // namespace

StepInfo stepinfo(std::span<const double> t, std::span<const double> y, std::optional<double> y_final, double y_init,
                  const StepInfoOptions& options) {
  check_options(options);
  if (t.size() != y.size()) throw std::invalid_argument("stepinfo: t and y must have the same length");
  if (t.size() < 2) throw std::invalid_argument("stepinfo: needs at least 2 samples");
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (!std::isfinite(t[k]) || !std::isfinite(y[k])) throw std::invalid_argument("stepinfo: non-finite sample at index " + std::to_string(k));
    if (k > 0 && !(t[k] > t[k - 1])) throw std::invalid_argument("stepinfo: t must be strictly increasing (index " + std::to_string(k) + ")");
  }
  const double yf = y_final.value_or(y.back());
  if (!std::isfinite(yf) || !std::isfinite(y_init)) throw std::invalid_argument("stepinfo: y_final and y_init must be finite");
  if (yf == y_init) throw std::invalid_argument("stepinfo: y_final equals y_init (no step)");
  return compute(
      t, y, yf, y_init, options, [](double guess, double, double) { return guess; },
      [&](std::size_t k) { return std::pair{t[k], std::abs(y[k] - y_init)}; });
}

StepInfo stepinfo(const TransferFunction& sys, const StepInfoOptions& options, std::optional<double> sample_time_s) {
  check_options(options);
  if (sample_time_s && !(std::isfinite(*sample_time_s) && *sample_time_s > 0.0))
    throw std::invalid_argument("stepinfo: sample time must be finite and > 0");
  const Polynomial den = poly_trim(sys.den);
  Polynomial num = poly_trim(sys.num);
  if (den.empty() || den[0] == 0.0) throw std::invalid_argument("stepinfo: empty denominator");
  if (num.size() > den.size()) throw std::invalid_argument("stepinfo: improper transfer function");
  const Eigen::VectorXcd p = poly_roots(den);
  double slowest = INFINITY;
  for (Eigen::Index i = 0; i < p.size(); ++i) {
    if (!(p[i].real() < 0.0)) throw std::invalid_argument("stepinfo: the model is not stable (a pole has Re >= 0), no steady state");
    slowest = std::min(slowest, -p[i].real());
  }
  const double yf = poly_eval(num, 0.0).real() / poly_eval(den, 0.0).real();
  if (!std::isfinite(yf) || yf == 0.0) throw std::invalid_argument("stepinfo: the model has zero DC gain");
  // Controllable canonical realisation, y = C x + D u.
  const auto nd = static_cast<Eigen::Index>(den.size()) - 1;
  Polynomial nm(den.size(), 0.0);
  std::copy(num.begin(), num.end(), nm.begin() + static_cast<std::ptrdiff_t>(den.size() - num.size()));
  const double D = nm[0] / den[0];
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(nd + 1, nd + 1);  // [[A, B], [0, 0]]
  Eigen::RowVectorXd C(nd);
  for (Eigen::Index i = 0; i < nd; ++i) {
    const auto ui = static_cast<std::size_t>(i + 1);
    M(0, i) = -den[ui] / den[0];
    C(i) = nm[ui] / den[0] - D * den[ui] / den[0];
    if (i + 1 < nd) M(i + 1, i) = 1.0;
  }
  M(0, nd) = 1.0;
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(nd + 1);
  x0(nd) = 1.0;  // the step input as a constant state
  auto exact = [&](double tt) {
    const Eigen::VectorXd x = (M * tt).exp() * x0;
    return C.dot(x.head(nd)) + D;
  };
  // Grid out to 12 time constants of the slowest pole (the 2 % band of a first-order lag is 3.9).
  const double t_end = 12.0 / slowest;
  const std::size_t kN = sample_time_s ? static_cast<std::size_t>(std::ceil(t_end / *sample_time_s)) + 1 : 20001;
  const double h = sample_time_s ? *sample_time_s : t_end / static_cast<double>(kN - 1);
  const Eigen::MatrixXd Phi = (M * h).exp();
  std::vector<double> t(kN), y(kN);
  Eigen::VectorXd x = x0;
  for (std::size_t k = 0; k < kN; ++k) {
    t[k] = h * static_cast<double>(k);
    y[k] = C.dot(x.head(nd)) + D;
    x = Phi * x;
  }
  // Crossing of the normalised response z(t) = y(t) / yf with `level`, by bisection on [guess - h, guess + h].
  auto refine_level = [&](double guess, double level, double) {
    double a = std::max(0.0, guess - h), b = std::min(t_end, guess + h);
    auto f = [&](double tt) { return exact(tt) / yf - level; };
    if ((f(a) < 0) == (f(b) < 0)) return guess;
    return bisect(a, b, f, {1e-13 * t_end, 0.0, 100});
  };
  // Peak: golden-section search for max |y| on the neighbouring grid interval.
  auto refine_peak = [&](std::size_t k) {
    double a = t[k > 0 ? k - 1 : 0], b = t[std::min(k + 1, kN - 1)];
    const double g = (std::sqrt(5.0) - 1.0) / 2.0;
    for (int it = 0; it < 100 && b - a > 1e-13 * t_end; ++it) {
      const double c = b - g * (b - a), d = a + g * (b - a);
      if (std::abs(exact(c)) > std::abs(exact(d))) b = d; else a = c;
    }
    const double tp = 0.5 * (a + b);
    const double vp = std::abs(exact(tp));
    return vp >= std::abs(y[k]) ? std::pair{tp, vp} : std::pair{t[k], std::abs(y[k])};
  };
  if (sample_time_s)
    return compute(
        t, y, yf, 0.0, options, [](double guess, double, double) { return guess; },
        [&](std::size_t k) { return std::pair{t[k], std::abs(y[k])}; });
  return compute(t, y, yf, 0.0, options, refine_level, refine_peak);
}

}  // namespace bb
