#include "scenario_cli.hpp"

#include <utility>

namespace bb::app {

void add_scenario_options(CLI::App* sub, ScenarioCliOptions& o) {
  add_common_options(sub, o.common);
  auto& s = o.scenario;
  sub->add_option("--scenario", s.scenario, "Scenario to run (sim --list shows them)")->capture_default_str();
  sub->add_option("--controller", o.controller, "Balance controller: pid or lqr (default: control.controller)");
  add_seed_option(sub, s.seed, "Seed of every random draw (same seed, same telemetry.csv)");
  sub->add_option("--duration", o.duration, "Simulated seconds (default: until the scenario's task is done)");
  sub->add_option("--initial-tilt", s.initial_tilt_rad, "Initial body angle [rad]")->capture_default_str();
  sub->add_option("--initial-rate", s.initial_rate_radps, "fall, tilt-recovery: body rate at the release [rad/s]")->capture_default_str();
  sub->add_option("--step", o.step, "Step size of the scenario's reference (scenario-defined unit)");
  sub->add_option("--impulse", o.impulse, "Push on the body [N s] (scenario-defined time)");
  sub->add_option("--rc-script", s.rc_script, "RC script: lines 't ch0..ch5 [valid]', held until the next line");
  sub->add_option("--side", s.side_m, "square: side length [m]")->capture_default_str();
  sub->add_option("--laps", s.laps, "square: number of laps")->capture_default_str();
  sub->add_option("--direction", s.direction, "square: ccw or cw")->capture_default_str();
  sub->add_option("--waypoints", s.waypoints_path, "waypoints: the path, CSV lines x_m,y_m[,heading_rad] or a YAML list (examples/*.csv)")
      ->type_name("FILE");
  sub->add_option("--plant", s.plant_path, "Configuration of the simulated robot (model mismatch; default: --config with --set)");
  sub->add_option("--plant-set", s.plant_sets, "Override a key of the simulated robot only, e.g. --plant-set robot.body_mass_kg=1.2 (repeatable)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  sub->add_option("--fault", s.faults, "Schedule a fault KIND@T[:DURATION[:VALUE]] (repeatable; sim --list shows the kinds)")
      ->type_name("KIND@T")
      ->allow_extra_args(false);
  sub->add_option("--duty", s.duty, "open-loop: duty on both wheels, forward + (in [-1, 1])")->capture_default_str();
  sub->add_option("--turn-duty", s.turn_duty, "open-loop: added to the right wheel, taken from the left")->capture_default_str();
  sub->add_flag("--force", s.force, "Run even if the telemetry would pass the size limit (2 GB of CSV, about 6 simulated hours)");
  sub->add_option("--after-fall", s.after_fall_s, "Keep running this many seconds after the body touches the ground (it lies, the wheels spin free)")
      ->capture_default_str();
}

ScenarioOptions scenario_options_from_cli(const CLI::App* sub, const ScenarioCliOptions& o) {
  ScenarioOptions opts = o.scenario;
  opts.config_path = o.common.config_path;
  opts.sets = o.common.sets;
  opts.controller = parse_controller_option(o.controller);
  if (sub->count("--duration") > 0) opts.duration_s = o.duration;
  if (sub->count("--step") > 0) opts.step = o.step;
  if (sub->count("--impulse") > 0) opts.impulse_ns = o.impulse;
  for (const std::string_view field : kScenarioSpecificOptions)
    if (sub->count(cli_flag(field)) > 0) opts.given_options.emplace_back(field);
  return opts;
}

}  // namespace bb::app
