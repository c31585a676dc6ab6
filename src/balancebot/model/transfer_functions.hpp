#pragma once
/// @file transfer_functions.hpp
/// The report's loop transfer functions, computed from the configured model
/// (never hard-coded; reading notes on eq. 15, 16, 19, 20).

#include "balancebot/core/linear_system.hpp"
#include "balancebot/model/planar_model.hpp"

namespace bb {

/// G1(s) = theta(s) / u(s), inner loop (report eq. 15-16), from the linear model;
/// the unobservable wheel-angle integrator (a pole and zero at s = 0) is cancelled.
/// For Table IV this is -170.5 s / (s^3 + 16.06 s^2 - 91.04 s - 576.8).
TransferFunction g1_theta_per_duty(const LinearModel& m);

/// G2(s) = phi(s) / theta(s), outer loop (report eq. 19-20). Adding the two model
/// equations eliminates the motor torque: (a + c) phi_dd + (c + d) theta_dd = m_b g L theta, so
/// G2 = (-(c + d) s^2 + m_b g L) / ((a + c) s^2). For Table IV: (-3.02 s^2 + 144.7) / s^2.
TransferFunction g2_phi_per_theta(const PlanarCoefficients& k);

/// phi(s) / u(s) from the linear model (= G1 G2).
TransferFunction phi_per_duty(const LinearModel& m);

}  // namespace bb
