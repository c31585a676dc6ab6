#include "balancebot/scenarios/square_scenario.hpp"

#include "balancebot/missions/input_files.hpp"
#include "balancebot/missions/summaries.hpp"
#include "balancebot/planning/rtr.hpp"

#include <cmath>

namespace bb {


ScenarioOutcome run_waypoints(ScenarioContext& ctx) {
  const ScenarioOptions& o = ctx.options;
  const std::vector<Waypoint>& waypoints = ctx.waypoints;
  Simulator sim = make_simulator(ctx);
  sim.reset(PlantState{});
  SimBackend backend(sim, ctx.dt_s(), rc_script_hook(ctx.rc_script), ctx.options.realtime);
  WaypointMission mission(ctx.config.planning, waypoints);
  PathTracker path = PathTracker::waypoints(mission, waypoints);
  RuntimeOptions ro = make_runtime_options(ctx, [&path](const TelemetryRow& r) { path.add(r); });
  ro.startup.pulse_until_armed = true;
  ScenarioOutcome out = run_on_sim(ctx, backend, mission, ro);

  out.metrics = waypoints_metrics(path, mission, waypoints, o.waypoints_path, ctx.config, out.run);
  return out;
}

ScenarioOutcome run_square(ScenarioContext& ctx) {
  const ScenarioOptions& o = ctx.options;
  const bool ccw = o.direction == "ccw";
  Simulator sim = make_simulator(ctx);
  sim.reset(PlantState{});
  SimBackend backend(sim, ctx.dt_s(), rc_script_hook(ctx.rc_script), ctx.options.realtime);
  WaypointMission mission(ctx.config.planning, square_waypoints(o.side_m, o.laps, ccw));
  PathTracker path = PathTracker::square(mission, o.side_m, o.direction);
  RuntimeOptions ro = make_runtime_options(ctx, [&path](const TelemetryRow& r) { path.add(r); });
  ro.startup.pulse_until_armed = true;
  ScenarioOutcome out = run_on_sim(ctx, backend, mission, ro);

  out.metrics = square_metrics(path, mission, o.side_m, o.laps, o.direction, ctx.config, out.run);
  return out;
}

}  // namespace bb
