#pragma once
/// @file plausibility.hpp
/// Values a configuration accepts (they are in range) but that are far
/// outside this class of robot, most often a unit slip: a body mass of 1062
/// "kg" typed in grams, a wheel radius of 40 "m" in millimetres. Each gives a
/// warning, never an error (an unusual robot may mean it), naming the value,
/// the plausible span and, when the value fits it in another unit, that unit.

#include "balancebot/config/config.hpp"

#include <functional>
#include <string>
#include <vector>

namespace bb {

/// An implausible value: its key and the warning, e.g. "robot.body_mass_kg =
/// 1062 kg is far outside a balancing robot of this class (0.1 to 20 kg); in
/// g it would be 1.062 kg". Of the other units the value fits, the one that
/// puts it nearest the middle of the span (geometrically) is named.
struct Implausible {
  std::string key;
  std::string text;
};
std::vector<Implausible> implausible_values(const Config& c);

/// Where load_config() sends the warnings of every configuration it loads
/// (once per distinct configuration and thread: loads are cached). The
/// command line prints them on stderr; by default they go nowhere. Not
/// thread-safe to change while configurations load.
/// The handler gets where the value came from (the file, or the --set that
/// gave it) and the warning.
using ConfigWarningHandler = std::function<void(const std::string& where, const std::string& text)>;
void set_config_warning_handler(ConfigWarningHandler handler);

/// Sends implausible_values(c) to the handler, each with `source` or, for a
/// key given with --set, that override (load_config() calls it).
void send_config_warnings(const Config& c, const std::string& source, const std::vector<std::string>& overrides);

}  // namespace bb
