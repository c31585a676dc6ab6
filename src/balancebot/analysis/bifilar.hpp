#pragma once
/// @file bifilar.hpp
/// Body moment of inertia from a bifilar (two-string) torsion pendulum, the
/// method of the ROB 550 course kit. The body hangs from two vertical strings
/// of length L, attached a distance d apart, symmetrically about the vertical
/// axis through its centre of mass (the axis to measure); twisted by psi it
/// rises and swings back.
///
/// Derivation (small angle): each string carries m g / 2 and, for a twist psi,
/// leans by alpha = (d/2) psi / L, so its horizontal pull (m g / 2) alpha acts at
/// the lever arm d/2. The two strings give the restoring torque
/// @f[ \tau = -2 \cdot \frac{m g}{2} \cdot \frac{d \psi}{2 L} \cdot \frac{d}{2} = -\frac{m g d^2}{4 L} \psi , @f]
/// so I psi'' = tau oscillates with omega_0^2 = m g d^2 / (4 L I), T_0 = 2 pi / omega_0, and
/// @f[ I = \frac{m g d^2 T_0^2}{16 \pi^2 L} . @f]
/// (e.g. M. R. Jardin and E. R. Mueller, "Optimized measurements of unmanned-air-vehicle mass
/// moment of inertia with a bifilar pendulum", J. Aircraft 46(3), 2009.)
///
/// Large amplitude: with r = d/2 the exact geometry lifts the body by
/// z(psi) = L - sqrt(L^2 - 4 r^2 sin^2(psi/2)) ~ r^2 (1 - cos psi) / L, a simple
/// pendulum in psi up to terms of order (r psi / L)^2. Its period grows with the
/// amplitude psi_0 as T = T_0 (2/pi) K(sin(psi_0/2)) (K: complete elliptic
/// integral of the first kind; 1 + psi_0^2/16 + ...: +1.6 % on T, +3.2 % on I at
/// 0.5 rad), and its peak rate is Omega = 2 omega_0 sin(psi_0/2). Both are used to
/// recover T_0 from a measured period. Light viscous damping (decay rate
/// sigma) lowers the observed frequency to omega_d = sqrt(omega_0^2 - sigma^2);
/// the gyro-trace analysis corrects that too.

#include "balancebot/analysis/motor_id.hpp"  // MeasuredValue
#include "balancebot/analysis/numeric_csv.hpp"

#include <string>
#include <vector>

namespace bb {

struct BifilarGeometry {
  double mass_kg = 0.0;           ///< m, everything that hangs (strings' own mass neglected)
  double string_length_m = 0.0;   ///< L, vertical length of each string
  double separation_m = 0.0;      ///< d, distance between the two strings
  double gravity_mps2 = 9.81;     ///< g
};

/// I = m g d^2 T_0^2 / (16 pi^2 L) for a small-amplitude, undamped period T_0.
/// @throws std::invalid_argument unless every input is finite and > 0.
double bifilar_inertia(const BifilarGeometry& geometry, double period_s);

/// T_0 = T pi / (2 K(sin(psi_0/2))): the small-amplitude period of a period T
/// measured at angular amplitude psi_0 (rad, in [0, pi)).
/// @throws std::invalid_argument for psi_0 outside [0, pi) or T <= 0.
double small_amplitude_period(double period_s, double amplitude_rad);

/// Period analysis of a rate-gyro trace of the oscillation.
struct BifilarTraceFit {
  MeasuredValue period_s;          ///< T_0: small-amplitude, undamped period
  MeasuredValue measured_period_s; ///< mean observed (damped, finite-amplitude) period
  double amplitude_rad = 0.0; ///< mean swing amplitude psi_0 over the cycles used
  double first_amplitude_rad = 0.0, last_amplitude_rad = 0.0;
  double damping_ratio = 0.0; ///< zeta = sigma / omega_0 from the decay of the peaks
  double gyro_bias_radps = 0.0;  ///< estimated and removed
  double noise_radps = 0.0;   ///< estimated white noise of the trace (1 sigma)
  int cycles = 0;             ///< full cycles used
  std::vector<double> cycle_period_s;     ///< per cycle: undamped period at that cycle's amplitude
  std::vector<double> cycle_amplitude_rad;  ///< per cycle: swing amplitude psi_0
  double t_first_s = 0.0, t_last_s = 0.0;  ///< first and last zero crossing used
};

/// Extracts T_0 from a gyro trace: bias removed (mean over whole cycles);
/// zero crossings found with hysteresis and placed by a straight-line fit of the
/// samples near zero (the rate's inflection point, where it is most linear);
/// each half cycle's peak rate by a least-squares half-sine; per full cycle,
/// omega_0 from the pendulum relation T = (4 / omega_0) K(Omega / (2 omega_0))
/// (fixed-point iteration), then the damping correction omega_0^2 + sigma^2.
/// Cycles whose peak falls below 20 noise sigmas are not used. Standard errors
/// (5 cycles or more): consecutive cycles share a zero crossing, so the mean
/// period's error is that of the first and last crossing over the number of
/// cycles, the crossing error taken from the second differences of the cycles'
/// periods, plus each cycle's amplitude-correction error (its peak rate's).
/// @throws MeasurementError if fewer than 2 full cycles can be found (the
///         message says how many zero crossings and the trace's amplitude),
///         sizes differ, or time does not increase.
BifilarTraceFit fit_bifilar_trace(const std::vector<double>& t_s, const std::vector<double>& gyro_radps,
                                  const std::string& source = "gyro trace");

/// Inertia with its standard error from a period estimate (dI/I = 2 dT/T;
/// geometry taken as exact).
MeasuredValue bifilar_inertia(const BifilarGeometry& geometry, const MeasuredValue& period_s);

/// The inertia for which the exact bifilar model (model/bifilar_pendulum.hpp:
/// string geometry and the body's vertical motion, no small-angle or
/// simple-pendulum approximation) swings with the undamped period `period_s`
/// at `amplitude_rad`. Fixed point I <- I (T / T_exact(I))^2 from the
/// elliptic-corrected formula; converges in a few steps.
/// @throws std::invalid_argument for bad geometry or amplitude outside (0, pi/2] (0 gives the formula).
double bifilar_inertia_exact(const BifilarGeometry& geometry, double period_s, double amplitude_rad);

/// Same per cycle of a trace fit: the mean over the cycles, with the period's
/// standard error propagated (I ~ T^2; the cycles share their zero crossings, so
/// their scatter over sqrt(n) would overstate it); with fewer than 5 cycles the
/// cycles' scatter.
MeasuredValue bifilar_inertia_exact(const BifilarGeometry& geometry, const BifilarTraceFit& fit);

}  // namespace bb
