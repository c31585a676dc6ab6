#pragma once
/// @file umbmark.hpp
/// UMBmark odometry calibration: J. Borenstein and L. Feng, "Measurement and
/// correction of systematic odometry errors in mobile robots", IEEE Trans.
/// Robotics and Automation 12(6), 1996.
///
/// The robot drives a square of side L clockwise and counter-clockwise (n runs
/// each), starting at the origin facing +x, using its odometry. At the end of
/// each run the return-position error is eps = (x_true - x_odometry,
/// y_true - y_odometry). Two systematic errors explain them:
///  - type A, the effective baseline is wrong: every 90 deg turn is short by
///    alpha (same magnitude in both directions);
///  - type B, the wheel diameters differ: every straight leg curves by beta
///    (counter-clockwise positive, same sign in both directions).
/// To first order (derived for the REP-103 frame used here; it gives the
/// paper's formulas) with the centres of gravity x_cw = mean(eps_x,cw), ...:
///   x_cw = y_cw = -2L(alpha + beta),   x_ccw = -y_ccw = 2L(beta - alpha), so
///   alpha = (x_cw + x_ccw)/(-4L) = (y_cw - y_ccw)/(-4L)   (paper eq. 10, 12)
///   beta  = (x_cw - x_ccw)/(-4L) = (y_cw + y_ccw)/(-4L)   (paper eq. 11, 13)
/// Both estimates of each angle are averaged (the least-squares solution of the
/// four equations). Then
///   R   = (L/2) / sin(beta/2)              radius of curvature of a "straight" leg
///   E_d = D_R / D_L = (R + b/2)/(R - b/2)  actual wheel-diameter ratio
///   E_b = (pi/2) / (pi/2 - alpha)          actual / assumed baseline
/// and the corrections: D_L' = 2/(E_d + 1) D_L, D_R' = 2/(1/E_d + 1) D_R
/// (average diameter kept), b' = E_b b.

#include "balancebot/analysis/path_metrics.hpp"
#include "balancebot/estimation/odometry.hpp"

#include <vector>

namespace bb {

struct UmbmarkResult {
  Point2 cg_cw;            ///< centre of gravity of the cw return errors (m)
  Point2 cg_ccw;           ///< centre of gravity of the ccw return errors (m)
  double alpha_rad = 0.0;  ///< type A: turn shortfall per 90 deg turn (+ = turns too short)
  double beta_rad = 0.0;   ///< type B: heading change per straight leg (+ = curves counter-clockwise)
  double alpha_x_rad = 0.0, alpha_y_rad = 0.0;  ///< the two estimates of alpha
  double beta_x_rad = 0.0, beta_y_rad = 0.0;    ///< the two estimates of beta
  double e_d = 1.0;        ///< D_R / D_L
  double e_b = 1.0;        ///< b_actual / b_assumed
  double c_left = 1.0;     ///< correction factor of the left wheel radius, 2/(E_d + 1)
  double c_right = 1.0;    ///< correction factor of the right wheel radius, 2/(1/E_d + 1)
  double e_max_syst_m = 0.0;  ///< UMBmark measure: max(|cg_cw|, |cg_ccw|)
};

/// @param side_m     side L of the square (> 0)
/// @param baseline_m baseline b the runs' odometry used (> 0)
/// @param cw_errors  return-position errors (true minus odometry) of the cw runs
/// @param ccw_errors same for the ccw runs
/// @throws std::invalid_argument if L or b is not positive, a list is empty or a
///         value is not finite, or the errors are too large for the small-angle
///         model (|beta| >= pi/2 or alpha >= pi/2).
UmbmarkResult umbmark(double side_m, double baseline_m, const std::vector<Point2>& cw_errors,
                      const std::vector<Point2>& ccw_errors);

/// `g` with the UMBmark corrections applied: r_L c_left, r_R c_right, b E_b.
WheelGeometry apply_umbmark(const WheelGeometry& g, const UmbmarkResult& r);

}  // namespace bb
