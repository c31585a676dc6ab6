/// `balancebot config`: check a configuration, print it as YAML, or print the
/// reference of every key.
#include "command.hpp"

#include "balancebot/io/telemetry.hpp"

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <iostream>
#include <memory>

namespace bb::app {
namespace {

/// The dumped configuration (maps of numbers, booleans, names and number lists) as JSON.
nlohmann::json yaml_to_json(const YAML::Node& n) {
  if (n.IsMap()) {
    nlohmann::json o = nlohmann::json::object();
    for (auto it = n.begin(); it != n.end(); ++it) o[it->first.Scalar()] = yaml_to_json(it->second);
    return o;
  }
  if (n.IsSequence()) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& item : n) a.push_back(yaml_to_json(item));
    return a;
  }
  bool b = false;
  double d = 0.0;
  if (n.Scalar() == "true" || n.Scalar() == "false") return YAML::convert<bool>::decode(n, b) && b;
  if (YAML::convert<double>::decode(n, d)) return d;
  return n.Scalar();
}

struct ConfigOptions {
  CommonOptions common;
  bool reference = false;
  bool telemetry = false;
};

/// The Markdown table of every telemetry column, from the one column list.
std::string telemetry_reference_markdown() {
  std::string out = "| # | column | unit | meaning |\n|---|---|---|---|\n";
  int i = 0;
  for (const TelemetryColumn& c : kTelemetryColumns) {
    out += "| " + std::to_string(++i) + " | `" + std::string(c.name) + "` | " + (c.unit.empty() ? std::string("—") : std::string(c.unit)) +
           " | " + std::string(c.doc) + " |\n";
  }
  return out;
}

void setup_config(CLI::App& root) {
  auto opts = std::make_shared<ConfigOptions>();
  CLI::App* sub = root.add_subcommand("config", "Check a robot configuration and print it as YAML, or JSON with --json (with --set applied)");
  add_common_options(sub, opts->common);
  sub->add_flag("--reference", opts->reference, "Print the Markdown reference of every configuration key instead");
  sub->add_flag("--telemetry", opts->telemetry, "Print the Markdown table of every telemetry column instead");
  sub->footer(
      "\nExamples:\n"
      "  balancebot config > myrobot.yaml                                             # the seed robot, every key documented\n"
      "  balancebot config --config myrobot.yaml --set robot.body_mass_kg=1.2 --json  # checked, with an override\n");
  sub->callback([opts] {
    if (opts->reference) {
      std::cout << config_reference_markdown();
      return;
    }
    if (opts->telemetry) {
      std::cout << telemetry_reference_markdown();
      return;
    }
    const Config cfg = opts->common.load();
    const std::string yaml = dump_config_yaml(cfg);
    if (opts->common.json) {
      std::cout << nlohmann::json{{"valid", true}, {"config", yaml_to_json(YAML::Load(yaml))}}.dump(2) << "\n";
    } else {
      std::cout << yaml;
    }
  });
}

}  // namespace
BB_REGISTER_COMMAND("config", setup_config);
}  // namespace bb::app
