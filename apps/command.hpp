#pragma once
/// @file command.hpp
/// Subcommands of the `balancebot` program register themselves here: each
/// apps/cmd_*.cpp defines a setup function and registers it with
/// BB_REGISTER_COMMAND. Options every subcommand takes (docs/commands.md): --config,
/// --set, --json, --quiet.

#include "balancebot/config/config.hpp"

#include <CLI/CLI.hpp>

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bb::app {

/// Options shared by every subcommand.
struct CommonOptions {
  std::string config_path;        ///< --config FILE; empty = built-in seed robot
  std::vector<std::string> sets;  ///< --set key.path=value, repeatable
  bool json = false;              ///< --json
  bool quiet = false;             ///< --quiet: no progress line on stderr

  /// Loads the configuration named by --config with the --set overrides.
  /// @throws ConfigError
  [[nodiscard]] Config load() const { return load_config(config_path, sets); }
};

/// The value of --controller: empty (not given) -> nullopt, "pid" or "lqr".
/// @throws UsageError for anything else.
std::optional<ControllerKind> parse_controller_option(const std::string& value);

/// Adds --config, --set, --json and --quiet to `sub`.
void add_common_options(CLI::App* sub, CommonOptions& opts);

using CommandSetup = void (*)(CLI::App& root);
bool register_command(const char* name, CommandSetup setup);
const std::vector<std::pair<std::string, CommandSetup>>& registered_commands();

/// The program's command line, shell-quoted ("balancebot sim --scenario push ..."), for the MCAP's metadata.
const std::string& command_line();
void set_command_line(int argc, char** argv);

/// Adds `--seed N` to `sub`, bound to `seed`: a whole number in [0, 2^64)
/// written in decimal digits only (CLI11 alone read -1 and 2^64 both as
/// 2^64 - 1).
void add_seed_option(CLI::App* sub, std::uint64_t& seed, const std::string& help);

/// Adds --mcap-compression zstd|none (default: `value`'s) to `sub`.
void add_mcap_compression_option(CLI::App* sub, std::string& value);

/// Thrown by a command for a bad argument or input: printed to stderr, exit code 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Thrown by a command that has said all there is to say on stderr: exit code `code`, nothing more printed.
struct SilentExit : std::runtime_error {
  explicit SilentExit(int exit_code) : std::runtime_error("exit " + std::to_string(exit_code)), code(exit_code) {}
  int code;
};

/// A library field's flag on the command line ("side_m": "--side",
/// "resistance_ohm": "--resistance"): the one table where the libraries'
/// words (their errors' field templates, core/field_error.hpp) become the
/// command line's, for every subcommand; a field without a flag keeps its name.
std::string cli_flag(std::string_view field);

/// `v` with `digits` significant digits (printf's %g), "n/a" when it is not finite.
std::string number_text(double v, int digits = 6);

}  // namespace bb::app

#define BB_REGISTER_COMMAND(name, fn) \
  static const bool bb_registered_##fn = ::bb::app::register_command(name, fn)
