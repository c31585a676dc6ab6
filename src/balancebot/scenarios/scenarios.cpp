/// The scenario table of `balancebot sim` and the simulator's own scenarios.
/// To add a scenario, append one line to the table in scenarios() (see
/// scenarios/scenario.hpp, "Adding a scenario").
#include "balancebot/missions/missions.hpp"
#include "balancebot/scenarios/balance_scenarios.hpp"
#include "balancebot/scenarios/bench.hpp"
#include "balancebot/scenarios/scenario.hpp"
#include "balancebot/scenarios/square_scenario.hpp"

#include <algorithm>
#include <cmath>

namespace bb {

namespace {

/// --impulse NS in the simulator's own scenarios: a push at t = 0.
void schedule_impulse_at_start(const ScenarioContext& ctx, Simulator& sim) {
  if (ctx.options.impulse_ns) sim.schedule(FaultEvent{FaultKind::push, 0.0, 0.0, *ctx.options.impulse_ns});
}

/// `fall`: motors disabled (free spin), released at rest from --initial-tilt
/// (with --impulse: pushed at t = 0) until the body touches the ground.
ScenarioOutcome run_fall(ScenarioContext& ctx) {
  Simulator sim = make_simulator(ctx);
  PlantState init;
  init.theta_rad = ctx.options.initial_tilt_rad;
  init.phi_left_rad = init.phi_right_rad = init.theta_rad;  // wheels at rest relative to the body
  init.theta_dot_radps = init.phi_left_dot_radps = init.phi_right_dot_radps = ctx.options.initial_rate_radps;
  sim.reset(init);
  schedule_impulse_at_start(ctx, sim);
  SimBackend backend(sim, ctx.dt_s(), rc_script_hook(ctx.rc_script), ctx.options.realtime);
  OpenLoopMission mission(ActuatorCommand{0.0, 0.0, false});
  ScenarioOutcome out = run_on_sim(ctx, backend, mission, make_runtime_options(ctx, {}));
  out.metrics["initial_tilt_rad"] = ctx.options.initial_tilt_rad;
  out.metrics["ground_contact_angle_rad"] = ctx.plant.sim.ground_contact_angle_rad;
  out.metrics["wheel_travel_m"] = out.run.final_truth.value_or(GroundTruth{}).x_m;
  return out;
}

/// `open-loop`: fixed duty --duty (forward +) with --turn-duty added to the
/// right and taken from the left wheel, from upright at rest (with --impulse:
/// pushed at t = 0), until the run
/// ends or the body touches the ground. Polarity from the controller's
/// configuration maps forward duty to the duty as wired.
ScenarioOutcome run_open_loop(ScenarioContext& ctx) {
  Simulator sim = make_simulator(ctx);
  sim.reset(PlantState{});
  schedule_impulse_at_start(ctx, sim);
  const double left = ctx.options.duty - ctx.options.turn_duty;
  const double right = ctx.options.duty + ctx.options.turn_duty;
  ActuatorCommand cmd;
  cmd.duty_left = std::clamp(left, -1.0, 1.0) * ctx.config.motors.left.motor_polarity;
  cmd.duty_right = std::clamp(right, -1.0, 1.0) * ctx.config.motors.right.motor_polarity;
  cmd.motors_enabled = true;
  SimBackend backend(sim, ctx.dt_s(), rc_script_hook(ctx.rc_script), ctx.options.realtime);
  OpenLoopMission mission(cmd);
  ScenarioOutcome out = run_on_sim(ctx, backend, mission, make_runtime_options(ctx, {}));
  const GroundTruth g = sim.truth();
  out.metrics["duty"] = ctx.options.duty;
  out.metrics["turn_duty"] = ctx.options.turn_duty;
  out.metrics["final_speed_mps"] = g.v_mps;
  out.metrics["final_yaw_rate_radps"] = g.psi_dot_radps;
  out.metrics["distance_m"] = std::hypot(g.x_m, g.y_m);
  return out;
}

}  // namespace

const std::vector<ScenarioInfo>& scenarios() {
  // name, description, uses_controller, default_duration_s, run, scenario-specific options it reads,
  // the largest step and its unit
  static const std::vector<ScenarioInfo> table = {
      {"fall", "Motors disabled, released from {initial_tilt_rad} (default 0.1 rad; at rest, or turning at {initial_rate_radps} RAD/S) until the body touches the ground.",
       false, 60.0, run_fall, "initial_tilt_rad initial_rate_radps impulse_ns", 0.0, ""},
      {"open-loop", "Fixed duty {duty} D on both wheels (plus {turn_duty} T: right +T, left -T), no controller, from upright; 5 s or until it falls.",
       false, 5.0, run_open_loop, "duty turn_duty impulse_ns", 0.0, ""},
      {"motor-test", "Bench run of each motor, wheel off the ground (bench.motor): duty levels held and stepped; writes DIR/motor_left.csv and DIR/motor_right.csv for motor-id.",
       false, 600.0, run_motor_test, "", 0.0, ""},
      {"bifilar", "Body hung from two strings (bench.bifilar), released from a twist; writes the gyro trace DIR/bifilar.csv for inertia (default 60 s).",
       false, 60.0, run_bifilar, "", 0.0, ""},
      {"balance", "Held upright to calibrate, armed, released; holds its position (60 s).", true, mission_default_duration_s("balance"), run_balance, "", 0.0, ""},
      {"step-theta", "Body-angle reference step {step} RAD (default 0.1) with the position loop off; the robot runs off, so keep it short.", true, 4.0, run_step_theta, "step", 1.0, "rad"},
      {"step-position", "Wheel-position step {step} M (default 0.3) at the event time; stepinfo of true x.", true, 12.0, run_step_position, "step", 10.0, "m"},
      {"step-velocity", "Forward-velocity step {step} M/S (default 0.3); stepinfo of the true speed (over 0.1 s).", true, 12.0, run_step_velocity, "step", 2.0, "m/s"},
      {"step-heading", "Heading step {step} RAD (default 1); stepinfo of the true heading.", true, 12.0, run_step_heading, "step", 12.566370614359172, "rad"},
      {"push", "Balancing, then a horizontal push {impulse_ns} N*S (default 0.2) at the centre of mass; recovery result.", true, 10.0, run_push, "impulse_ns", 0.0, ""},
      {"tilt-recovery", "Calibrated upright, tilted by hand to {initial_tilt_rad} RAD, released armed (turning at {initial_rate_radps} RAD/S, pushed by {impulse_ns} N*S); recovery result.", true, 6.0, run_tilt_recovery, "initial_tilt_rad initial_rate_radps impulse_ns", 0.0, ""},
      {"rc", "Driven by an RC script {rc_script} FILE (lines t,throttle,turn[,arm]); link loss -> hold, then disarm.", true, mission_default_duration_s("rc"), run_rc, "", 0.0, ""},
      {"square", "Rotate-translate-rotate around a square on odometry ({side_m} M, default 1; {laps} N, default 1; {direction} ccw|cw), from the origin facing +x, until done.",
       true, mission_default_duration_s("square"), run_square, "side_m laps direction", 0.0, ""},
      {"waypoints", "Rotate-translate-rotate through the waypoints of {waypoints_path} FILE (CSV x_m,y_m[,heading_rad] or YAML), from the origin facing +x, until done.",
       true, mission_default_duration_s("waypoints"), run_waypoints, "waypoints_path", 0.0, ""},
      // Other issues: append one line here, e.g.
      // {"balance", "...", true, 10.0, run_balance, "field_it_reads", 0.0, ""},
  };
  return table;
}

}  // namespace bb
