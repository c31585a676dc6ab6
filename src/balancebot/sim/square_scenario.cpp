#include "balancebot/sim/square_scenario.hpp"

#include "balancebot/analysis/path_metrics.hpp"
#include "balancebot/control/control_step.hpp"
#include "balancebot/planning/rtr.hpp"

#include <cmath>
#include <numbers>

namespace bb {
namespace {

constexpr double kArmSettleS = 1.0;   // balancing in place after arming, before the path starts
constexpr double kFinalHoldS = 0.5;   // holding at the end before the run stops

enum class Phase { arming, settling, following, final_hold, finished };

class SquareLoop final : public ControlLoop {
 public:
  SquareLoop(const Config& cfg, std::vector<Waypoint> waypoints)
      : c_(make_control_constants(cfg)), s_(make_control_state(c_)), planner_(cfg.planning, std::move(waypoints)) {
    for (auto& v : odo_samples_) v.reserve(20000);
    truth_samples_.reserve(20000);
  }

  ActuatorCommand step(const SensorSample& in, TelemetryRow& row) override {
    ControlReference ref;
    const double t = in.t_s;
    const bool armed = s_.safety.mode == SafetyMode::armed;
    switch (phase_) {
      case Phase::arming:
        ref.arm = (s_.ticks % 2) == 0;  // edges until the safety layer accepts
        if (armed) {
          phase_ = Phase::settling;
          phase_t0_ = t;
        }
        break;
      case Phase::settling:
        if (t - phase_t0_ >= kArmSettleS) {
          phase_ = Phase::following;
          planner_.start(s_.odo.pose(), s_.odo.distance_m(), t);
          follow_t0_ = t;
        }
        break;
      default: break;
    }
    if (phase_ == Phase::following || phase_ == Phase::final_hold) {
      const MotionReference mr = planner_.update(s_.odo.pose(), s_.odo.distance_m(), t);
      ref.linear = LinearRef::path;
      ref.position_m = mr.distance_m;
      ref.velocity_mps = mr.velocity_mps;
      ref.turn = TurnRef::path;
      ref.heading_rad = mr.heading_rad;
      ref.turn_rate_radps = mr.yaw_rate_radps;
      row.ref_x = mr.path_x_m;
      row.ref_y = mr.path_y_m;
      if (phase_ == Phase::following && mr.done) {
        phase_ = Phase::final_hold;
        phase_t0_ = t;
        follow_time_s_ = t - follow_t0_;
        completed_ = true;
      } else if (phase_ == Phase::final_hold && t - phase_t0_ >= kFinalHoldS) {
        phase_ = Phase::finished;
      }
    }
    const ActuatorCommand cmd = control_step(c_, s_, in, ref, &row);
    if (phase_ == Phase::following || phase_ == Phase::final_hold || phase_ == Phase::finished) {
      truth_samples_.push_back({row.true_x, row.true_y});
      odo_samples_[0].push_back({s_.odo.arc().x_m, s_.odo.arc().y_m});
      odo_samples_[1].push_back({s_.odo.icr().x_m, s_.odo.icr().y_m});
      odo_samples_[2].push_back({s_.odo.gyro().x_m, s_.odo.gyro().y_m});
    }
    return cmd;
  }

  bool done(const SensorSample&, const GroundTruth&) override { return phase_ == Phase::finished; }

  [[nodiscard]] const ControlState& state() const { return s_; }
  [[nodiscard]] const std::vector<Point2>& truth_samples() const { return truth_samples_; }
  [[nodiscard]] const std::vector<Point2>& odo_samples(int i) const { return odo_samples_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] bool completed() const { return completed_; }
  [[nodiscard]] double follow_time_s() const { return follow_time_s_; }

 private:
  ControlConstants c_;
  ControlState s_;
  RtrPlanner planner_;
  Phase phase_ = Phase::arming;
  double phase_t0_ = 0.0, follow_t0_ = 0.0, follow_time_s_ = std::nan("");
  bool completed_ = false;
  std::vector<Point2> truth_samples_;
  std::array<std::vector<Point2>, 3> odo_samples_;
};

nlohmann::json path_json(const PathErrorMetrics& m) {
  return {{"eq46_error_m", m.process_error_m}, {"eq47_dx_m", m.process_dx_m},   {"eq47_dy_m", m.process_dy_m},
          {"rms_cross_track_m", m.rms_cross_track_m}, {"max_cross_track_m", m.max_cross_track_m}, {"samples", m.samples}};
}

nlohmann::json pose_error_json(const PoseError& e) {
  return {{"x_m", e.dx_m}, {"y_m", e.dy_m}, {"distance_m", e.distance_m}, {"heading_rad", e.dpsi_rad}};
}

const char* model_name(OdometryModel m) {
  switch (m) {
    case OdometryModel::icr: return "icr";
    case OdometryModel::gyro: return "gyro";
    case OdometryModel::arc: break;
  }
  return "arc";
}

}  // namespace

ScenarioOutcome run_square(ScenarioContext& ctx) {
  const ScenarioOptions& o = ctx.options;
  if (!(o.side_m > 0.0) || !std::isfinite(o.side_m)) throw ScenarioOptionError("--side must be > 0 (m)");
  if (o.laps < 1) throw ScenarioOptionError("--laps must be >= 1");
  if (o.direction != "ccw" && o.direction != "cw") throw ScenarioOptionError("--direction must be ccw or cw, got '" + o.direction + "'");
  const bool ccw = o.direction == "ccw";

  Simulator sim = make_simulator(ctx);
  sim.reset(PlantState{});
  SquareLoop loop(ctx.config, square_waypoints(o.side_m, o.laps, ccw));
  RunSpec spec = make_run_spec(ctx);
  ScenarioOutcome out;
  out.run = run_loop(sim, loop, ctx, spec);

  const std::vector<Point2> reference = [&] {
    std::vector<Point2> r;
    for (const Waypoint& w : square_corners(o.side_m, ccw)) r.push_back({w.x_m, w.y_m});
    return r;
  }();
  const Pose2 goal{0.0, 0.0, 0.0};
  const GroundTruth& g = out.run.final_truth;
  const Pose2 truth{g.x_m, g.y_m, g.psi_rad};
  auto& m = out.metrics;
  m["square"] = {{"side_m", o.side_m},
                 {"laps", o.laps},
                 {"direction", o.direction},
                 {"completed", loop.completed()},
                 {"follow_time_s", loop.follow_time_s()}};
  m["odometry_model"] = model_name(ctx.config.odometry.model);
  if (!loop.truth_samples().empty()) {
    m["path"] = path_json(path_error(reference, loop.truth_samples()));
  }
  m["end_error"] = pose_error_json(end_error(goal, truth));
  const OdometryTracker& odo = loop.state().odo;
  const OdometryModel models[3] = {OdometryModel::arc, OdometryModel::icr, OdometryModel::gyro};
  nlohmann::json per_model = nlohmann::json::object();
  for (int i = 0; i < 3; ++i) {
    const Pose2& p = odo.pose(models[i]);
    nlohmann::json j;
    if (!loop.odo_samples(i).empty()) j["path"] = path_json(path_error(reference, loop.odo_samples(i)));
    j["end_error"] = pose_error_json(end_error(goal, p));
    j["drift"] = pose_error_json(odometry_drift(p, truth));
    j["final_pose"] = {{"x_m", p.x_m}, {"y_m", p.y_m}, {"psi_rad", p.psi_rad}};
    per_model[model_name(models[i])] = j;
  }
  m["odometry"] = per_model;
  return out;
}

}  // namespace bb
