#include "balancebot/analysis/odometry_replay.hpp"

#include "balancebot/analysis/numeric_csv.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace bb {

OdometryReplay replay_odometry(const TelemetryLog& log, const WheelGeometry& geometry, const OdometryParams& params,
                               int pol_left, int pol_right) {
  if (log.rows.empty()) throw std::invalid_argument("the log has no rows");
  for (const char* col : {"t", "enc_left", "enc_right"})
    if (!log.has_column(col)) throw std::invalid_argument(std::string("the log has no '") + col + "' column");
  OdometryReplay out;
  out.rows = log.rows.size();
  out.has_truth = log.has_column("true_x") && log.has_column("true_y") && log.has_column("true_psi");
  const TelemetryRow& first = log.rows.front();
  const bool truth0 = out.has_truth && std::isfinite(first.true_x) && std::isfinite(first.true_y) && std::isfinite(first.true_psi);
  const Pose2 start = truth0 ? Pose2{first.true_x, first.true_y, first.true_psi} : Pose2{};
  // Counts beyond 2^53 (where a double stops holding every integer) cannot come
  // from an encoder; refused before the int64 arithmetic of the odometry, which
  // they would overflow (found by fuzz/telemetry_fuzz.cpp).
  for (std::size_t i = 0; i < log.rows.size(); ++i)
    for (const auto& [name, v] : {std::pair{"enc_left", log.rows[i].enc_left}, std::pair{"enc_right", log.rows[i].enc_right}})
      if (std::isfinite(v) && !(std::abs(v) <= kMaxReplayEncoderCounts))
        throw std::invalid_argument("row " + std::to_string(i + 1) + " (line " + std::to_string(i + 2) + "): " + name + " = " +
                                    measurement_number_text(v) + " is not an encoder count (|count| <= 2^53)");
  auto counts = [](double v) { return static_cast<std::int64_t>(std::llround(std::isfinite(v) ? v : 0.0)); };
  auto theta_of = [](const TelemetryRow& r) { return std::isfinite(r.theta) ? r.theta : 0.0; };

  OdometryTracker tracker(geometry, params);
  tracker.reset(start, pol_left * counts(first.enc_left), pol_right * counts(first.enc_right), theta_of(first));
  std::array<double, 3> sum_e2{}, sum_h2{};
  std::size_t n_truth = 0;
  const OdometryModel models[3] = {OdometryModel::arc, OdometryModel::icr, OdometryModel::gyro};
  const bool logged[3] = {log.has_column("odo_arc_x"), log.has_column("odo_icr_x"), log.has_column("odo_gyro_x")};
  double prev_t = first.t;
  for (std::size_t i = 1; i < log.rows.size(); ++i) {
    const TelemetryRow& r = log.rows[i];
    OdometryInput in;
    in.enc_left = pol_left * counts(r.enc_left);
    in.enc_right = pol_right * counts(r.enc_right);
    in.gyro_x_radps = std::isfinite(r.gyro_x) ? r.gyro_x : 0.0;
    in.gyro_z_radps = r.gyro_z;
    in.gyro_valid = std::isfinite(r.gyro_z);
    in.theta_rad = theta_of(r);
    in.dt_s = std::isfinite(r.t) && std::isfinite(prev_t) && r.t > prev_t ? r.t - prev_t : 0.0;
    in.still = !(r.armed > 0.5) && std::isfinite(r.t) && r.t - first.t <= params.gyro_bias_window_s;
    prev_t = std::isfinite(r.t) ? r.t : prev_t;
    tracker.update(in);
    const bool truth_here = out.has_truth && std::isfinite(r.true_x) && std::isfinite(r.true_y) && std::isfinite(r.true_psi);
    if (truth_here) ++n_truth;
    for (int k = 0; k < 3; ++k) {
      const Pose2& p = tracker.pose(models[k]);
      ModelReplay& m = out.models[static_cast<std::size_t>(k)];
      if (truth_here) {
        const double e = std::hypot(p.x_m - r.true_x, p.y_m - r.true_y);
        const double h = wrap_angle(p.psi_rad - r.true_psi);
        sum_e2[static_cast<std::size_t>(k)] += e * e;
        sum_h2[static_cast<std::size_t>(k)] += h * h;
        m.max_position_error_m = std::max(m.max_position_error_m, e);
      }
      if (logged[k]) {
        const double lx = k == 0 ? r.odo_arc_x : k == 1 ? r.odo_icr_x : r.odo_gyro_x;
        const double ly = k == 0 ? r.odo_arc_y : k == 1 ? r.odo_icr_y : r.odo_gyro_y;
        if (std::isfinite(lx) && std::isfinite(ly))
          m.max_logged_difference_m = std::max({m.max_logged_difference_m, 0.0, std::hypot(p.x_m - lx, p.y_m - ly)});
      }
    }
  }
  out.gyro_bias_radps = tracker.gyro_bias_radps();
  const TelemetryRow& last = log.rows.back();
  out.final_truth = {last.true_x, last.true_y, last.true_psi};
  for (int k = 0; k < 3; ++k) {
    ModelReplay& m = out.models[static_cast<std::size_t>(k)];
    m.final_pose = tracker.pose(models[k]);
    m.has_truth = n_truth > 0;
    if (n_truth > 0) {
      m.rms_position_error_m = std::sqrt(sum_e2[static_cast<std::size_t>(k)] / static_cast<double>(n_truth));
      m.rms_heading_error_rad = std::sqrt(sum_h2[static_cast<std::size_t>(k)] / static_cast<double>(n_truth));
      if (std::isfinite(out.final_truth.x_m)) m.drift = odometry_drift(m.final_pose, out.final_truth);
    }
  }
  return out;
}

}  // namespace bb
