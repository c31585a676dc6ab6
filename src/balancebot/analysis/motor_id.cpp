#include "balancebot/analysis/motor_id.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace bb {

bool MeasuredValue::known() const { return std::isfinite(value); }

double MeasuredValue::relative_error() const {
  if (!known() || value == 0.0) return std::numeric_limits<double>::quiet_NaN();
  return std_error / std::abs(value);
}

namespace {

/// Weighted linear least squares y ~ X beta with per-row standard errors sigma.
/// The covariance is scaled by chi^2/dof when that exceeds 1 (scatter larger
/// than the stated errors explain).
struct Lsq {
  Eigen::VectorXd beta;
  Eigen::MatrixXd cov;
  Eigen::VectorXd residual;  ///< y - X beta (unweighted)
  double chi2 = 0.0;
  int dof = 0;
};

Lsq weighted_lsq(const Eigen::MatrixXd& X, const Eigen::VectorXd& y, Eigen::VectorXd sigma) {
  // Floor the errors (noise-free data would give infinite weights); all-zero
  // data and errors fall back to equal weights.
  double floor = 1e-9 * y.cwiseAbs().maxCoeff();
  if (!(floor > 0.0)) floor = sigma.maxCoeff();
  if (!(floor > 0.0)) floor = 1.0;
  for (Eigen::Index k = 0; k < sigma.size(); ++k) sigma[k] = std::max(sigma[k], floor);
  const Eigen::VectorXd w = sigma.cwiseInverse();
  const Eigen::MatrixXd Xw = w.asDiagonal() * X;
  const Eigen::VectorXd yw = w.cwiseProduct(y);
  Lsq r;
  r.beta = Xw.colPivHouseholderQr().solve(yw);
  r.residual = y - X * r.beta;
  r.chi2 = (yw - Xw * r.beta).squaredNorm();
  r.dof = static_cast<int>(X.rows() - X.cols());
  r.cov = (Xw.transpose() * Xw).inverse();
  if (r.dof > 0 && r.chi2 / r.dof > 1.0) r.cov *= r.chi2 / r.dof;
  return r;
}

double rms(const Eigen::VectorXd& v) { return v.size() ? std::sqrt(v.squaredNorm() / static_cast<double>(v.size())) : 0.0; }

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// Mean and its standard error.
MeasuredValue mean_estimate(const std::vector<double>& x, std::size_t a, std::size_t b) {
  const double n = static_cast<double>(b - a);
  double m = 0.0;
  for (std::size_t k = a; k < b; ++k) m += x[k];
  m /= n;
  double ss = 0.0;
  for (std::size_t k = a; k < b; ++k) ss += (x[k] - m) * (x[k] - m);
  return {m, n > 1 ? std::sqrt(ss / (n - 1) / n) : 0.0};
}

/// Straight-line fit theta = a + omega t over rows [a, b): slope and its standard error.
MeasuredValue slope_estimate(const std::vector<double>& t, const std::vector<double>& y, std::size_t a, std::size_t b,
                        double& rms_resid) {
  const double n = static_cast<double>(b - a);
  double tm = 0.0, ym = 0.0;
  for (std::size_t k = a; k < b; ++k) tm += t[k], ym += y[k];
  tm /= n;
  ym /= n;
  double stt = 0.0, sty = 0.0;
  for (std::size_t k = a; k < b; ++k) stt += (t[k] - tm) * (t[k] - tm), sty += (t[k] - tm) * (y[k] - ym);
  const double slope = sty / stt;
  double ss = 0.0;
  for (std::size_t k = a; k < b; ++k) {
    const double r = y[k] - ym - slope * (t[k] - tm);
    ss += r * r;
  }
  rms_resid = std::sqrt(ss / n);
  return {slope, n > 2 ? std::sqrt(ss / (n - 2) / stt) : 0.0};
}

std::string rows_text(const MotorLog& log, std::size_t a, std::size_t b) {
  return log.source + ":" + std::to_string(log.line[a]) + "-" + std::to_string(log.line[b]) + " (t = " + measurement_number_text(log.t_s[a]) +
         " to " + measurement_number_text(log.t_s[b]) + " s, duty " + measurement_number_text(log.duty[a]) + ")";
}

}  // namespace

