#pragma once
/// @file config.hpp
/// The robot configuration: one YAML file (docs/architecture.md). Loading validates every
/// key before anything runs and refuses bad input with file, line, key and
/// reason (ConfigError). The seed robot is the built-in default.
///
/// Adding a section: give it a struct with `template <class V> void visit(V&)`
/// (see core/param_visitor.hpp), add a member to ControllerConfig (read by the
/// controller) or to Config (the simulated world only) and one line to Config::visit.

#include "balancebot/control/controller_config.hpp"
#include "balancebot/params/issues.hpp"
#include "balancebot/runtime/runtime_params.hpp"
#include "balancebot/sim/bench_params.hpp"
#include "balancebot/sim/plant.hpp"
#include "balancebot/sim/sim_params.hpp"

#include <stdexcept>
#include <string>
#include <vector>

namespace bb {

/// Every section: the controller's (ControllerConfig, which is what the
/// control layers are given) and the simulated world's.
struct Config : ControllerConfig {
  RuntimeParams runtime;
  SimParams sim;
  BenchParams bench;

  template <class V>
  void visit(V& v) {
    v.section("robot", robot, "Rigid-body and geometry parameters (report Table IV).");
    v.section("motors", motors, "Motor parameters per side, at the wheel shaft (report Table III).");
    v.section("control", control, "Control period, controllers and limits.");
    v.section("estimation", estimation, "State estimation of the control step: attitude filter, rate low-passes, heading, gyro bias.",
              Presence::optional);
    v.section("safety", safety, "Safety state machine: arming, soft start, fault detection and timeouts.", Presence::optional);
    v.section("drive", drive, "Driving references: RC sticks and speed limits.", Presence::optional);
    v.section("odometry", odometry, "Odometry model in use and calibrated wheel geometry (report §II.C).",
              Presence::optional);
    v.section("planning", planning, "Limits and tolerances of rotate-translate-rotate waypoint following.",
              Presence::optional);
    v.section("runtime", runtime, "The tick loop: deadline accounting.", Presence::optional);
    v.section("sim", sim, "The simulated world: integration, ground contact, battery, drive train, IMU (read from the plant configuration).", Presence::optional);
    v.section("bench", bench, "Simulated identification experiments: motor bench run and bifilar pendulum (scenarios motor-test, bifilar).", Presence::optional);
  }
};

/// The simulated robot's sections of `config` (the simulator's input).
[[nodiscard]] inline PlantConfig plant_config(const Config& config) { return {config.robot, config.motors, config.sim}; }

/// Loads `path` (empty: the built-in seed robot), applies `overrides` of the form
/// "key.path=value" (the value is read as YAML, so lists work: "control.lqr.q=[1,2,3,4]"),
/// then checks every key and cross-key rule.
/// @throws ConfigError listing every problem found.
Config load_config(const std::string& path, const std::vector<std::string>& overrides = {});

/// The simulated robot's configuration: `plant_path` (empty: `config_path`
/// with the controller's `sets`) with `plant_sets` applied over it. Messages
/// name an override of `plant_sets` "--plant-set KEY=VALUE" and the file
/// `plant_path` "--plant FILE" (sim, sweep, run --board pil).
/// @throws ConfigError as load_config.
Config load_plant_config(const std::string& config_path, const std::vector<std::string>& sets, const std::string& plant_path,
                         const std::vector<std::string>& plant_sets);

/// Same, from YAML text; `source_name` names it in messages.
Config load_config_text(const std::string& yaml_text, const std::string& source_name,
                        const std::vector<std::string>& overrides = {});

namespace detail {
/// load_config_text() without its fast path for overrides (they are applied
/// to the text's tree and every key is read again) and without warnings:
/// the reference the fast path is tested against.
Config load_config_text_whole(const std::string& yaml_text, const std::string& source_name,
                              const std::vector<std::string>& overrides);
}  // namespace detail

/// The configuration as YAML, each key commented with unit and meaning.
std::string dump_config_yaml(const Config& config);

/// Markdown reference of every key: path, unit, valid range, default, meaning.
std::string config_reference_markdown();

}  // namespace bb
