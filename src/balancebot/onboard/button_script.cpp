#include "balancebot/onboard/button_script.hpp"

#include "balancebot/core/input_file.hpp"

#include <charconv>
#include <cmath>
#include <sstream>

namespace bb {

namespace {

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return {};
  const auto b = s.find_last_not_of(" \t\r");
  return s.substr(a, b - a + 1);
}

std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream is(line);
  std::string f;
  while (std::getline(is, f, ',')) out.push_back(trim(f));
  return out;
}

ButtonScriptLine parse_line(const std::vector<std::string>& f, const std::string& where) {
  if (f.size() != 3) throw ButtonScriptError(where + ": expected t_s,button,level, got " + std::to_string(f.size()) + " fields");
  ButtonScriptLine l;
  const auto [p, ec] = std::from_chars(f[0].data(), f[0].data() + f[0].size(), l.t_s);
  if (ec != std::errc{} || p != f[0].data() + f[0].size() || !std::isfinite(l.t_s) || l.t_s < 0.0)
    throw ButtonScriptError(where + ": t_s must be a number >= 0 [s], got '" + f[0] + "'");
  if (f[1] == "pause") {
    l.button = PanelButton::pause;
  } else if (f[1] == "mode") {
    l.button = PanelButton::mode;
  } else {
    throw ButtonScriptError(where + ": button must be pause or mode, got '" + f[1] + "'");
  }
  if (f[2] != "0" && f[2] != "1") throw ButtonScriptError(where + ": level must be 1 (pressed) or 0 (released), got '" + f[2] + "'");
  l.pressed = f[2] == "1";
  return l;
}

}  // namespace

std::vector<ButtonScriptLine> parse_button_script(const std::string& text, const std::string& source) {
  std::vector<ButtonScriptLine> out;
  bool first = true;
  for_each_data_line(text, [&](int no, const std::string& line) {
    const std::vector<std::string> f = fields(line);
    const bool header = first && !f.empty() && f[0] == "t_s";
    first = false;
    if (header) return;
    const std::string where = source + ":" + std::to_string(no);
    const ButtonScriptLine l = parse_line(f, where);
    if (!out.empty() && l.t_s < out.back().t_s) throw ButtonScriptError(where + ": times must not decrease");
    out.push_back(l);
  });
  if (out.empty()) throw ButtonScriptError(source + ": no button lines (expected t_s,button,level)");
  return out;
}

std::vector<ButtonScriptLine> load_button_script(const std::string& path) {
  const InputFile f = read_input_file(path);
  if (!f.ok()) throw ButtonScriptError(path + ": the button script " + f.error);
  return parse_button_script(f.text, path);
}

bool button_pressed_at(const std::vector<ButtonScriptLine>& script, PanelButton button, double t_s) {
  bool pressed = false;
  for (const ButtonScriptLine& l : script) {
    if (l.t_s > t_s) break;
    if (l.button == button) pressed = l.pressed;
  }
  return pressed;
}

double button_script_end_s(const std::vector<ButtonScriptLine>& script) { return script.empty() ? 0.0 : script.back().t_s; }

}  // namespace bb
