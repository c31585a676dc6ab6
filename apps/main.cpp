/// The `balancebot` command-line program: one binary, one subcommand per task.
#include "command.hpp"

#include "balancebot/config/plausibility.hpp"
#include "balancebot/core/suggest.hpp"
#include "balancebot/core/text.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <mutex>
#include <set>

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

namespace {
std::string& invocation() {
  static std::string s;
  return s;
}
}  // namespace

void set_command_line(int argc, char** argv) {
  std::string& s = invocation();
  s = "balancebot";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool plain = !a.empty() && a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_.,/=:@+%") ==
                                         std::string::npos;
    s += ' ';
    if (plain) {
      s += a;
    } else {  // single-quoted for a POSIX shell
      s += '\'';
      for (const char c : a) s += c == '\'' ? std::string("'\\''") : std::string(1, c);
      s += '\'';
    }
  }
}

const std::string& command_line() { return invocation(); }

void add_seed_option(CLI::App* sub, std::uint64_t& seed, const std::string& help) {
  const CLI::Validator whole_number(
      [](std::string& text) -> std::string {
        std::uint64_t v = 0;
        const char* end = text.data() + text.size();
        const auto [p, ec] = std::from_chars(text.data(), end, v);
        if (ec == std::errc::result_out_of_range) return "a seed is at most 2^64 - 1 = 18446744073709551615, got " + text;
        if (ec != std::errc{} || p != end) return "a seed is a whole number in [0, 2^64), got " + text;
        return "";
      },
      "UINT");
  sub->add_option("--seed", seed, help)->check(whole_number)->capture_default_str();
}

void add_mcap_compression_option(CLI::App* sub, std::string& value) {
  sub->add_option("--mcap-compression", value, "Compression of the MCAP file's chunks: zstd or none")
      ->check(CLI::IsMember({"zstd", "none"}))
      ->capture_default_str();
}

std::string number_text(double v, int digits) { return std::isfinite(v) ? num_text(v, digits) : "n/a"; }

std::string cli_flag(std::string_view field) {
  static constexpr std::pair<std::string_view, std::string_view> kFlags[] = {
      // sim and sweep (ScenarioOptions), run (RobotRunOptions): the same field, the same flag
      {"scenario", "--scenario"}, {"controller", "--controller"}, {"duration_s", "--duration"},
      {"initial_tilt_rad", "--initial-tilt"}, {"initial_rate_radps", "--initial-rate"}, {"step", "--step"},
      {"impulse_ns", "--impulse"}, {"rc_script", "--rc-script"}, {"side_m", "--side"}, {"laps", "--laps"},
      {"direction", "--direction"}, {"waypoints_path", "--waypoints"}, {"force", "--force"}, {"live", "--live"},
      {"realtime", "--realtime"}, {"faults", "--fault"}, {"duty", "--duty"}, {"turn_duty", "--turn-duty"},
      {"after_fall_s", "--after-fall"}, {"out_dir", "--out"}, {"listen", "--listen"},
      {"board", "--board"}, {"mission", "--mission"}, {"rt_priority", "--rt-priority"}, {"fast", "--fast"},
      {"root", "--root"}, {"mocap_udp", "--mocap-udp"}, {"mocap_serial", "--mocap-serial"},
      {"mocap_timeout_s", "--mocap-timeout"}, {"pil_watchdog", "--pil-watchdog"}, {"pil_mocap", "--pil-mocap"},
      {"pil_buttons", "--pil-buttons"}, {"service", "--service"}, {"plant_sets", "--plant-set"},
      // sweep and tune (SweepSpec, TuneSpec)
      {"vary", "--vary"}, {"vary_config", "--vary-config"}, {"shard", "--shard"}, {"runs", "--runs"},
      {"iterations", "--iterations"}, {"population", "--population"}, {"max_overshoot_pct", "--max-overshoot"},
      {"max_settling_s", "--max-settling"},
      // motor-id (MotorIdRequest)
      {"side", "--side"}, {"resistance_ohm", "--resistance"}, {"counts_per_rev", "--counts-per-rev"},
      {"nominal_voltage_v", "--nominal-voltage"}, {"settle_s", "--settle"},
  };
  for (const auto& [f, flag] : kFlags)
    if (f == field) return std::string(flag);
  return std::string(field);
}

