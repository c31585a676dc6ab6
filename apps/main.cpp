/// The `balancebot` command-line program: one binary, one subcommand per task.
#include "command.hpp"

#include <algorithm>
#include <iostream>

namespace bb::app {

namespace {
std::vector<std::pair<std::string, CommandSetup>>& registry() {
  static std::vector<std::pair<std::string, CommandSetup>> r;
  return r;
}
}  // namespace

bool register_command(const char* name, CommandSetup setup) {
  registry().emplace_back(name, setup);
  return true;
}

const std::vector<std::pair<std::string, CommandSetup>>& registered_commands() { return registry(); }

void add_common_options(CLI::App* sub, CommonOptions& opts) {
  sub->add_option("--config", opts.config_path, "Robot configuration YAML file (default: the built-in seed robot)");
  sub->add_option("--set", opts.sets, "Override a configuration key, e.g. --set control.dt_s=0.005 (repeatable)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  sub->add_flag("--json", opts.json, "Machine-readable JSON on stdout instead of text");
}

}  // namespace bb::app

int main(int argc, char** argv) {
  CLI::App app{"balancebot: design, simulate, run and analyse two-wheeled self-balancing robots"};
  app.set_version_flag("--version", std::string("balancebot ") + BB_VERSION);
  app.require_subcommand(1);
  auto commands = bb::app::registered_commands();
  std::sort(commands.begin(), commands.end());
  for (const auto& [name, setup] : commands) setup(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const bb::ConfigError& e) {
    std::cerr << "balancebot: " << e.what() << '\n';
    return 2;
  } catch (const bb::app::UsageError& e) {
    std::cerr << "balancebot: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "balancebot: error: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
