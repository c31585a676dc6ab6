#pragma once
/// @file faults.hpp
/// Disturbances and faults the simulator injects at scheduled times. Each kind
/// has one bit in the telemetry column `fault` (bit = 1 << kind), set on every
/// tick the fault is active (for instantaneous events: the tick at which it
/// happens).
///
/// Text form (CLI `--fault`, repeatable): `KIND@T[:DURATION[:VALUE]]`, T and
/// DURATION in seconds (DURATION 0 or left out: until the end of the run, or
/// instantaneous for `push` and `enc-*-jump`), e.g. `imu-dropout@2:0.5`,
/// `push@3::0.3`, `motor-left-weak@1:0:0.5`.
///
/// | kind | bit | value (default) | effect |
/// |---|---|---|---|
/// | push | 0 | impulse N s (0.2), in [-10, 10] | horizontal push on the body at the centre-of-mass height, + forward |
/// | imu-dropout | 1 | - | SensorSample::imu_valid = false, readings repeat the last good ones |
/// | imu-nan | 2 | - | gyro and accel read NaN (imu_valid stays true: a corrupt driver) |
/// | imu-stuck | 3 | - | gyro and accel frozen at the value when the fault began |
/// | enc-left-stuck | 4 | - | left encoder count frozen |
/// | enc-right-stuck | 5 | - | right encoder count frozen |
/// | enc-left-jump | 6 | whole counts (100), abs <= 2147483647 | left encoder count jumps by VALUE and stays offset |
/// | enc-right-jump | 7 | whole counts (100), abs <= 2147483647 | right encoder count jumps by VALUE and stays offset |
/// | motor-left-fail | 8 | - | left motor open circuit (no torque, no back-EMF) |
/// | motor-right-fail | 9 | - | right motor open circuit |
/// | motor-left-weak | 10 | strength (0.5), in [0, 1] | left motor weakened: circuit resistance R / VALUE (torque x VALUE, same no-load speed) |
/// | motor-right-weak | 11 | strength (0.5), in [0, 1] | right motor weakened like motor-left-weak |
/// | battery-sag | 12 | volts (2), in [0, 100] | battery open-circuit voltage lowered by VALUE |
/// | rc-loss | 13 | - | RC link down: rc_valid = false, channels 0 |
///
/// Allowed ranges (parse_fault refuses anything else with the fault's name and
/// the range): T and DURATION in [0, kFaultMaxTimeS]; DURATION 0 or left out for
/// the instantaneous kinds; VALUE only for the kinds that take one: push in
/// [-kFaultMaxImpulseNs, kFaultMaxImpulseNs] N s, enc-*-jump a whole number of
/// counts with |VALUE| <= kFaultMaxEncoderJumpCounts (what a 32-bit hardware
/// counter can hold), motor-*-weak in [0, 1], battery-sag in [0, kFaultMaxBatterySagV] V.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace bb {

enum class FaultKind : int {
  push = 0,
  imu_dropout,
  imu_nan,
  imu_stuck,
  enc_left_stuck,
  enc_right_stuck,
  enc_left_jump,
  enc_right_jump,
  motor_left_fail,
  motor_right_fail,
  motor_left_weak,
  motor_right_weak,
  battery_sag,
  rc_loss,
};
inline constexpr int kFaultKindCount = 14;

inline constexpr double kFaultMaxTimeS = 1e6;                  ///< largest T and DURATION [s]
inline constexpr double kFaultMaxImpulseNs = 10.0;             ///< largest |push| [N s]
inline constexpr double kFaultMaxEncoderJumpCounts = 2147483647.0;  ///< largest |enc-*-jump| [counts]
inline constexpr double kFaultMaxBatterySagV = 100.0;          ///< largest battery-sag [V]

/// Bit of `kind` in the telemetry `fault` mask.
constexpr std::uint32_t fault_bit(FaultKind kind) { return 1u << static_cast<int>(kind); }

/// One scheduled fault.
struct FaultEvent {
  FaultKind kind = FaultKind::push;
  double start_s = 0.0;     ///< when it begins [s since the start of the run]
  double duration_s = 0.0;  ///< how long it lasts; 0 = to the end (instantaneous kinds: once)
  double value = 0.0;       ///< kind-specific (see the table); NaN = the kind's default
};

/// CLI name of a kind ("imu-dropout") and back; nullopt for an unknown name.
std::string_view fault_name(FaultKind kind);
std::optional<FaultKind> fault_kind_from_name(std::string_view name);
/// Default VALUE of a kind (NaN-free; 0 for kinds without a value).
double fault_default_value(FaultKind kind);
/// True for kinds that happen once at start_s (push, enc-*-jump).
bool fault_is_instant(FaultKind kind);

/// Parses `KIND@T[:DURATION[:VALUE]]` and checks every number against the
/// allowed ranges above.
/// @throws std::invalid_argument with a message naming the text, the fault and
///         the reason (for a number out of range: the allowed range):
///         "imu-nan@x: start time 'x' is not a number (expected ...)".
FaultEvent parse_fault(const std::string& text);

/// Markdown table of every kind (for --help and docs).
std::string fault_table_markdown();

}  // namespace bb