void check_motor_log(const MotorLog& log) {
  const std::size_t n = log.t_s.size();
  if (log.duty.size() != n || log.voltage_v.size() != n || log.current_a.size() != n || log.encoder_counts.size() != n ||
      log.line.size() != n)
    throw MeasurementError(log.source + ": columns of different lengths");
  constexpr std::size_t kMinRows = 10;
  if (n < kMinRows)
    throw MeasurementError(log.source + ": too few samples: " + std::to_string(n) + " rows, need at least " +
                           std::to_string(kMinRows) + " (and enough for steady segments and steps)");
  for (std::size_t k = 0; k < n; ++k) {
    const std::string where = log.source + ":" + std::to_string(log.line[k]) + ": ";
    const double vals[] = {log.t_s[k], log.duty[k], log.voltage_v[k], log.current_a[k], log.encoder_counts[k]};
    const char* names[] = {"t", "duty", "voltage", "current", "encoder"};
    for (int c = 0; c < 5; ++c)
      if (!std::isfinite(vals[c])) throw MeasurementError(where + "column '" + names[c] + "': not a finite number");
    if (k > 0 && !(log.t_s[k] > log.t_s[k - 1]))
      throw MeasurementError(where + "time t = " + measurement_number_text(log.t_s[k]) + " s does not increase (previous row: " +
                             measurement_number_text(log.t_s[k - 1]) + " s)");
    if (std::abs(log.duty[k]) > 1.0)
      throw MeasurementError(where + "duty " + measurement_number_text(log.duty[k]) + " is outside [-1, 1]");
    if (!(log.voltage_v[k] > 0.0))
      throw MeasurementError(where + "battery voltage " + measurement_number_text(log.voltage_v[k]) + " V must be > 0");
  }
}

MotorLog read_motor_log(const std::string& path) {
  const NumericColumns c = read_numeric_csv(path, {"t", "duty", "voltage", "current", "encoder"});
  MotorLog log;
  log.source = path;
  log.t_s = c.col("t");
  log.duty = c.col("duty");
  log.voltage_v = c.col("voltage");
  log.current_a = c.col("current");
  log.encoder_counts = c.col("encoder");
  log.line = c.line;
  check_motor_log(log);
  return log;
}

MotorDerived motor_derived(double K, double R, double b, double V) {
  require_positive(K, "K");
  require_positive(R, "R");
  require_positive(V, "V");
  if (!std::isfinite(b) || b < 0.0) throw std::invalid_argument("b must be a finite number >= 0, got " + measurement_number_text(b));
  MotorDerived d;
  d.stall_torque_nm = K * V / R;                // eq. 12
  d.no_load_speed_radps = K * V / (K * K + R * b);  // eq. 13
  d.damping_nms_per_rad = b + K * K / R;
  return d;
}

double inertia_from_time_constant(double tau_m_s, double K, double R, double b) {
  require_positive(tau_m_s, "tau_m");
  return tau_m_s * motor_derived(K, R, b, 1.0).damping_nms_per_rad;
}

