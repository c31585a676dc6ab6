#pragma once
/// @file scenario_cli.hpp
/// The scenario options of `balancebot sim` (docs/commands.md), shared with
/// `balancebot sweep`, which runs many `sim` runs: one definition of the
/// options and of how they become ScenarioOptions.
#include "command.hpp"

#include "balancebot/scenarios/scenario.hpp"

#include <CLI/CLI.hpp>

#include <string>
#include <string_view>

namespace bb::app {

/// What the command line gives for a scenario run, before it is checked.
struct ScenarioCliOptions {
  CommonOptions common;
  ScenarioOptions scenario;
  std::string controller;
  double duration = -1.0;
  double step = 0.0;
  double impulse = 0.0;
};

/// Adds every option of a simulated run to `sub`: --config, --set, --json,
/// --scenario, --controller, --seed, --duration, --initial-tilt, --initial-rate,
/// --step, --impulse, --rc-script, --side, --laps, --direction, --waypoints, --plant,
/// --plant-set, --fault, --duty, --turn-duty, --after-fall. (`sim` adds --out,
/// --mcap, --realtime, --live and --list itself.)
void add_scenario_options(CLI::App* sub, ScenarioCliOptions& o);

/// The ScenarioOptions of the parsed command line (the options given, the
/// defaults otherwise; given_options lists the scenario-specific ones given).
/// @throws UsageError for a bad --controller.
ScenarioOptions scenario_options_from_cli(const CLI::App* sub, const ScenarioCliOptions& o);

/// A scenario library message (a field template) in the command line's words.
inline std::string scenario_cli_text(std::string_view text) { return render_field_text(text, cli_flag); }

}  // namespace bb::app
