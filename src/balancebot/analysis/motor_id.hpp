#pragma once
/// @file motor_id.hpp
/// Identification of one DC gear motor from a bench log (report §II.A, eq. 1-14,
/// with the corrections of the reading notes on eq. 6-14): every quantity is at
/// the WHEEL (gearbox output) shaft.
///
/// Model (inductance neglected; duty in row k is the command in effect from t_k):
/// @f[ V = u\,V_{batt} = R i + K \omega \qquad (1),(3) @f]
/// @f[ K i = I \dot\omega + b \omega \;[+\, \tau_c\,\mathrm{sgn}\,\omega] \qquad (2),(5) @f]
/// A duty step therefore gives a first-order speed response with the mechanical
/// time constant
/// @f[ \tau_m = I / (b + K^2/R) \quad\Rightarrow\quad I = \tau_m (b + K^2/R) @f]
/// (reading notes on eq. 14; tau_m is the time to 63.2 % of the speed change),
/// and at the nominal voltage V the stall torque and no-load speed are
/// @f[ \tau_s = K V / R \quad (12) \qquad \omega_{NL} = K V / (K^2 + R b) \quad (13). @f]
///
/// Procedure (identify_motor):
///  1. segments: maximal runs of rows with the same duty (within a tolerance);
///  2. each duty change is a step: the wheel angle theta(t) = 2 pi E / N around it
///     is fitted with the exact first-order response (variable projection: linear
///     least squares in theta_0, omega_before, omega_after, a 1-D search in tau);
///  3. the steady part of each non-zero segment (after a settle time, by default
///     10 tau_m) gives the speed (slope of a straight-line fit of the angle, so the
///     encoder's quantisation averages out), the mean applied voltage u V_batt and
///     the mean current, each with its standard error;
///  4. K from V - R i = K omega across all levels (weighted least squares through
///     the origin), and beta = b / K from i = beta omega [+ gamma sgn omega]: the
///     friction comes from the measured current, which sees b directly, instead of
///     from the speeds, which b moves by only R b / K^2 = 0.2 %;
///  5. tau_m as the weighted mean of the steps' fits, I = tau_m (b + K^2/R),
///     tau_s and omega_NL at the nominal voltage, with propagated uncertainties.
/// Uncertainties are one standard error; a fit's error is scaled up by
/// sqrt(chi^2 / dof) when the scatter exceeds what the per-level errors explain.

#include "balancebot/analysis/numeric_csv.hpp"

#include <limits>
#include <string>
#include <vector>