void add_common_options(CLI::App* sub, CommonOptions& opts) {
  sub->add_option("--config", opts.config_path, "Robot configuration YAML file (default: the built-in seed robot)");
  sub->add_option("--set", opts.sets, "Override a configuration key, e.g. --set control.dt_s=0.005 (repeatable)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
  sub->add_flag("--json", opts.json, "Machine-readable JSON on stdout instead of text");
  sub->add_flag("-q,--quiet", opts.quiet, "No progress line on stderr (it is shown only on a terminal anyway)");
}

std::optional<ControllerKind> parse_controller_option(const std::string& value) {
  if (value.empty()) return std::nullopt;
  const std::optional<ControllerKind> kind = parse_controller_kind(value);
  if (!kind) throw UsageError("--controller must be " + kControllerNames.alternatives() + ", got '" + value + "'");
  return kind;
}

}  // namespace bb::app

namespace {

/// Every long option of `sub` ("--duration", ...), for suggestions.
std::vector<std::string> long_options(const CLI::App* sub) {
  std::vector<std::string> names;
  for (const CLI::Option* o : sub->get_options())
    for (const auto& n : o->get_lnames()) names.push_back("--" + n);
  return names;
}

/// A parse error as every other error: "balancebot: SUB: what", a suggestion
/// for a misspelt option, a pointer to --help; exit code 2.
int usage_error(const CLI::App& app, const CLI::ParseError& e, int argc, char** argv) {
  const CLI::App* sub = nullptr;
  for (int i = 1; i < argc && !sub; ++i) {
    for (const CLI::App* s : app.get_subcommands([](const CLI::App*) { return true; }))
      if (s->get_name() == argv[i]) sub = s;
  }
  std::string msg = e.what();
  if (sub) {
    // Unknown options: suggest the closest one the subcommand has.
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a.rfind("--", 0) != 0) continue;
      const std::string name = a.substr(0, a.find('='));
      const auto opts = long_options(sub);
      if (std::find(opts.begin(), opts.end(), name) != opts.end()) continue;
      msg = "unknown option " + name + bb::did_you_mean(name, opts);
      break;
    }
  }
  std::cerr << "balancebot: " << (sub ? sub->get_name() + ": " : std::string()) << msg << '\n'
            << "Run 'balancebot " << (sub ? sub->get_name() + " " : std::string()) << "--help' for the options.\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  bb::app::set_command_line(argc, argv);
  // A value far outside this class of robot (a unit slip) is said once, never refused.
  bb::set_config_warning_handler([](const std::string& where, const std::string& text) {
    static std::mutex m;
    static std::set<std::string> said;  // a run reads its configuration again for the report
    const std::lock_guard<std::mutex> lock(m);
    if (said.insert(text).second) std::cerr << "balancebot: warning: " << where << ": " << text << '\n';
  });
  CLI::App app{"balancebot: design, simulate, run and analyse two-wheeled self-balancing robots"};
  app.set_version_flag("--version", std::string("balancebot ") + BB_VERSION);
  app.require_subcommand(1);
  auto commands = bb::app::registered_commands();
  std::sort(commands.begin(), commands.end());
  for (const auto& [name, setup] : commands) setup(app);
  // A first argument that is no option and no subcommand: a misspelt subcommand.
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    for (const auto& [name, setup] : commands) names.push_back(name);
    if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
      std::cerr << "balancebot: unknown command '" << argv[1] << "'" << bb::did_you_mean(argv[1], names) << '\n'
                << "Run 'balancebot --help' for the commands.\n";
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are "errors" with exit code 0.
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    return usage_error(app, e, argc, argv);
  } catch (const bb::ConfigError& e) {
    std::cerr << "balancebot: " << e.what() << '\n';
    return 2;
  } catch (const bb::app::SilentExit& e) {
    return e.code;
  } catch (const bb::app::UsageError& e) {
    std::cerr << "balancebot: " << e.what() << '\n';
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "balancebot: error: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
