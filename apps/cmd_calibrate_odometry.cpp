/// `balancebot calibrate-odometry --cw RUN... --ccw RUN...`: UMBmark (Borenstein
/// & Feng 1996, analysis/umbmark.hpp) from clockwise and counter-clockwise square
/// runs; prints (and with --write saves) the corrected odometry geometry.
#include "command.hpp"

#include "balancebot/analysis/umbmark.hpp"
#include "balancebot/core/text.hpp"
#include "balancebot/io/telemetry_csv.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

namespace bb::app {
namespace {

struct RunError {
  std::string path;
  Point2 error;           // true minus odometry at the end
  double side_m = NAN;    // from summary.json, when there
};

RunError read_run(const std::string& arg) {
  namespace fs = std::filesystem;
  RunError r;
  std::string csv = arg;
  std::string summary;
  if (fs::is_directory(arg)) {
    csv = (fs::path(arg) / "telemetry.csv").string();
    summary = (fs::path(arg) / "summary.json").string();
  }
  TelemetryLog log;
  try {
    log = read_telemetry_csv(csv);
  } catch (const std::exception& e) {
    throw UsageError(arg + ": " + e.what());
  }
  if (log.rows.empty()) throw UsageError(csv + ": no rows");
  for (const char* col : {"x", "y", "true_x", "true_y"})
    if (!log.has_column(col)) throw UsageError(csv + ": no '" + col + "' column (UMBmark needs odometry and ground truth)");
  const TelemetryRow& last = log.rows.back();
  if (!std::isfinite(last.x) || !std::isfinite(last.y) || !std::isfinite(last.true_x) || !std::isfinite(last.true_y))
    throw UsageError(csv + ": the last row lacks x, y, true_x or true_y");
  r.path = csv;
  r.error = {last.true_x - last.x, last.true_y - last.y};
  if (!summary.empty() && fs::exists(summary)) {
    std::ifstream in(summary);
    nlohmann::json j;
    try {
      in >> j;
    } catch (const std::exception& e) {
      throw UsageError(summary + ": " + e.what());
    }
    if (j.contains("square") && j["square"].contains("side_m")) r.side_m = j["square"]["side_m"].get<double>();
    if (j.value("odometry_model", std::string("arc")) == "gyro")
      throw UsageError(summary + ": the run was driven on the gyro-fused odometry; UMBmark calibrates the encoder models (arc, icr)");
    if (j.contains("square") && !j["square"].value("completed", true))
      throw UsageError(summary + ": the square was not completed");
  }
  return r;
}

std::string yaml_block(const WheelGeometry& g) {
  std::ostringstream os;
  os.precision(10);
  os << "odometry:\n"
     << "  left_wheel_radius_m: " << g.left_radius_m << "\n"
     << "  right_wheel_radius_m: " << g.right_radius_m << "\n"
     << "  baseline_m: " << g.baseline_m << "\n";
  return os.str();
}

void setup_calibrate(CLI::App& root) {
  auto opts = std::make_shared<CommonOptions>();
  auto cw = std::make_shared<std::vector<std::string>>();
  auto ccw = std::make_shared<std::vector<std::string>>();
  auto side = std::make_shared<double>(NAN);
  auto write = std::make_shared<std::string>();
  CLI::App* sub = root.add_subcommand(
      "calibrate-odometry",
      "UMBmark: wheel-diameter ratio and effective baseline from clockwise and counter-clockwise square runs (Borenstein & Feng 1996)");
  add_common_options(sub, *opts);
  sub->add_option("--cw", *cw, "clockwise runs: run directories (telemetry.csv + summary.json) or telemetry CSV files")->required();
  sub->add_option("--ccw", *ccw, "counter-clockwise runs, likewise")->required();
  sub->add_option("--side", *side, "side of the square (m); default: from the runs' summary.json, else 1");
  sub->add_option("--write", *write, "write the whole configuration, with the corrected odometry section, to this YAML file");
  sub->footer(
      "\nExamples:\n"
      "  balancebot sim --scenario square --side 0.5 --direction cw --out cw > /dev/null    # a clockwise square\n"
      "  balancebot sim --scenario square --side 0.5 --direction ccw --out ccw > /dev/null  # and a counter-clockwise one\n"
      "  balancebot calibrate-odometry --cw cw --ccw ccw                                    # UMBmark from the two\n");
  sub->callback([opts, cw, ccw, side, write] {
    Config cfg = opts->load();
    std::vector<Point2> cw_err, ccw_err;
    double side_m = *side;
    if (std::isfinite(side_m) && !(side_m > 0.0)) throw UsageError("--side must be > 0");
    nlohmann::json runs = nlohmann::json::array();
    for (auto [list, out, name] : {std::tuple{cw.get(), &cw_err, "cw"}, std::tuple{ccw.get(), &ccw_err, "ccw"}}) {
      for (const std::string& a : *list) {
        const RunError r = read_run(a);
        out->push_back(r.error);
        if (!std::isfinite(*side) && std::isfinite(r.side_m)) {
          if (std::isfinite(side_m) && std::abs(side_m - r.side_m) > 1e-9)
            throw UsageError(a + ": square side " + num_text(r.side_m) + " m differs from the other runs' " + num_text(side_m));
          side_m = r.side_m;
        }
        runs.push_back({{"path", r.path}, {"direction", name}, {"error_x_m", r.error.x_m}, {"error_y_m", r.error.y_m}});
      }
    }
    if (!std::isfinite(side_m)) side_m = 1.0;
    const WheelGeometry before = odometry_geometry(cfg.odometry, cfg.robot);
    UmbmarkResult u;
    try {
      u = umbmark(side_m, before.baseline_m, cw_err, ccw_err);
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
    const WheelGeometry after = apply_umbmark(before, u);
    cfg.odometry.left_wheel_radius_m = after.left_radius_m;
    cfg.odometry.right_wheel_radius_m = after.right_radius_m;
    cfg.odometry.baseline_m = after.baseline_m;
    if (!write->empty()) {
      std::ofstream f(*write);
      f << dump_config_yaml(cfg);
      if (!f) throw std::runtime_error("cannot write " + *write);
    }
    if (opts->json) {
      nlohmann::json j;
      j["side_m"] = side_m;
      j["runs"] = runs;
      j["cg_cw"] = {u.cg_cw.x_m, u.cg_cw.y_m};
      j["cg_ccw"] = {u.cg_ccw.x_m, u.cg_ccw.y_m};
      j["alpha_rad"] = u.alpha_rad;
      j["beta_rad"] = u.beta_rad;
      j["alpha_x_rad"] = u.alpha_x_rad;
      j["alpha_y_rad"] = u.alpha_y_rad;
      j["beta_x_rad"] = u.beta_x_rad;
      j["beta_y_rad"] = u.beta_y_rad;
      j["e_d"] = u.e_d;
      j["e_b"] = u.e_b;
      j["e_max_syst_m"] = u.e_max_syst_m;
      j["before"] = {{"left_wheel_radius_m", before.left_radius_m}, {"right_wheel_radius_m", before.right_radius_m}, {"baseline_m", before.baseline_m}};
      j["odometry"] = {{"left_wheel_radius_m", after.left_radius_m}, {"right_wheel_radius_m", after.right_radius_m}, {"baseline_m", after.baseline_m}};
      if (!write->empty()) j["written"] = *write;
      std::cout << j.dump(2) << "\n";
      return;
    }
    std::printf("UMBmark, square side %.4g m, %zu cw and %zu ccw runs\n", side_m, cw_err.size(), ccw_err.size());
    std::printf("  centre of gravity cw  (%+.5f, %+.5f) m, ccw (%+.5f, %+.5f) m; E_max,syst %.5f m\n", u.cg_cw.x_m, u.cg_cw.y_m,
                u.cg_ccw.x_m, u.cg_ccw.y_m, u.e_max_syst_m);
    std::printf("  type A alpha %+.6f rad (x %+.6f, y %+.6f), type B beta %+.6f rad (x %+.6f, y %+.6f)\n", u.alpha_rad, u.alpha_x_rad,
                u.alpha_y_rad, u.beta_rad, u.beta_x_rad, u.beta_y_rad);
    std::printf("  E_d = D_R/D_L = %.6f, E_b = %.6f\n", u.e_d, u.e_b);
    std::printf("Corrected configuration (was: left %.6g m, right %.6g m, baseline %.6g m):\n%s", before.left_radius_m,
                before.right_radius_m, before.baseline_m, yaml_block(after).c_str());
    if (!write->empty()) std::printf("written: %s\n", write->c_str());
  });
}

}  // namespace
BB_REGISTER_COMMAND("calibrate-odometry", setup_calibrate);
}  // namespace bb::app