namespace bb {

/// A value with its standard error (NaN value: not determined).
struct Estimate {
  double value = std::numeric_limits<double>::quiet_NaN();
  double std_error = std::numeric_limits<double>::quiet_NaN();
  [[nodiscard]] bool known() const;
  /// std_error / |value| (NaN if unknown).
  [[nodiscard]] double relative_error() const;
};

/// A bench log of one motor: CSV columns t,duty,voltage,current,encoder.
struct MotorLog {
  std::string source;                  ///< file name, for messages
  std::vector<double> t_s;             ///< sample time, strictly increasing
  std::vector<double> duty;            ///< command in [-1, 1], in effect from t_s[k]
  std::vector<double> voltage_v;       ///< battery voltage, > 0
  std::vector<double> current_a;       ///< motor current, positive when driven by positive duty
  std::vector<double> encoder_counts;  ///< wheel encoder counts (cumulative)
  std::vector<int> line;               ///< 1-based file line of each row
  [[nodiscard]] std::size_t size() const { return t_s.size(); }
};

/// Reads a motor log and checks it: columns present, every value finite, at
/// least 10 rows, time strictly increasing, duty in [-1, 1], battery voltage > 0.
/// @throws MeasurementError naming the file and line at fault.
MotorLog read_motor_log(const std::string& path);
/// Checks a log built in memory the same way.
/// @throws MeasurementError
void check_motor_log(const MotorLog& log);

struct MotorIdOptions {
  double resistance_ohm = std::numeric_limits<double>::quiet_NaN();  ///< R, measured (multimeter); > 0
  double counts_per_rev = 979.62;     ///< encoder counts per wheel revolution
  double nominal_voltage_v = 12.0;    ///< V of eq. 12-13
  double settle_time_s = std::numeric_limits<double>::quiet_NaN();  ///< NaN: 10 tau_m (0.5 s without a step)
  double duty_tolerance = 1e-6;       ///< rows whose duty differs by less belong to one segment
  bool coulomb = false;               ///< also fit a Coulomb friction torque tau_c sgn(omega)
  int min_steady_samples = 20;        ///< fewer steady samples: the segment is not steady
};

/// One constant-duty segment of the log.
struct MotorSegment {
  std::size_t first = 0, last = 0;    ///< row range [first, last] (inclusive)
  double t_first_s = 0.0, t_last_s = 0.0;  ///< times of the first and last row
  double duty = 0.0;
  bool steady = false;                ///< has a steady part used in the K, b fits
  std::size_t steady_first = 0;       ///< first row of the steady part
  std::size_t steady_samples = 0;
  double t_steady_s = 0.0;            ///< time of the first steady row
  Estimate speed_radps;               ///< steady wheel speed (sign: as the duty)
  Estimate voltage_v;                 ///< mean applied voltage u V_batt
  Estimate current_a;                 ///< mean current
  double speed_fit_rms_counts = 0.0;  ///< RMS residual of the angle's straight-line fit
};

/// First-order fit of one duty step.
struct StepFit {
  std::size_t row = 0;                ///< first row at the new duty
  double t_step_s = 0.0;
  double duty_before = 0.0, duty_after = 0.0;
  double speed_before_radps = 0.0, speed_after_radps = 0.0;  ///< fitted
  Estimate tau_s;                     ///< mechanical time constant
  double rms_residual_counts = 0.0;   ///< RMS residual of the angle fit
  std::size_t samples = 0;            ///< rows in the fit window
  bool used = false;                  ///< enters tau_m
  std::string note;                   ///< why not used
};

struct MotorIdResult {
  std::vector<MotorSegment> segments;
  std::vector<StepFit> steps;
  int encoder_sign = 1;               ///< -1: counts decrease for positive duty (speeds were negated)
  double settle_time_s = 0.0;         ///< settle time used
  double resistance_ohm = 0.0, nominal_voltage_v = 0.0, counts_per_rev = 0.0;  ///< inputs, echoed
  std::size_t levels = 0;             ///< steady levels in the fits
  Estimate K;                         ///< torque / back-EMF constant, N m/A = V s/rad
  double K_residual_rms_v = 0.0;      ///< RMS of V - R i - K omega over the levels
  Estimate beta;                      ///< i / omega, A s/rad (= b / K)
  Estimate coulomb_current_a;         ///< gamma (coulomb only)
  double current_residual_rms_a = 0.0;  ///< RMS of i - beta omega [- gamma sgn omega]
  Estimate b;                         ///< viscous friction b = K beta, N m s/rad
  Estimate coulomb_torque_nm;         ///< tau_c = K gamma (coulomb only)
  Estimate tau_m_s;                   ///< mechanical time constant (weighted mean of used steps)
  Estimate inertia_kgm2;              ///< I = tau_m (b + K^2/R)
  Estimate stall_torque_nm;           ///< K V / R at the nominal voltage
  Estimate no_load_speed_radps;       ///< K V / (K^2 + R b) at the nominal voltage
  std::vector<std::string> warnings;
};

/// @throws MeasurementError for a log that cannot identify the motor: no steady
///         segment, a non-zero-duty segment where the wheel does not turn (named by
///         lines, time and duty), speeds of opposite sign to the applied voltage
///         across levels; std::invalid_argument for bad options (R <= 0, ...).
MotorIdResult identify_motor(const MotorLog& log, const MotorIdOptions& options);

/// Derived motor quantities at voltage V (eq. 12-13 and the reading notes on eq. 14).
struct MotorDerived {
  double stall_torque_nm = 0.0;      ///< K V / R
  double no_load_speed_radps = 0.0;  ///< K V / (K^2 + R b)
  double damping_nms_per_rad = 0.0;  ///< b + K^2/R: total speed damping when voltage-driven
};
/// @throws std::invalid_argument unless K > 0, R > 0, b >= 0, V > 0 (finite).
MotorDerived motor_derived(double K, double R, double b, double V);

/// I = tau_m (b + K^2/R) (reading notes on eq. 14).
/// @throws std::invalid_argument unless tau_m > 0 and the motor_derived rules hold.
double inertia_from_time_constant(double tau_m_s, double K, double R, double b);

/// Result of fitting a first-order step response to a wheel angle.
struct FirstOrderFit {
  double theta0_rad = 0.0;   ///< angle at the step
  double omega_before = 0.0, omega_after = 0.0;  ///< rad/s
  Estimate tau_s;
  double rms_residual_rad = 0.0;
};
/// Fits theta(t) = theta0 + omega_before s            (s = t - t_step < 0)
///      theta(t) = theta0 + omega_after s + (omega_before - omega_after) tau (1 - e^{-s/tau})   (s >= 0)
/// the angle of a first-order speed response to a step at t_step, by variable
/// projection (tau searched on a log grid then refined by golden section in
/// [tau_min, tau_max]). The standard error of tau comes from the Gauss-Newton
/// covariance of all four parameters. Needs >= 6 samples with s >= 0.
/// @throws std::invalid_argument for mismatched sizes, too few samples, a bad range.
FirstOrderFit fit_first_order_step(const std::vector<double>& t_s, const std::vector<double>& theta_rad,
                                   double t_step_s, double tau_min_s, double tau_max_s);

}  // namespace bb

namespace bb {
/// Writes `log` as the CSV read_motor_log reads (header t,duty,voltage,current,encoder;
/// numbers in shortest round-trip form).
/// @throws std::runtime_error if the file cannot be written.
void write_motor_log_csv(const std::string& path, const MotorLog& log);
}  // namespace bb
