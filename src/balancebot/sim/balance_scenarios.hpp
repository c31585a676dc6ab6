#pragma once
/// @file balance_scenarios.hpp
/// Scenarios of `balancebot sim` that run the control step (issue 4):
/// balance, step-theta, step-position, step-velocity, step-heading, push,
/// tilt-recovery and rc. Registered in the table of sim/scenarios.cpp.
///
/// Every run starts the way a robot is started by hand: held upright and still
/// (the simulator's state is pinned) while the estimator calibrates the gyro
/// bias (estimation.bias_time_s), then an arm command, then released; the
/// soft start and a settling pause follow before the scenario's event at
/// `event time` = hold + 2 s (reported as `event_time_s` in summary.json).
/// Step metrics use analysis/step_metrics.hpp on the ground truth.

#include "balancebot/control/control_step.hpp"
#include "balancebot/sim/scenario.hpp"

#include <functional>
#include <vector>

namespace bb {

ScenarioOutcome run_balance(ScenarioContext& ctx);
ScenarioOutcome run_step_theta(ScenarioContext& ctx);
ScenarioOutcome run_step_position(ScenarioContext& ctx);
ScenarioOutcome run_step_velocity(ScenarioContext& ctx);
ScenarioOutcome run_step_heading(ScenarioContext& ctx);
ScenarioOutcome run_push(ScenarioContext& ctx);
ScenarioOutcome run_tilt_recovery(ScenarioContext& ctx);
ScenarioOutcome run_rc(ScenarioContext& ctx);

/// The control step as a ControlLoop: owns ControlConstants/ControlState and
/// asks `reference(t)` for the reference each tick. Records the ground truth
/// and estimates it sees (for the scenario's metrics).
class BalanceLoop final : public ControlLoop {
 public:
  using ReferenceFn = std::function<ControlReference(double t_s)>;
  /// @throws as make_control_constants.
  BalanceLoop(const Config& config, ReferenceFn reference);
  ActuatorCommand step(const SensorSample& sample, TelemetryRow& row) override;

  /// Arms at the next tick regardless of the pick-up sequence (tilt-recovery:
  /// the robot is already balancing when released).
  void force_arm_next_tick() { force_arm_ = true; }

  struct Record {
    double t, x, y, psi, theta, phi, v, theta_est, mode, armed, reason, u_left, u_right;
  };
  [[nodiscard]] const std::vector<Record>& records() const { return rec_; }
  [[nodiscard]] const ControlState& state() const { return state_; }
  [[nodiscard]] const ControlConstants& constants() const { return consts_; }

 private:
  ControlConstants consts_;
  ControlState state_;
  ReferenceFn reference_;
  bool force_arm_ = false;
  std::vector<Record> rec_;
};

}  // namespace bb
