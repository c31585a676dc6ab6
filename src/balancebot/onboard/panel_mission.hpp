#pragma once
/// @file panel_mission.hpp
/// The robot's panel around a mission (`balancebot run`, onboard/robot_run.cpp):
/// PAUSE arms and disarms, the red and green LEDs show the safety mode, and in
/// the service (onboard/service.hpp) MODE selects the mission and the green
/// LED blinks its number.

#include "balancebot/control/control_step.hpp"
#include "balancebot/control/safety.hpp"
#include "balancebot/robot/panel.hpp"
#include "balancebot/runtime/mission.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

namespace bb {

/// The service's part of the panel (RobotRunOptions::service): MODE, the
/// selected mission's blink code and why the run ends.
struct PanelService {
  bool on = false;
  Button* mode = nullptr;
  int blinks = 1;  ///< the green LED's blinks while disarmed: the mission's number in the list
};

/// PAUSE arms and disarms; the LEDs show the safety mode. Wraps the mission,
/// so the loop polls them once per tick without a thread of its own. In the
/// service, MODE before arming ends the run ("mode"), so does the first
/// disarm after arming ("disarmed: REASON"); the mission's own end does not
/// (it keeps holding until PAUSE disarms), and while disarmed the green LED
/// blinks the mission's number: N blinks of 0.25 s on, 0.25 s off, then 1 s off.
class PanelMission final : public Mission {
 public:
  PanelMission(Mission& inner, Button* pause, Led* red, Led* green, double dt_s, PanelService service = {})
      : inner_(inner), pause_(pause), red_(red), green_(green), blink_ticks_(std::max(1, static_cast<int>(std::lround(0.25 / dt_s)))),
        service_(service) {}

  MissionOutput update(const MissionInput& in) override {
    MissionOutput out = inner_.update(in);
    const SafetyState* s = in.state ? &in.state->safety : nullptr;
    const bool armed = s && s->mode != SafetyMode::disarmed;
    if (pause_) {
      const int p = pause_->state(in.t_s);  // debounced: runtime.pause_debounce_s
      if (p == 1 && last_ == 0) {
        if (armed) {
          out.ref.disarm = true;
        } else {
          out.ref.arm = true;
        }
        ++presses_;
      }
      if (p >= 0) last_ = p;
    }
    if (service_.on) service_update(in, armed, s);
    const bool tripped = s && !armed && s->reason != SafetyReason::startup && s->reason != SafetyReason::disarm_command;
    const bool blink_on = (in.tick / blink_ticks_) % 2 == 0;
    if (green_) (void)green_->set(armed || (service_.on && blink_code_on(in.tick)));
    if (red_) (void)red_->set(!armed && (!tripped || blink_on));
    return out;
  }
  [[nodiscard]] bool done() const override { return service_.on ? !end_reason_.empty() : inner_.done(); }
  [[nodiscard]] int presses() const { return presses_; }
  [[nodiscard]] double armed_at_s() const { return armed_at_s_; }  ///< the first armed tick's time; < 0: never armed
  [[nodiscard]] const std::string& end_reason() const { return end_reason_; }
  void lights_off() {
    if (green_) (void)green_->set(false);
    if (red_) (void)red_->set(false);
  }

 private:
  Mission& inner_;
  Button* pause_;
  Led* red_;
  Led* green_;
  /// The run's first arming, its end at the disarm after it, MODE before it.
  void service_update(const MissionInput& in, bool armed, const SafetyState* s) {
    if (armed && armed_at_s_ < 0.0) armed_at_s_ = in.t_s;
    if (!armed && armed_at_s_ >= 0.0 && end_reason_.empty())
      end_reason_ = std::string("disarmed: ") + (s ? to_string(s->reason) : "no state");
    if (!service_.mode) return;
    const int m = service_.mode->state(in.t_s);
    if (m == 1 && last_mode_ == 0 && !armed && armed_at_s_ < 0.0 && end_reason_.empty()) end_reason_ = "mode";
    if (m >= 0) last_mode_ = m;
  }

  /// While disarmed: service_.blinks blinks, then a pause of four blink periods.
  [[nodiscard]] bool blink_code_on(std::int64_t tick) const {
    const std::int64_t slots = 2 * service_.blinks + 4;
    const std::int64_t slot = (tick / blink_ticks_) % slots;
    return slot < 2 * service_.blinks && slot % 2 == 0;
  }

  int blink_ticks_;
  int last_ = -1;
  int presses_ = 0;
  PanelService service_;
  int last_mode_ = -1;
  double armed_at_s_ = -1.0;
  std::string end_reason_;
};

}  // namespace bb
