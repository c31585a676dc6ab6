#pragma once
/// @file design_plots.hpp
/// The data of the design plots (`balancebot design --html`, and the design section of
/// each run's report): Bode plots of the loops with their gain and phase margins, the
/// pole-zero map of the open and closed loops, the root locus of the inner loop and the
/// linear step responses of both controllers. Everything is discrete (ZOH model at
/// control.dt_s), as the robot runs it; frequencies in rad/s up to Nyquist (pi / dt).

#include "balancebot/control/design.hpp"

#include <complex>
#include <string>
#include <vector>

namespace bb {

/// Bode data of a discrete transfer function L(e^{j w dt}) on a grid of w [rad/s].
struct BodeData {
  std::vector<double> magnitude_db;  ///< 20 log10 |L|
  std::vector<double> phase_deg;     ///< arg L, unwrapped along the grid (no jumps > 180 deg), first value in (-180, 180]
};

/// Bode data of `response(w)` (returns L(e^{j w dt})) on `omega_radps` (ascending).
template <class F>
BodeData bode(F&& response, const std::vector<double>& omega_radps);

/// `n` log-spaced frequencies from `lo` to `hi` inclusive [rad/s].
/// @throws std::invalid_argument unless 0 < lo < hi and n >= 2.
std::vector<double> log_grid(double lo, double hi, int n);

/// Closed-loop poles of 1 + k L(z) = 0, i.e. the roots of den(z) + k num(z), for each gain k
/// (the root locus of L). Roots sorted by real part, then imaginary part.
/// @throws std::invalid_argument if L is improper (deg num > deg den), has an empty or zero
///   leading denominator, or a gain is negative or not finite.
std::vector<std::vector<std::complex<double>>> root_locus(const DiscreteTf& loop, const std::vector<double>& gains);

/// One loop of the design, broken at one point, in the negative-feedback form 1 + L = 0.
struct DesignLoop {
  std::string key;    ///< "pid_inner", "pid_outer", "lqr"
  std::string label;  ///< legend text
  BodeData bode;      ///< on DesignPlots::omega_radps
  LoopMargins margins;
};

/// Everything the design plots show.
struct DesignPlots {
  double dt_s = 0.0;
  std::vector<double> omega_radps;  ///< 1e-2 .. pi/dt, log-spaced
  /// pid_inner: L = -D1(z) G1d(z), broken at the duty (its margins are PidDesign::inner);
  /// pid_outer: L = D2(z) P(z), P = phi / theta_ref of the plant with the inner loop closed, broken at theta_ref;
  /// lqr: L = K (zI - Ad)^-1 Bd, broken at the duty.
  std::vector<DesignLoop> loops;
  std::vector<std::complex<double>> plant_poles;         ///< eig(Ad): the open loop without controller
  std::vector<std::complex<double>> inner_open_poles;    ///< poles of L = -D1 G1d
  std::vector<std::complex<double>> inner_open_zeros;    ///< zeros of L (also the inner closed loop's zeros)
  std::vector<std::complex<double>> inner_closed_poles;  ///< the inner loop closed at the design gain, from the state space
                                                         ///< of [theta, theta_dot, phi_dot; D1] (the wheel angle's z = 1 left out)
  std::vector<std::complex<double>> pid_closed_poles;    ///< PidDesign::closed_loop_poles (plant + D1 + D2)
  std::vector<std::complex<double>> lqr_closed_poles;    ///< LqrDesign::closed_loop_poles
  std::vector<double> locus_gains;                       ///< k: 0, then log-spaced 1e-3 .. 5, with k = 1 (the design gain) included
  std::vector<std::vector<std::complex<double>>> locus_poles;  ///< root_locus(-D1 G1d, locus_gains)
  std::size_t locus_design_index = 0;                    ///< index of k = 1 in locus_gains
  double step_reference_rad = 1.0;                       ///< wheel-angle reference step of the step responses
  std::vector<LinearStepSample> pid_step, lqr_step;      ///< linear_step_response(..., StepTarget::phi, step_reference_rad, 5 s)
};

/// The design plots of `config` (whose design() is `d`).
/// @throws as design() and linear_step_response().
DesignPlots design_plots(const ControllerConfig& config, const DesignResult& d);

template <class F>
BodeData bode(F&& response, const std::vector<double>& omega_radps) {
  BodeData b;
  b.magnitude_db.reserve(omega_radps.size());
  b.phase_deg.reserve(omega_radps.size());
  double prev = 0.0;
  for (std::size_t i = 0; i < omega_radps.size(); ++i) {
    const std::complex<double> l = response(omega_radps[i]);
    b.magnitude_db.push_back(20.0 * std::log10(std::abs(l)));
    double p = std::arg(l) * 180.0 / 3.14159265358979323846;
    if (i > 0) {
      while (p - prev > 180.0) p -= 360.0;
      while (p - prev < -180.0) p += 360.0;
    }
    b.phase_deg.push_back(p);
    prev = p;
  }
  return b;
}

}  // namespace bb
