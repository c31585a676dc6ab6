#pragma once
/// @file button_script.hpp
/// The board's buttons pressed over time, for processor in the loop
/// (`balancebot run --board pil --pil-buttons FILE`): lines `t_s,button,level`
/// (button pause or mode, level 1 pressed or 0 released), times not
/// decreasing, '#' comments, blank lines and a first line naming the columns
/// skipped. The simulated PAUSE and MODE lines follow the script on the
/// service's clock (docs/service.md).

#include <stdexcept>
#include <string>
#include <vector>

namespace bb {

/// A button script is wrong: what() is "FILE[:LINE]: reason".
struct ButtonScriptError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

enum class PanelButton { pause, mode };

struct ButtonScriptLine {
  double t_s = 0.0;
  PanelButton button = PanelButton::pause;
  bool pressed = false;
};

/// Parses the script's text; `source` names it in the errors.
/// @throws ButtonScriptError naming the file, the line and the reason.
std::vector<ButtonScriptLine> parse_button_script(const std::string& text, const std::string& source);

/// Reads and parses the file at `path`. @throws ButtonScriptError
std::vector<ButtonScriptLine> load_button_script(const std::string& path);

/// Whether `button` is held at `t_s` (the last line for it at or before t_s; released before its first).
bool button_pressed_at(const std::vector<ButtonScriptLine>& script, PanelButton button, double t_s);

/// The time of the script's last line (0 for an empty script).
double button_script_end_s(const std::vector<ButtonScriptLine>& script);

}  // namespace bb
