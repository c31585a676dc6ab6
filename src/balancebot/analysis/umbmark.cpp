#include "balancebot/analysis/umbmark.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace bb {
namespace {

Point2 centre_of_gravity(const std::vector<Point2>& v, const char* which) {
  if (v.empty()) throw std::invalid_argument(std::string("umbmark: no ") + which + " runs");
  Point2 c;
  for (const Point2& p : v) {
    if (!std::isfinite(p.x_m) || !std::isfinite(p.y_m))
      throw std::invalid_argument(std::string("umbmark: a ") + which + " return error is not finite");
    c.x_m += p.x_m;
    c.y_m += p.y_m;
  }
  c.x_m /= static_cast<double>(v.size());
  c.y_m /= static_cast<double>(v.size());
  return c;
}

}  // namespace

UmbmarkResult umbmark(double side_m, double baseline_m, const std::vector<Point2>& cw_errors,
                      const std::vector<Point2>& ccw_errors) {
  if (!(side_m > 0.0) || !std::isfinite(side_m)) throw std::invalid_argument("umbmark: the side of the square must be > 0");
  if (!(baseline_m > 0.0) || !std::isfinite(baseline_m)) throw std::invalid_argument("umbmark: the baseline must be > 0");
  UmbmarkResult r;
  r.cg_cw = centre_of_gravity(cw_errors, "clockwise");
  r.cg_ccw = centre_of_gravity(ccw_errors, "counter-clockwise");
  const double k = -4.0 * side_m;
  r.alpha_x_rad = (r.cg_cw.x_m + r.cg_ccw.x_m) / k;
  r.alpha_y_rad = (r.cg_cw.y_m - r.cg_ccw.y_m) / k;
  r.beta_x_rad = (r.cg_cw.x_m - r.cg_ccw.x_m) / k;
  r.beta_y_rad = (r.cg_cw.y_m + r.cg_ccw.y_m) / k;
  r.alpha_rad = 0.5 * (r.alpha_x_rad + r.alpha_y_rad);
  r.beta_rad = 0.5 * (r.beta_x_rad + r.beta_y_rad);
  constexpr double quarter = std::numbers::pi / 2;
  if (std::abs(r.beta_rad) >= quarter || r.alpha_rad >= quarter)
    throw std::invalid_argument("umbmark: the return errors are too large for the small-angle model (|beta| or alpha >= pi/2)");
  // E_d = (R + b/2)/(R - b/2) with R = (L/2)/sin(beta/2); multiplied through by
  // sin(beta/2) so that beta = 0 (R infinite) gives exactly 1.
  const double s = std::sin(0.5 * r.beta_rad);
  r.e_d = (0.5 * side_m + 0.5 * baseline_m * s) / (0.5 * side_m - 0.5 * baseline_m * s);
  r.e_b = quarter / (quarter - r.alpha_rad);
  r.c_left = 2.0 / (r.e_d + 1.0);
  r.c_right = 2.0 / (1.0 / r.e_d + 1.0);
  r.e_max_syst_m = std::max(std::hypot(r.cg_cw.x_m, r.cg_cw.y_m), std::hypot(r.cg_ccw.x_m, r.cg_ccw.y_m));
  return r;
}

WheelGeometry apply_umbmark(const WheelGeometry& g, const UmbmarkResult& r) {
  WheelGeometry out = g;
  out.left_radius_m = g.left_radius_m * r.c_left;
  out.right_radius_m = g.right_radius_m * r.c_right;
  out.baseline_m = g.baseline_m * r.e_b;
  return out;
}

}  // namespace bb
