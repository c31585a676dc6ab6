#pragma once
/// @file live_control.hpp
/// What a ground station (station/station.hpp: the live server's side) may
/// change in a running tick loop, through lock-free atomics the loop reads
/// once per tick (RuntimeOptions::live; docs/live.md):
///
///   - mission start / stop: with a LiveControl the mission waits for "start"
///     (the robot holds where it is, the start-up plan still arms it); "stop"
///     returns to hold, a later "start" continues the mission;
///   - driving: a normalised forward and turn command in [-1, 1] (scaled by
///     drive.max_speed_mps and drive.max_turn_rate_radps), each new command a
///     new sequence number; the loop drives by it while the last new command is
///     younger than the deadman time, then holds (as on an RC link loss). A
///     drive command stops a running mission (manual take-over);
///   - new controller constants (live tuning, a controller switch), built off
///     the loop thread and offered whole; the loop switches to them between two
///     ticks, carrying the controller's state over (retune_control_state), and
///     counts the switch in the telemetry column `tune`.
///
/// Arm and disarm requests go through RuntimeOptions::requests (ArmRequests).
///
/// Constants hand-over: the station offers one ControlConstants at a time
/// (offer_constants() fails while an offer is pending). The loop takes it at
/// the start of a tick, switches, and clears the offer; from then on the
/// station knows the previous constants are no longer read and may free them.
/// The loop never allocates, frees or waits.

#include "balancebot/control/control_step.hpp"
#include "balancebot/runtime/mission.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>

namespace bb {

/// One set of controller constants offered to the loop, with a state made from
/// them (make_control_state) whose filters and limiters are the prototypes the
/// running state takes over (retune_control_state): built off the loop thread.
struct TunedController {
  ControlConstants constants;
  ControlState prototype;
};

class LiveControl {
 public:
  /// @param gate_mission the loop holds the mission it runs until Start; false:
  ///        the caller gates an inner mission itself (LiveGatedMission), so a
  ///        wrapper around it (the robot's PAUSE and LEDs) keeps running
  explicit LiveControl(double deadman_s = 0.5, bool gate_mission = true) : deadman_s_(deadman_s), gate_(gate_mission) {}

  // ---- station side (any one thread) ------------------------------------
  void request_mission_start() noexcept { start_.store(true, std::memory_order_relaxed); }
  void request_mission_stop() noexcept { stop_.store(true, std::memory_order_relaxed); }
  /// forward and turn in [-1, 1] (clamped; NaN reads 0).
  void drive(double forward, double turn) noexcept {
    const std::uint64_t seq = (drive_.load(std::memory_order_relaxed) >> 32) + 1;
    drive_.store((seq << 32) | (std::uint64_t{to_q15(forward)} << 16) | std::uint64_t{to_q15(turn)}, std::memory_order_release);
  }
  /// Offers `c` (kept alive by the caller until offer_pending() is false and a
  /// later offer was taken, or the run ended). False while an offer is pending.
  bool offer_constants(const TunedController* c) noexcept {
    const TunedController* expected = nullptr;
    return offer_.compare_exchange_strong(expected, c, std::memory_order_acq_rel);
  }
  [[nodiscard]] bool offer_pending() const noexcept { return offer_.load(std::memory_order_acquire) != nullptr; }
  /// Constants switches the loop made so far.
  [[nodiscard]] std::uint32_t switches() const noexcept { return switches_.load(std::memory_order_acquire); }
  [[nodiscard]] bool mission_running() const noexcept { return running_.load(std::memory_order_relaxed); }
  [[nodiscard]] double deadman_s() const noexcept { return deadman_s_; }
  [[nodiscard]] bool gates_mission() const noexcept { return gate_; }

  // ---- loop side ----------------------------------------------------------
  bool take_mission_start() noexcept { return start_.exchange(false, std::memory_order_relaxed); }
  bool take_mission_stop() noexcept { return stop_.exchange(false, std::memory_order_relaxed); }
  void set_mission_running(bool r) noexcept { running_.store(r, std::memory_order_relaxed); }
  /// The latest drive command and its sequence number (0: none yet).
  void read_drive(std::uint32_t& seq, double& forward, double& turn) const noexcept {
    const std::uint64_t v = drive_.load(std::memory_order_acquire);
    seq = static_cast<std::uint32_t>(v >> 32);
    forward = from_q15(static_cast<std::uint16_t>((v >> 16) & 0xffffu));
    turn = from_q15(static_cast<std::uint16_t>(v & 0xffffu));
  }
  [[nodiscard]] const TunedController* peek_offer() const noexcept { return offer_.load(std::memory_order_acquire); }
  /// After switching to the offered constants.
  void offer_taken() noexcept {
    switches_.fetch_add(1, std::memory_order_acq_rel);
    offer_.store(nullptr, std::memory_order_release);
  }

 private:
  static std::uint16_t to_q15(double x) noexcept {
    if (!(x == x)) x = 0.0;
    x = std::clamp(x, -1.0, 1.0);
    return static_cast<std::uint16_t>(static_cast<std::int16_t>(std::lround(x * 32767.0)));
  }
  static double from_q15(std::uint16_t v) noexcept { return static_cast<double>(static_cast<std::int16_t>(v)) / 32767.0; }

  double deadman_s_;
  bool gate_;
  std::atomic<bool> start_{false}, stop_{false}, running_{false};
  std::atomic<std::uint64_t> drive_{0};
  std::atomic<const TunedController*> offer_{nullptr};
  std::atomic<std::uint32_t> switches_{0};
};

/// `inner` while the ground station's mission runs (Start, not yet Stop or a
/// drive command), hold otherwise; for a LiveControl made with gate_mission false.
class LiveGatedMission final : public Mission {
 public:
  LiveGatedMission(Mission& inner, const LiveControl& live) : inner_(inner), live_(live) {}
  MissionOutput update(const MissionInput& in) override { return live_.mission_running() ? inner_.update(in) : MissionOutput{}; }
  [[nodiscard]] bool done() const override { return live_.mission_running() && inner_.done(); }
  void report(nlohmann::json& metrics) const override { inner_.report(metrics); }

 private:
  Mission& inner_;
  const LiveControl& live_;
};

/// Carries `s` over to new constants (live tuning; `proto` = make_control_state(new constants)): the PIDs, filters and
/// the duty limiter take the new gains, coefficients and limits and keep their
/// integrators, histories and soft-start progress; the estimate, the safety
/// machine, the references and odometry are kept as they are. Allocation-free.
void retune_control_state(const ControlState& proto, ControlState& s) noexcept;

}  // namespace bb