FirstOrderFit fit_first_order_step(const std::vector<double>& t_s, const std::vector<double>& theta_rad, double t_step_s,
                                   double tau_min_s, double tau_max_s) {
  const std::size_t n = t_s.size();
  if (theta_rad.size() != n) throw std::invalid_argument("fit_first_order_step: t and theta differ in length");
  if (!(tau_min_s > 0.0) || !(tau_max_s > tau_min_s))
    throw std::invalid_argument("fit_first_order_step: need 0 < tau_min < tau_max");
  std::size_t after = 0;
  for (double t : t_s) after += t >= t_step_s ? 1 : 0;
  if (after < 6 || n < 7) throw std::invalid_argument("fit_first_order_step: too few samples after the step");

  // Angles relative to the first sample keep the numbers small.
  Eigen::VectorXd y(static_cast<Eigen::Index>(n));
  for (std::size_t k = 0; k < n; ++k) y[static_cast<Eigen::Index>(k)] = theta_rad[k] - theta_rad[0];

  // The basis, its QR and the residual are allocated once for the ~130
  // evaluations of the search below (each was a fresh n x 3 matrix, QR and
  // residual: half the run time of the sanitizer build's motor tests).
  Eigen::MatrixXd X(static_cast<Eigen::Index>(n), 3);
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(static_cast<Eigen::Index>(n), 3);
  Eigen::VectorXd fit(static_cast<Eigen::Index>(n));
  auto fill_basis = [&](double tau) {
    for (std::size_t k = 0; k < n; ++k) {
      const auto i = static_cast<Eigen::Index>(k);
      const double s = t_s[k] - t_step_s;
      if (s < 0.0) {
        X(i, 0) = 1.0, X(i, 1) = s, X(i, 2) = 0.0;
      } else {
        const double g = tau * -std::expm1(-s / tau);  // tau (1 - e^{-s/tau})
        X(i, 0) = 1.0, X(i, 1) = g, X(i, 2) = s - g;
      }
    }
  };
  auto ssr = [&](double tau, Eigen::Vector3d* p = nullptr) {
    fill_basis(tau);
    qr.compute(X);
    const Eigen::Vector3d c = qr.solve(y);
    if (p) *p = c;
    fit.noalias() = X * c;
    return (y - fit).squaredNorm();
  };

  // Coarse log grid, then golden section around the best grid point.
  constexpr int kGrid = 48;
  const double la = std::log(tau_min_s), lb = std::log(tau_max_s);
  int best = 0;
  double best_v = std::numeric_limits<double>::infinity();
  for (int g = 0; g <= kGrid; ++g) {
    const double v = ssr(std::exp(la + (lb - la) * g / kGrid));
    if (v < best_v) best_v = v, best = g;
  }
  double a = la + (lb - la) * std::max(best - 1, 0) / kGrid;
  double b = la + (lb - la) * std::min(best + 1, kGrid) / kGrid;
  const double phi = (std::sqrt(5.0) - 1.0) / 2.0;
  double c1 = b - phi * (b - a), c2 = a + phi * (b - a);
  double f1 = ssr(std::exp(c1)), f2 = ssr(std::exp(c2));
  for (int it = 0; it < 80 && b - a > 1e-10; ++it) {
    if (f1 < f2) {
      b = c2, c2 = c1, f2 = f1, c1 = b - phi * (b - a), f1 = ssr(std::exp(c1));
    } else {
      a = c1, c1 = c2, f1 = f2, c2 = a + phi * (b - a), f2 = ssr(std::exp(c2));
    }
  }
  const double tau = std::exp(0.5 * (a + b));
  Eigen::Vector3d p;
  const double s2sum = ssr(tau, &p);

  // Gauss-Newton covariance of (theta0, omega_before, omega_after, tau).
  Eigen::MatrixXd J(static_cast<Eigen::Index>(n), 4);
  fill_basis(tau);
  J.leftCols(3) = X;
  for (std::size_t k = 0; k < n; ++k) {
    const double s = t_s[k] - t_step_s;
    const double e = s < 0.0 ? 1.0 : std::exp(-s / tau);
    J(static_cast<Eigen::Index>(k), 3) = s < 0.0 ? 0.0 : (p[1] - p[2]) * ((1.0 - e) - (s / tau) * e);
  }
  const double s2 = s2sum / static_cast<double>(n - 4);
  const Eigen::Matrix4d cov = s2 * (J.transpose() * J).inverse();

  FirstOrderFit f;
  f.theta0_rad = p[0] + theta_rad[0];
  f.omega_before = p[1];
  f.omega_after = p[2];
  f.tau_s = {tau, std::sqrt(std::max(cov(3, 3), 0.0))};
  f.rms_residual_rad = std::sqrt(s2sum / static_cast<double>(n));
  return f;
}

