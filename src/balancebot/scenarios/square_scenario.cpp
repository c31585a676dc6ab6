#include "balancebot/scenarios/square_scenario.hpp"

#include "balancebot/missions/input_files.hpp"
#include "balancebot/missions/summaries.hpp"
#include "balancebot/planning/rtr.hpp"

#include <cmath>

namespace bb {


std::vector<Waypoint> load_waypoints_option(const std::string& path) {
  if (path.empty()) throw ScenarioOptionError("--waypoints FILE is required (CSV lines x_m,y_m[,heading_rad] or a YAML list)");
  try {
    return load_waypoints(path);
  } catch (const InputFileError& e) {
    throw ScenarioOptionError(std::string("--waypoints ") + e.what());
  }
}

ScenarioOutcome run_waypoints(ScenarioContext& ctx) {
  const ScenarioOptions& o = ctx.options;
  const std::vector<Waypoint> waypoints = load_waypoints_option(o.waypoints_path);
  Simulator sim = make_simulator(ctx);
  sim.reset(PlantState{});
  SimBackend backend(sim, ctx.dt_s(), rc_script_hook(ctx.rc_script), ctx.options.realtime);
  WaypointMission mission(ctx.config.planning, waypoints);
  TelemetryRows rows;
  rows.reserve(20000);
  RuntimeOptions ro = make_runtime_options(ctx, &rows);
  ro.startup.pulse_until_armed = true;
  ScenarioOutcome out = run_on_sim(ctx, backend, mission, ro);

  out.metrics = waypoints_metrics(rows, mission, waypoints, o.waypoints_path, ctx.config, out.run);
  return out;
}

ScenarioOutcome run_square(ScenarioContext& ctx) {
  const ScenarioOptions& o = ctx.options;
  if (!(o.side_m > 0.0) || !std::isfinite(o.side_m)) throw ScenarioOptionError("--side must be > 0 (m)");
  if (o.laps < 1) throw ScenarioOptionError("--laps must be >= 1");
  if (o.direction != "ccw" && o.direction != "cw") throw ScenarioOptionError("--direction must be ccw or cw, got '" + o.direction + "'");
  const bool ccw = o.direction == "ccw";
  Simulator sim = make_simulator(ctx);
  sim.reset(PlantState{});
  SimBackend backend(sim, ctx.dt_s(), rc_script_hook(ctx.rc_script), ctx.options.realtime);
  WaypointMission mission(ctx.config.planning, square_waypoints(o.side_m, o.laps, ccw));
  TelemetryRows rows;
  rows.reserve(20000);
  RuntimeOptions ro = make_runtime_options(ctx, &rows);
  ro.startup.pulse_until_armed = true;
  ScenarioOutcome out = run_on_sim(ctx, backend, mission, ro);

  out.metrics = square_metrics(rows, mission, o.side_m, o.laps, o.direction, ctx.config, out.run);
  return out;
}

}  // namespace bb
