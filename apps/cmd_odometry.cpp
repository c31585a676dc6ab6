/// `balancebot odometry --input telemetry.csv [--json]`: replays the three
/// odometry models over a recorded log and compares each with the log's ground
/// truth (analysis/odometry_replay.hpp).
#include "command.hpp"

#include "balancebot/analysis/odometry_replay.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>
#include <memory>

namespace bb::app {
namespace {

nlohmann::json pose_json(const Pose2& p) { return {{"x_m", p.x_m}, {"y_m", p.y_m}, {"psi_rad", p.psi_rad}}; }

void setup_odometry(CLI::App& root) {
  auto opts = std::make_shared<CommonOptions>();
  auto input = std::make_shared<std::string>();
  CLI::App* sub = root.add_subcommand(
      "odometry", "Replay the three odometry models (arc, icr, gyro) over a telemetry log and compare each with its ground truth");
  add_common_options(sub, *opts);
  sub->add_option("--input", *input, "telemetry.csv to replay (a run directory holding telemetry.csv also works)")->required();
  sub->footer(
      "\nExamples:\n"
      "  balancebot sim --scenario square --side 0.5 --out sq > /dev/null  # a square with ground truth\n"
      "  balancebot odometry --input sq                                    # each odometry model against it\n");
  sub->callback([opts, input] {
    const Config cfg = opts->load();
    std::string path = *input;
    if (path.size() < 4 || path.compare(path.size() - 4, 4, ".csv") != 0) path += "/telemetry.csv";
    TelemetryLog log;
    try {
      log = read_telemetry_csv(path);
    } catch (const std::exception& e) {
      throw UsageError(std::string("--input ") + *input + ": " + e.what());
    }
    OdometryReplay r;
    try {
      r = replay_odometry(log, odometry_geometry(cfg.odometry, cfg.robot), cfg.odometry, cfg.motors.left.encoder_polarity,
                          cfg.motors.right.encoder_polarity);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--input ") + path + ": " + e.what());
    }
    const OdometryModel models[3] = {OdometryModel::arc, OdometryModel::icr, OdometryModel::gyro};
    if (opts->json) {
      nlohmann::json j;
      j["input"] = path;
      j["rows"] = r.rows;
      j["stopped_early"] = log.stopped_early;
      if (log.stopped_early) j["problem"] = log.problem;
      j["has_truth"] = r.has_truth;
      j["gyro_bias_radps"] = r.gyro_bias_radps;
      if (r.has_truth) j["final_truth"] = pose_json(r.final_truth);
      for (int k = 0; k < 3; ++k) {
        const ModelReplay& m = r.models[static_cast<std::size_t>(k)];
        nlohmann::json mj;
        mj["final"] = pose_json(m.final_pose);
        if (m.has_truth) {
          mj["drift"] = {{"x_m", m.drift.dx_m}, {"y_m", m.drift.dy_m}, {"distance_m", m.drift.distance_m}, {"heading_rad", m.drift.dpsi_rad}};
          mj["rms_position_error_m"] = m.rms_position_error_m;
          mj["max_position_error_m"] = m.max_position_error_m;
          mj["rms_heading_error_rad"] = m.rms_heading_error_rad;
        }
        if (m.max_logged_difference_m >= 0.0) mj["max_difference_from_logged_m"] = m.max_logged_difference_m;
        j["models"][std::string(to_string(models[k]))] = mj;
      }
      std::cout << j.dump(2) << "\n";
      return;
    }
    std::printf("%s: %zu rows%s, gyro bias %.6g rad/s\n", path.c_str(), r.rows, r.has_truth ? ", with ground truth" : ", no ground truth",
                r.gyro_bias_radps);
    if (log.stopped_early) std::printf("  (log stopped early: %s)\n", log.problem.c_str());
    if (r.has_truth)
      std::printf("true final pose: x %.4f m  y %.4f m  psi %.4f rad\n", r.final_truth.x_m, r.final_truth.y_m, r.final_truth.psi_rad);
    std::printf("%-5s %10s %10s %10s %12s %12s %12s %12s\n", "model", "x_m", "y_m", "psi_rad", "drift_m", "drift_rad", "rms_pos_m",
                "max_pos_m");
    for (int k = 0; k < 3; ++k) {
      const ModelReplay& m = r.models[static_cast<std::size_t>(k)];
      std::printf("%-5s %10.4f %10.4f %10.4f", std::string(to_string(models[k])).c_str(), m.final_pose.x_m, m.final_pose.y_m, m.final_pose.psi_rad);
      if (m.has_truth)
        std::printf(" %12.5f %12.5f %12.5f %12.5f", m.drift.distance_m, m.drift.dpsi_rad, m.rms_position_error_m, m.max_position_error_m);
      std::printf("\n");
    }
  });
}

}  // namespace
BB_REGISTER_COMMAND("odometry", setup_odometry);
}  // namespace bb::app