namespace {

// ---- the stages of identify_motor, in the order it runs them.

/// What every stage reads: the log, the options and the log converted once.
struct MotorIdInput {
  const MotorLog& log;
  const MotorIdOptions& opt;
  double rad_per_count = 0.0;
  double dt = 0.0;             ///< the median sample period
  std::vector<double> theta;   ///< wheel angle, rad
  std::vector<double> v_app;   ///< duty x battery voltage, V
};

void check_motor_id_options(const MotorIdOptions& opt) {
  require_positive(opt.resistance_ohm, "resistance (R)");
  require_positive(opt.counts_per_rev, "counts per revolution");
  require_positive(opt.nominal_voltage_v, "nominal voltage");
  if (std::isfinite(opt.settle_time_s) && opt.settle_time_s < 0.0)
    throw std::invalid_argument("settle time must be >= 0, got " + measurement_number_text(opt.settle_time_s));
  if (!(opt.duty_tolerance >= 0.0)) throw std::invalid_argument("duty tolerance must be >= 0");
}

MotorIdInput prepare_motor_log(const MotorLog& log, const MotorIdOptions& opt) {
  const std::size_t n = log.size();
  const double rad_per_count = 2.0 * std::numbers::pi / opt.counts_per_rev;
  std::vector<double> theta(n), v_app(n);
  for (std::size_t k = 0; k < n; ++k) {
    theta[k] = log.encoder_counts[k] * rad_per_count;
    v_app[k] = log.duty[k] * log.voltage_v[k];
  }
  std::vector<double> dts;
  for (std::size_t k = 1; k < n; ++k) dts.push_back(log.t_s[k] - log.t_s[k - 1]);
  return MotorIdInput{log, opt, rad_per_count, median(dts), std::move(theta), std::move(v_app)};
}

/// 1. Segments of constant duty.
std::vector<MotorSegment> constant_duty_segments(const MotorLog& log, double duty_tolerance) {
  std::vector<MotorSegment> out;
  const std::size_t n = log.size();
  for (std::size_t k = 0; k < n;) {
    std::size_t e = k;
    while (e + 1 < n && std::abs(log.duty[e + 1] - log.duty[k]) <= duty_tolerance) ++e;
    MotorSegment seg;
    seg.first = k;
    seg.last = e;
    seg.duty = log.duty[k];
    seg.t_first_s = log.t_s[k];
    seg.t_last_s = log.t_s[e];
    out.push_back(seg);
    k = e + 1;
  }
  return out;
}

/// The step into segment `s`, fitted over the rows pre_first..post_last.
FirstOrderFit fit_step_into(const MotorIdInput& in, const MotorSegment& seg, std::size_t pre_first, std::size_t post_last) {
  const auto& t = in.log.t_s;
  std::vector<double> tt(t.begin() + static_cast<std::ptrdiff_t>(pre_first), t.begin() + static_cast<std::ptrdiff_t>(post_last + 1));
  std::vector<double> th(in.theta.begin() + static_cast<std::ptrdiff_t>(pre_first),
                         in.theta.begin() + static_cast<std::ptrdiff_t>(post_last + 1));
  const double t_step = seg.t_first_s;
  const double span = t[post_last] - t_step;
  return fit_first_order_step(tt, th, t_step, std::max(in.dt / 5.0, 1e-6), std::max(span, 2.0 * in.dt));
}

/// 2. Step fits, pass 1 (tau unknown: half the previous segment and all of the
/// new one): the typical tau_m, NaN when no step gives one.
double typical_tau(const MotorIdInput& in, const std::vector<MotorSegment>& segs) {
  std::vector<double> tau_pass1;
  for (std::size_t s = 1; s < segs.size(); ++s) {
    const auto& prev = segs[s - 1];
    const auto& cur = segs[s];
    if (cur.last - cur.first + 1 < 6) continue;
    const std::size_t pre_first = prev.first + (prev.last - prev.first) / 2;
    try {
      const FirstOrderFit f = fit_step_into(in, cur, pre_first, cur.last);
      const bool interior = f.tau_s.value > 2.0 * in.dt / 5.0 && f.tau_s.value < 0.5 * (cur.t_last_s - cur.t_first_s);
      if (interior && f.omega_before * f.omega_after >= 0.0 && f.omega_after != 0.0) tau_pass1.push_back(f.tau_s.value);
    } catch (const std::invalid_argument&) {
    }
  }
  return median(tau_pass1);
}

/// The settle time: given, 10 tau_m, or 0.5 s with a warning.
void choose_settle_time(const MotorIdOptions& opt, double tau_typ, MotorIdResult& r) {
  if (std::isfinite(opt.settle_time_s)) {
    r.settle_time_s = opt.settle_time_s;
  } else if (std::isfinite(tau_typ)) {
    r.settle_time_s = 10.0 * tau_typ;
  } else {
    r.settle_time_s = 0.5;
    r.warnings.push_back("no usable duty step to estimate tau_m: settle time 0.5 s assumed (set it with --settle)");
  }
}

/// 3. Steady parts of the non-zero segments: each level's speed, voltage and
/// current. @throws MeasurementError when a level does not turn or none is steady.
std::vector<std::size_t> steady_levels(const MotorIdInput& in, MotorIdResult& r) {
  const MotorLog& log = in.log;
  const MotorIdOptions& opt = in.opt;
  std::vector<std::size_t> level_segments;
  double longest = 0.0;
  for (std::size_t s = 0; s < r.segments.size(); ++s) {
    MotorSegment& seg = r.segments[s];
    longest = std::max(longest, seg.t_last_s - seg.t_first_s);
    std::size_t k = seg.first;
    while (k <= seg.last && log.t_s[k] < seg.t_first_s + r.settle_time_s) ++k;
    seg.steady_first = k;
    seg.steady_samples = k <= seg.last ? seg.last - k + 1 : 0;
    seg.t_steady_s = k <= seg.last ? log.t_s[k] : seg.t_last_s;
    if (std::abs(seg.duty) <= opt.duty_tolerance) continue;  // at rest: a step origin, not a level
    if (seg.steady_samples < static_cast<std::size_t>(std::max(opt.min_steady_samples, 3))) continue;
    const std::size_t a = seg.steady_first, b = seg.last + 1;
    const double dcounts = log.encoder_counts[seg.last] - log.encoder_counts[a];
    if (std::abs(dcounts) < 3.0)
      throw MeasurementError(rows_text(log, seg.first, seg.last) + ": the wheel does not turn (encoder changes by " +
                             measurement_number_text(dcounts) +
                             " counts over the steady part); every non-zero duty level must turn the wheel: raise the "
                             "duty above the dead band, check the encoder, or remove the segment");
    seg.speed_radps = slope_estimate(log.t_s, in.theta, a, b, seg.speed_fit_rms_counts);
    seg.speed_fit_rms_counts /= in.rad_per_count;
    seg.voltage_v = mean_estimate(in.v_app, a, b);
    seg.current_a = mean_estimate(log.current_a, a, b);
    seg.steady = true;
    level_segments.push_back(s);
  }
  if (level_segments.empty()) {
    std::string why = "no steady segment in " + log.source + ": " + std::to_string(r.segments.size()) +
                      " constant-duty segment(s), the longest lasts " + measurement_number_text(longest) + " s; a level needs its duty held non-zero for the settle time (" +
                      measurement_number_text(r.settle_time_s) + " s) plus at least " + std::to_string(opt.min_steady_samples) + " samples";
    bool any_nonzero = false;
    for (const auto& seg : r.segments) any_nonzero = any_nonzero || std::abs(seg.duty) > opt.duty_tolerance;
    if (!any_nonzero) why += " (every row has duty 0)";
    throw MeasurementError(why);
  }
  return level_segments;
}

/// Direction: speeds must have the sign of the applied voltage.
void orient_levels(const MotorLog& log, const std::vector<std::size_t>& levels, MotorIdResult& r) {
  double dot = 0.0;
  for (std::size_t s : levels) dot += r.segments[s].voltage_v.value * r.segments[s].speed_radps.value;
  r.encoder_sign = dot < 0.0 ? -1 : 1;
  if (r.encoder_sign < 0) {
    r.warnings.push_back("encoder counts decrease for positive duty: speeds negated (in the robot configuration, "
                         "motor_polarity x encoder_polarity must then be -1 for this side)");
    for (std::size_t s : levels) r.segments[s].speed_radps.value = -r.segments[s].speed_radps.value;
  }
  for (std::size_t s : levels) {
    const auto& seg = r.segments[s];
    if (seg.speed_radps.value * seg.voltage_v.value <= 0.0)
      throw MeasurementError(rows_text(log, seg.first, seg.last) + ": wheel speed " + measurement_number_text(seg.speed_radps.value) +
                             " rad/s has the opposite sign to the applied voltage " + measurement_number_text(seg.voltage_v.value) +
                             " V, unlike the other levels");
  }
  r.levels = levels.size();
}

/// 4a. K from V - R i = K omega (through the origin), errors in both V and omega.
Lsq fit_back_emf(const MotorLog& log, const std::vector<std::size_t>& levels, double R, MotorIdResult& r) {
  const auto L = static_cast<Eigen::Index>(levels.size());
  Eigen::MatrixXd Xw(L, 1);
  Eigen::VectorXd yk(L), sk(L);
  for (Eigen::Index j = 0; j < L; ++j) {
    const auto& seg = r.segments[levels[static_cast<std::size_t>(j)]];
    Xw(j, 0) = seg.speed_radps.value;
    yk[j] = seg.voltage_v.value - R * seg.current_a.value;
  }
  const double K0 = (Xw.col(0).dot(yk)) / Xw.col(0).squaredNorm();
  for (Eigen::Index j = 0; j < L; ++j) {
    const auto& seg = r.segments[levels[static_cast<std::size_t>(j)]];
    sk[j] = std::sqrt(std::pow(seg.voltage_v.std_error, 2) + std::pow(R * seg.current_a.std_error, 2) +
                      std::pow(K0 * seg.speed_radps.std_error, 2));
  }
  const Lsq kfit = weighted_lsq(Xw, yk, sk);
  const double K = kfit.beta[0];
  r.K = {K, std::sqrt(kfit.cov(0, 0))};
  r.K_residual_rms_v = rms(kfit.residual);
  if (!(K > 0.0)) throw MeasurementError(log.source + ": fitted K = " + measurement_number_text(K) + " is not positive; check the columns");
  return kfit;
}

/// 4b. beta = b/K from i = beta omega [+ gamma sgn omega]; b and the Coulomb torque follow.
Lsq fit_friction(const MotorIdInput& in, const std::vector<std::size_t>& levels, MotorIdResult& r) {
  const bool coulomb = in.opt.coulomb;
  const double K = r.K.value;
  const auto L = static_cast<Eigen::Index>(levels.size());
  const Eigen::Index p = coulomb ? 2 : 1;
  Eigen::MatrixXd Xi(L, p);
  Eigen::VectorXd yi(L), si(L);
  for (Eigen::Index j = 0; j < L; ++j) {
    const auto& seg = r.segments[levels[static_cast<std::size_t>(j)]];
    Xi(j, 0) = seg.speed_radps.value;
    if (coulomb) Xi(j, 1) = seg.speed_radps.value > 0 ? 1.0 : -1.0;
    yi[j] = seg.current_a.value;
  }
  if (coulomb) {
    Eigen::MatrixXd Xs = Xi;
    Xs.col(0) /= Xs.col(0).cwiseAbs().maxCoeff();
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(Xs);
    if (L < 2 || svd.singularValues()[1] < 1e-3 * svd.singularValues()[0])
      throw MeasurementError(in.log.source + ": the Coulomb friction fit needs steady levels at two or more different speeds (" +
                             std::to_string(r.levels) + " level(s))");
  }
  const Eigen::VectorXd beta_pass0 = Xi.colPivHouseholderQr().solve(yi);
  for (Eigen::Index j = 0; j < L; ++j) {
    const auto& seg = r.segments[levels[static_cast<std::size_t>(j)]];
    si[j] = std::hypot(seg.current_a.std_error, beta_pass0[0] * seg.speed_radps.std_error);
  }
  const Lsq ifit = weighted_lsq(Xi, yi, si);
  r.beta = {ifit.beta[0], std::sqrt(ifit.cov(0, 0))};
  r.current_residual_rms_a = rms(ifit.residual);
  // b = K beta with K and beta independent fits (errors add in quadrature).
  r.b = {K * r.beta.value, std::hypot(r.beta.value * r.K.std_error, K * r.beta.std_error)};
  if (coulomb) {
    r.coulomb_current_a = {ifit.beta[1], std::sqrt(ifit.cov(1, 1))};
    r.coulomb_torque_nm = {K * ifit.beta[1], std::hypot(ifit.beta[1] * r.K.std_error, K * r.coulomb_current_a.std_error)};
  }
  return ifit;
}

/// The fits' warnings: no current, scatter beyond the noise, a negative b.
void warn_about_fits(const MotorIdInput& in, const Lsq& kfit, const Lsq& ifit, MotorIdResult& r) {
  const auto& current = in.log.current_a;
  if (std::all_of(current.begin(), current.end(), [](double i) { return i == 0.0; }))
    r.warnings.push_back("the current column is zero throughout: b cannot be measured (reported as 0) and K assumes no R i drop");
  if (ifit.dof > 0 && ifit.chi2 / ifit.dof > 9.0)
    r.warnings.push_back("the current fit's scatter is " + measurement_number_text(std::sqrt(ifit.chi2 / ifit.dof)) +
                         "x what the current noise explains: the friction is not purely viscous" +
                         (in.opt.coulomb ? std::string() : std::string(" (try --coulomb for a constant friction torque)")));
  if (kfit.dof > 0 && kfit.chi2 / kfit.dof > 9.0)
    r.warnings.push_back("the K fit's scatter is " + measurement_number_text(std::sqrt(kfit.chi2 / kfit.dof)) +
                         "x what the noise explains: V - R i is not proportional to the speed (wrong R? a driver voltage drop?)");
  if (r.b.value < 0.0)
    r.warnings.push_back("fitted friction b = " + measurement_number_text(r.b.value) +
                         " N m s/rad is negative (current noise or offset larger than the friction current); "
                         "hold the levels longer or check the current sensor's zero");
}

/// Why a fitted step is not used for tau_m (empty: it is used).
std::string step_note(const MotorIdInput& in, const MotorSegment& prev, const MotorSegment& cur, const FirstOrderFit& f,
                      double window, bool prev_settled) {
  const double tol = in.opt.duty_tolerance;
  const double dw = std::abs(f.omega_after - f.omega_before);
  // A start from rest fits omega_before ~ 0 of either sign: not a reversal.
  const double still = 0.02 * std::max(std::abs(f.omega_before), std::abs(f.omega_after));
  const bool reverses = f.omega_before * f.omega_after < 0.0 && std::abs(f.omega_before) > still && std::abs(f.omega_after) > still;
  if (!prev_settled) return "previous segment too short to settle";
  if (std::abs(cur.duty) <= tol) return "step to rest (friction decides the end of the decay)";
  if (reverses) return "speed reverses (friction and backlash are not first order)";
  if (!(f.tau_s.value < 0.25 * window) || !(f.tau_s.value > in.dt / 2.0)) return "tau outside the fit window";
  if (dw * f.tau_s.value < 20.0 * in.rad_per_count) return "step too small for the encoder resolution";
  // At standstill static friction holds the wheel and the encoder's count
  // sits at an arbitrary fraction of a count: a start from rest is less
  // clean than a step between two turning levels.
  if (std::abs(prev.duty) <= tol) return "start from rest (used only when no step between turning levels is)";
  return "";
}

/// 5a. Step fits, pass 2: windows scaled by the typical tau, the previous part settled.
void fit_steps(const MotorIdInput& in, double tau_typ, MotorIdResult& r) {
  const auto& t = in.log.t_s;
  const double tau_w = std::isfinite(tau_typ) ? tau_typ : r.settle_time_s / 10.0;
  std::size_t short_segments = 0;
  for (std::size_t s = 1; s < r.segments.size(); ++s) {
    const auto& prev = r.segments[s - 1];
    const auto& cur = r.segments[s];
    StepFit sf;
    sf.row = cur.first;
    sf.t_step_s = cur.t_first_s;
    sf.duty_before = prev.duty;
    sf.duty_after = cur.duty;
    const bool prev_settled = prev.steady_samples >= 3;
    std::size_t pre_first = prev.first + (prev.last - prev.first) / 2;
    if (prev_settled) {
      pre_first = prev.steady_first;
      while (pre_first < prev.last && t[pre_first] < sf.t_step_s - 10.0 * tau_w) ++pre_first;
    }
    std::size_t post_last = cur.first;
    while (post_last < cur.last && t[post_last + 1] <= sf.t_step_s + 30.0 * tau_w) ++post_last;
    sf.samples = post_last - pre_first + 1;
    if (post_last - cur.first + 1 < 6) {
      ++short_segments;
      continue;
    }
    const FirstOrderFit f = fit_step_into(in, cur, pre_first, post_last);
    sf.speed_before_radps = r.encoder_sign * f.omega_before;
    sf.speed_after_radps = r.encoder_sign * f.omega_after;
    sf.tau_s = f.tau_s;
    sf.rms_residual_counts = f.rms_residual_rad / in.rad_per_count;
    sf.note = step_note(in, prev, cur, f, t[post_last] - sf.t_step_s, prev_settled);
    sf.used = sf.note.empty();
    r.steps.push_back(sf);
  }
  if (short_segments > 0)
    r.warnings.push_back(std::to_string(short_segments) + " duty change(s) into segments shorter than 6 samples were not fitted");
  if (std::none_of(r.steps.begin(), r.steps.end(), [](const StepFit& sf) { return sf.used; })) {
    for (auto& sf : r.steps)
      if (sf.note.rfind("start from rest", 0) == 0) sf.used = true, sf.note.clear();
    if (std::any_of(r.steps.begin(), r.steps.end(), [](const StepFit& sf) { return sf.used; }))
      r.warnings.push_back("tau_m from starts from rest only: add steps between two turning levels for a cleaner fit");
  }
}

/// 5b. tau_m, the weighted mean of the used steps, and the inertia I = tau_m K (beta + K/R).
void tau_and_inertia(double R, MotorIdResult& r) {
  double sw = 0.0, swx = 0.0;
  std::vector<std::pair<double, double>> used;
  for (const auto& sf : r.steps)
    if (sf.used) {
      const double se = std::max(sf.tau_s.std_error, 1e-9 * sf.tau_s.value);
      used.emplace_back(sf.tau_s.value, se);
      sw += 1.0 / (se * se);
      swx += sf.tau_s.value / (se * se);
    }
  if (used.empty()) {
    r.warnings.push_back("no usable duty step between two turning levels of the same direction: inertia not determined");
    return;
  }
  const double m = swx / sw;
  double var = 1.0 / sw;
  if (used.size() > 1) {
    double chi2 = 0.0;
    for (const auto& [v, se] : used) chi2 += (v - m) * (v - m) / (se * se);
    var *= std::max(1.0, chi2 / static_cast<double>(used.size() - 1));
  }
  r.tau_m_s = {m, std::sqrt(var)};
  // Partial derivatives of I with respect to tau_m, K and beta.
  const double K = r.K.value, beta = r.beta.value;
  const double I = m * K * (beta + K / R);
  const double dI_dtau = K * (beta + K / R);
  const double dI_dK = m * (beta + 2.0 * K / R);
  const double dI_dbeta = m * K;
  r.inertia_kgm2 = {I, std::sqrt(std::pow(dI_dtau * r.tau_m_s.std_error, 2) + std::pow(dI_dK * r.K.std_error, 2) +
                                 std::pow(dI_dbeta * r.beta.std_error, 2))};
}

/// 5c. Stall torque and no-load speed at the nominal voltage (eq. 12-13);
/// omega_NL = V / (K + R beta) keeps K and beta independent.
void nominal_figures(double V, double R, MotorIdResult& r) {
  const double K = r.K.value;
  r.stall_torque_nm = {K * V / R, V / R * r.K.std_error};
  const double den = K + R * r.beta.value;
  r.no_load_speed_radps = {V / den, V / (den * den) * std::hypot(r.K.std_error, R * r.beta.std_error)};
}

}  // namespace

