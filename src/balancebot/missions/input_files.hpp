#pragma once
/// @file input_files.hpp
/// The files a mission reads on any backend: the RC script (the sticks over
/// time, for the simulated radio of `sim` and of `run --board pil`) and the
/// waypoint list of the waypoints mission. Each reader checks the whole file
/// before it returns and names the file, the line and the reason of the first
/// problem; the command that took the path adds its flag.

#include "balancebot/hal/hal.hpp"
#include "balancebot/planning/rtr.hpp"

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace bb {

/// A mission's input file is wrong: what() is "FILE[:LINE]: reason".
struct InputFileError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// One line of an RC script: text lines `t ch0 ch1 ch2 ch3 ch4 ch5 [valid]` or
/// the short form `t,throttle,turn[,arm]` (channels in [-1, 1], link valid; a
/// first line naming the columns is skipped) (whitespace or commas; '#' starts
/// a comment), times increasing; channels hold from each line's time until the
/// next (valid defaults to 1).
struct RcScriptLine {
  double t_s = 0.0;
  std::array<double, kRcChannels> channels{};
  bool valid = true;
};

/// @throws InputFileError naming the file, line and reason.
std::vector<RcScriptLine> load_rc_script(const std::string& path);

/// The line in force at `t_s` (the last with t_s <= t), or nullptr before the first.
const RcScriptLine* rc_script_line_at(const std::vector<RcScriptLine>& script, double t_s);

/// Reads waypoints from a file: CSV (`x_m,y_m[,heading_rad]` per line; an
/// optional header line of names; '#' comments and blank lines skipped) or, for
/// names ending in .yaml/.yml, YAML: a list whose items are `[x, y]`,
/// `[x, y, heading]` or maps `{x: , y: , heading: }`.
/// @throws InputFileError "FILE:LINE: reason" for an unreadable file, a
///         malformed line, a non-finite number, or an empty list.
std::vector<Waypoint> load_waypoints(const std::string& path);

}  // namespace bb
