#pragma once
/// @file bifilar_pendulum.hpp
/// The nonlinear bifilar (two-string) torsion pendulum, for simulated inertia
/// measurements (scenario `bifilar`). A rigid body of mass m and moment of
/// inertia I about the vertical axis through its centre of mass hangs from two
/// inextensible strings of length L attached at radius r = d/2 on both sides of
/// that axis (same radius at the ceiling). Twisting it by psi lifts it by
///   z(psi) = L - h(psi),   h = sqrt(L^2 - 4 r^2 sin^2(psi/2)),
/// and the Lagrangian T = (I + m z'^2) psi'^2 / 2, U = m g z gives
///   (I + m z'^2) psi'' + m z' z'' psi'^2 + m g z' + c psi' = 0
/// with z' = r^2 sin(psi) / h and z'' = (r^2 cos(psi) + z'^2) / h, plus a light
/// viscous damping c = 2 zeta sqrt(k I), k = m g r^2 / L the small-angle
/// stiffness. No small-angle approximation: the analysis's large-amplitude
/// correction is tested against this, and `balancebot inertia` inverts
/// bifilar_exact_period for I.

#include <vector>

namespace bb {

struct BifilarPendulum {
  double mass_kg = 1.0;
  double inertia_kgm2 = 0.004;    ///< I about the vertical axis through the centre of mass
  double string_length_m = 1.0;   ///< L
  double separation_m = 0.2;      ///< d = 2 r
  double gravity_mps2 = 9.81;
  double damping_ratio = 0.0;     ///< zeta of the small-angle motion
};

/// Twist rate psi'(t_k), t_k = k dt for k = 0..floor(duration/dt), after release
/// at rest from psi(0) = amplitude_rad; classical RK4 at dt / substeps.
/// @throws std::invalid_argument for non-positive parameters, amplitude outside
///         (0, pi/2], d >= L, or substeps < 1.
std::vector<double> bifilar_rate_trace(const BifilarPendulum& p, double amplitude_rad, double duration_s, double dt_s,
                                       int substeps = 20);

/// Twist acceleration psi'' of the model above (for tests).
double bifilar_acceleration(const BifilarPendulum& p, double psi, double psi_dot);

/// Period of the undamped swing (damping_ratio ignored) released at rest from
/// `amplitude_rad`: twice the time to the opposite turning point, RK4 with
/// `steps_per_half` steps per half period and the turning point interpolated.
/// @throws std::invalid_argument as bifilar_rate_trace.
double bifilar_exact_period(const BifilarPendulum& p, double amplitude_rad, int steps_per_half = 2000);

}  // namespace bb
