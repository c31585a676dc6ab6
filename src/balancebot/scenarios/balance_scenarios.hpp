#pragma once
/// @file balance_scenarios.hpp
/// Scenarios of `balancebot sim` that run the control step (issue 4):
/// balance, step-theta, step-position, step-velocity, step-heading, push,
/// tilt-recovery and rc. Registered in the table of scenarios/scenarios.cpp.
///
/// Every run starts the way a robot is started by hand: held upright and still
/// (the simulator's state is pinned) while the estimator calibrates the gyro
/// bias (estimation.bias_time_s), then an arm command, then released; the
/// soft start and a settling pause follow before the scenario's event at
/// `event time` = hold + 2 s (reported as `event_time_s` in summary.json).
/// Step metrics use analysis/stepinfo.hpp on the ground truth.

#include "balancebot/control/control_step.hpp"
#include "balancebot/missions/startup.hpp"
#include "balancebot/scenarios/scenario.hpp"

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

}  // namespace bb
