/// `balancebot config`: check a configuration, print it as YAML, or print the
/// reference of every key.
#include "command.hpp"

#include <iostream>
#include <memory>

namespace bb::app {
namespace {

struct ConfigOptions {
  CommonOptions common;
  bool reference = false;
};

void setup_config(CLI::App& root) {
  auto opts = std::make_shared<ConfigOptions>();
  CLI::App* sub = root.add_subcommand("config", "Check a robot configuration and print it as YAML (with --set applied)");
  add_common_options(sub, opts->common);
  sub->add_flag("--reference", opts->reference, "Print the Markdown reference of every configuration key instead");
  sub->callback([opts] {
    if (opts->reference) {
      std::cout << config_reference_markdown();
      return;
    }
    const Config cfg = opts->common.load();
    std::cout << dump_config_yaml(cfg);
  });
}

}  // namespace
BB_REGISTER_COMMAND("config", setup_config);
}  // namespace bb::app
