#include "balancebot/sim/faults.hpp"

#include "balancebot/core/suggest.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace bb {

namespace {
struct KindInfo {
  FaultKind kind;
  std::string_view name;
  double default_value;
  bool instant;
  std::string_view value_doc;
  std::string_view effect;
};

constexpr std::array<KindInfo, kFaultKindCount> kKinds{{
    {FaultKind::push, "push", 0.2, true, "impulse N s (0.2), in [-10, 10]", "horizontal push on the body at the centre-of-mass height, + forward"},
    {FaultKind::imu_dropout, "imu-dropout", 0.0, false, "-", "imu_valid = false, readings repeat the last good ones"},
    {FaultKind::imu_nan, "imu-nan", 0.0, false, "-", "gyro and accel read NaN (imu_valid stays true)"},
    {FaultKind::imu_stuck, "imu-stuck", 0.0, false, "-", "gyro and accel frozen at the value when the fault began"},
    {FaultKind::enc_left_stuck, "enc-left-stuck", 0.0, false, "-", "left encoder count frozen"},
    {FaultKind::enc_right_stuck, "enc-right-stuck", 0.0, false, "-", "right encoder count frozen"},
    {FaultKind::enc_left_jump, "enc-left-jump", 100.0, true, "whole counts (100), |VALUE| <= 2147483647", "left encoder count jumps by VALUE and stays offset"},
    {FaultKind::enc_right_jump, "enc-right-jump", 100.0, true, "whole counts (100), |VALUE| <= 2147483647", "right encoder count jumps by VALUE and stays offset"},
    {FaultKind::motor_left_fail, "motor-left-fail", 0.0, false, "-", "left motor open circuit (no torque, no back-EMF)"},
    {FaultKind::motor_right_fail, "motor-right-fail", 0.0, false, "-", "right motor open circuit"},
    {FaultKind::motor_left_weak, "motor-left-weak", 0.5, false, "strength (0.5), in [0, 1]", "left motor weakened: circuit resistance R / VALUE (torque x VALUE, same no-load speed)"},
    {FaultKind::motor_right_weak, "motor-right-weak", 0.5, false, "strength (0.5), in [0, 1]", "right motor weakened like motor-left-weak"},
    {FaultKind::battery_sag, "battery-sag", 2.0, false, "volts (2), in [0, 100]", "battery open-circuit voltage lowered by VALUE"},
    {FaultKind::rc_loss, "rc-loss", 0.0, false, "-", "RC link down: rc_valid = false, channels 0"},
}};

const KindInfo& info(FaultKind k) { return kKinds[static_cast<std::size_t>(k)]; }

bool parse_double(std::string_view s, double& out) {
  if (s.empty()) return false;
  const char* end = s.data() + s.size();
  auto [p, ec] = std::from_chars(s.data(), end, out);
  return ec == std::errc{} && p == end && std::isfinite(out);
}

std::string number_text(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

/// Allowed VALUE range of a kind; nullopt for kinds that take no value.
struct ValueRange {
  double lo, hi;
  std::string_view unit;
};
std::optional<ValueRange> value_range(FaultKind k) {
  switch (k) {
    case FaultKind::push: return ValueRange{-kFaultMaxImpulseNs, kFaultMaxImpulseNs, "N s"};
    case FaultKind::enc_left_jump:
    case FaultKind::enc_right_jump: return ValueRange{-kFaultMaxEncoderJumpCounts, kFaultMaxEncoderJumpCounts, "counts"};
    case FaultKind::motor_left_weak:
    case FaultKind::motor_right_weak: return ValueRange{0.0, 1.0, ""};
    case FaultKind::battery_sag: return ValueRange{0.0, kFaultMaxBatterySagV, "V"};
    default: return std::nullopt;
  }
}
}  // namespace

std::string_view fault_name(FaultKind kind) { return info(kind).name; }

std::optional<FaultKind> fault_kind_from_name(std::string_view name) {
  for (const auto& k : kKinds)
    if (k.name == name) return k.kind;
  return std::nullopt;
}

double fault_default_value(FaultKind kind) { return info(kind).default_value; }
bool fault_is_instant(FaultKind kind) { return info(kind).instant; }

FaultEvent parse_fault(const std::string& text) {
  auto fail = [&](const std::string& why) {
    return std::invalid_argument(text + ": " + why + " (expected KIND@T[:DURATION[:VALUE]])");
  };
  const auto at = text.find('@');
  if (at == std::string::npos) throw fail("missing '@T'");
  const std::string_view name(text.data(), at);
  const auto kind = fault_kind_from_name(name);
  if (!kind) {
    std::string names;
    std::vector<std::string> list;
    for (const auto& k : kKinds) {
      names += (names.empty() ? "" : ", ") + std::string(k.name);
      list.emplace_back(k.name);
    }
    throw fail("unknown fault kind '" + std::string(name) + "'" + did_you_mean(name, list) + "; known: " + names);
  }
  std::string_view rest(text.data() + at + 1, text.size() - at - 1);
  std::array<std::string_view, 3> parts{};
  std::size_t n = 0;
  while (true) {
    const auto colon = rest.find(':');
    if (n == parts.size()) throw fail("too many ':' fields");
    parts[n++] = rest.substr(0, colon);
    if (colon == std::string_view::npos) break;
    rest.remove_prefix(colon + 1);
  }
  FaultEvent e;
  e.kind = *kind;
  const std::string kname(name);
  auto check_range = [&](const char* what, double v, double lo, double hi, std::string_view unit) {
    if (!(v >= lo && v <= hi))
      throw fail(kname + " " + what + " must be >= " + number_text(lo) + " and <= " + number_text(hi) + (unit.empty() ? "" : " ") +
                 std::string(unit) + ", got " + number_text(v));
  };
  if (!parse_double(parts[0], e.start_s)) throw fail("start time '" + std::string(parts[0]) + "' is not a number");
  check_range("start time", e.start_s, 0.0, kFaultMaxTimeS, "s");
  if (n > 1 && !parts[1].empty()) {
    if (!parse_double(parts[1], e.duration_s)) throw fail("duration '" + std::string(parts[1]) + "' is not a number");
    check_range("duration", e.duration_s, 0.0, kFaultMaxTimeS, "s");
    if (fault_is_instant(e.kind) && e.duration_s != 0.0)
      throw fail(kname + " is instantaneous: DURATION must be 0 or left out, got " + number_text(e.duration_s));
  }
  e.value = fault_default_value(e.kind);
  if (n > 2 && !parts[2].empty()) {
    const auto range = value_range(e.kind);
    if (!range) throw fail(kname + " takes no VALUE, got '" + std::string(parts[2]) + "'");
    if (!parse_double(parts[2], e.value)) throw fail("value '" + std::string(parts[2]) + "' is not a number");
    check_range("value", e.value, range->lo, range->hi, range->unit);
    if ((e.kind == FaultKind::enc_left_jump || e.kind == FaultKind::enc_right_jump) && e.value != std::floor(e.value))
      throw fail(kname + " value " + number_text(e.value) + " is not a whole number of counts");
  }
  return e;
}

std::string fault_table_markdown() {
  std::string s = "| kind | bit | value (default) | effect |\n|---|---|---|---|\n";
  for (const auto& k : kKinds)
    s += "| `" + std::string(k.name) + "` | " + std::to_string(static_cast<int>(k.kind)) + " | " + std::string(k.value_doc) + " | " +
         std::string(k.effect) + " |\n";
  return s;
}

}  // namespace bb