MotorIdResult identify_motor(const MotorLog& log, const MotorIdOptions& opt) {
  check_motor_id_options(opt);
  check_motor_log(log);
  const MotorIdInput in = prepare_motor_log(log, opt);
  MotorIdResult r;
  r.resistance_ohm = opt.resistance_ohm;
  r.nominal_voltage_v = opt.nominal_voltage_v;
  r.counts_per_rev = opt.counts_per_rev;
  r.segments = constant_duty_segments(log, opt.duty_tolerance);
  const double tau_typ = typical_tau(in, r.segments);
  choose_settle_time(opt, tau_typ, r);
  const std::vector<std::size_t> levels = steady_levels(in, r);
  orient_levels(log, levels, r);
  const Lsq kfit = fit_back_emf(log, levels, opt.resistance_ohm, r);
  const Lsq ifit = fit_friction(in, levels, r);
  warn_about_fits(in, kfit, ifit, r);
  fit_steps(in, tau_typ, r);
  tau_and_inertia(opt.resistance_ohm, r);
  nominal_figures(opt.nominal_voltage_v, opt.resistance_ohm, r);
  return r;
}

}  // namespace bb

#include <charconv>
#include <fstream>

namespace bb {

void write_motor_log_csv(const std::string& path, const MotorLog& log) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("cannot create " + path);
  out << "t,duty,voltage,current,encoder\n";
  std::string line;
  char buf[64];
  auto put = [&](double v, char sep) {
    const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
    line.append(buf, ec == std::errc() ? end : buf);
    line.push_back(sep);
  };
  for (std::size_t k = 0; k < log.size(); ++k) {
    line.clear();
    put(log.t_s[k], ',');
    put(log.duty[k], ',');
    put(log.voltage_v[k], ',');
    put(log.current_a[k], ',');
    put(log.encoder_counts[k], '\n');
    out << line;
  }
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace bb
