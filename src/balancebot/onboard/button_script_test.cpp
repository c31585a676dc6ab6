// The PIL button script: its lines, the level at any time, and each mistake
// named with file and line.
#include "balancebot/onboard/button_script.hpp"
#include "balancebot/core/test_thrown.hpp"

#include <gtest/gtest.h>

namespace bb {
namespace {

std::string button_error_of(const std::string& text) {
  return what_thrown<ButtonScriptError>([&] { (void)parse_button_script(text, "buttons.csv"); });
}

TEST(ButtonScript, LevelsOverTime) {
  const auto s = parse_button_script("t_s,button,level\n# MODE once\n1.0,mode,1\n1.2,mode,0\n2, pause ,1\n2.2,pause,0\n", "b.csv");
  ASSERT_EQ(s.size(), 4u);
  EXPECT_FALSE(button_pressed_at(s, PanelButton::mode, 0.9));
  EXPECT_TRUE(button_pressed_at(s, PanelButton::mode, 1.1));
  EXPECT_FALSE(button_pressed_at(s, PanelButton::mode, 1.2));
  EXPECT_FALSE(button_pressed_at(s, PanelButton::pause, 1.1));
  EXPECT_TRUE(button_pressed_at(s, PanelButton::pause, 2.1));
  EXPECT_FALSE(button_pressed_at(s, PanelButton::pause, 5.0));
  EXPECT_DOUBLE_EQ(button_script_end_s(s), 2.2);
}

TEST(ButtonScript, MistakesNamedWithTheLine) {
  EXPECT_EQ(button_error_of("1,mode,1\n0.5,mode,0\n"), "buttons.csv:2: times must not decrease");
  EXPECT_EQ(button_error_of("1,start,1\n"), "buttons.csv:1: button must be pause or mode, got 'start'");
  EXPECT_EQ(button_error_of("1,mode,2\n"), "buttons.csv:1: level must be 1 (pressed) or 0 (released), got '2'");
  EXPECT_EQ(button_error_of("x,mode,1\n"), "buttons.csv:1: t_s must be a number >= 0 [s], got 'x'");
  EXPECT_EQ(button_error_of("-1,mode,1\n"), "buttons.csv:1: t_s must be a number >= 0 [s], got '-1'");
  EXPECT_EQ(button_error_of("1,mode\n"), "buttons.csv:1: expected t_s,button,level, got 2 fields");
  EXPECT_EQ(button_error_of("# nothing\n"), "buttons.csv: no button lines (expected t_s,button,level)");
}

}  // namespace
}  // namespace bb
