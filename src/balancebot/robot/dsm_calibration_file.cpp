#include "balancebot/robot/dsm_calibration_file.hpp"
#include "balancebot/core/atomic_file.hpp"
#include "balancebot/core/input_file.hpp"
#include "balancebot/params/yaml_text.hpp"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace bb {

namespace {

constexpr const char* kSlotNames[kRcChannels] = {"throttle", "turn", "arm", "mode", "aux1", "aux2"};

[[noreturn]] void calibration_fail(const std::string& source, const YAML::Mark& mark, const std::string& key,
                       const std::string& reason) {
  std::ostringstream os;
  os << source;
  if (mark.line >= 0) os << ':' << mark.line + 1 << ':' << mark.column + 1;
  os << ": " << (key.empty() ? "" : key + ": ") << reason;
  throw DsmCalibrationError(os.str());
}

std::string text_of(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsMap()) return "a mapping";
  if (n.IsSequence()) return "a list";
  return "nothing";
}

double calibration_number(const std::string& src, const YAML::Node& n, const std::string& key) {
  double v = 0.0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v))
    calibration_fail(src, n.Mark(), key, "expected a finite number, got " + text_of(n));
  return v;
}

/// The shortest text that reads back as exactly `v` (an ostream's default 6
/// digits turned 1023.9999999 into 1024: a file that no longer held what was
/// calibrated, or that its own check refused when min or max met the centre).
std::string shortest(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc{} ? std::string(buf, end) : std::string("nan");
}

int integer(const std::string& src, const YAML::Node& n, const std::string& key) {
  int v = 0;
  if (!n.IsScalar() || !YAML::convert<int>::decode(n, v)) calibration_fail(src, n.Mark(), key, "expected an integer, got " + text_of(n));
  return v;
}

}  // namespace

DsmCalibration parse_dsm_calibration(const std::string& text, const std::string& source) {
  std::vector<ConfigIssue> issues;
  if (tab_issue(text, source, issues)) throw DsmCalibrationError(issues.front().str());
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    calibration_fail(source, e.mark, "", "not valid YAML: " + e.msg);
  }
  duplicate_key_issues(root, source, issues);
  if (!issues.empty()) throw DsmCalibrationError(issues.front().str());
  DsmCalibration cal;
  if (!root.IsMap()) calibration_fail(source, root.Mark(), "", "expected a mapping with 'channels', got " + text_of(root));
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    if (key != "channels" && key != "map" && key != "resolution")
      calibration_fail(source, kv.first.Mark(), key, "unknown key (expected channels, map, resolution)");
  }
  if (const YAML::Node r = root["resolution"]) {
    const int v = integer(source, r, "resolution");
    if (v != 1024 && v != 2048) calibration_fail(source, r.Mark(), "resolution", "must be 1024 or 2048, got " + std::to_string(v));
  }
  const YAML::Node chans = root["channels"];
  if (!chans) calibration_fail(source, root.Mark(), "channels", "missing");
  if (!chans.IsMap()) calibration_fail(source, chans.Mark(), "channels", "expected a mapping of channel id to {min, center, max}, got " + text_of(chans));
  for (const auto& kv : chans) {
    const std::string idkey = "channels." + kv.first.Scalar();
    const int id = integer(source, kv.first, idkey);
    if (id < 0 || id >= kDsmMaxChannels)
      calibration_fail(source, kv.first.Mark(), idkey, "channel id must be 0.." + std::to_string(kDsmMaxChannels - 1));
    const YAML::Node c = kv.second;
    if (!c.IsMap()) calibration_fail(source, c.Mark(), idkey, "expected {min, center, max}, got " + text_of(c));
    DsmChannelCalibration ch;
    for (const auto& f : c) {
      const std::string fk = f.first.Scalar();
      const std::string path = idkey + "." + fk;
      if (fk == "min") ch.min = calibration_number(source, f.second, path);
      else if (fk == "center") ch.center = calibration_number(source, f.second, path);
      else if (fk == "max") ch.max = calibration_number(source, f.second, path);
      else if (fk == "reverse") {
        bool b = false;
        if (!f.second.IsScalar() || !YAML::convert<bool>::decode(f.second, b))
          calibration_fail(source, f.second.Mark(), path, "expected true or false, got " + text_of(f.second));
        ch.reverse = b;
      } else {
        calibration_fail(source, f.first.Mark(), path, "unknown key (expected min, center, max, reverse)");
      }
    }
    for (const char* need : {"min", "center", "max"})
      if (!c[need]) calibration_fail(source, c.Mark(), idkey + "." + need, "missing");
    if (const std::string why = check_dsm_channel_calibration(ch); !why.empty()) calibration_fail(source, c.Mark(), idkey, why);
    cal.channels[static_cast<std::size_t>(id)] = ch;
  }
  if (const YAML::Node m = root["map"]) {
    if (!m.IsMap()) calibration_fail(source, m.Mark(), "map", "expected a mapping of slot to DSM channel id, got " + text_of(m));
    for (const auto& kv : m) {
      const std::string slot = kv.first.Scalar();
      int index = -1;
      for (int i = 0; i < kRcChannels; ++i)
        if (slot == kSlotNames[i]) index = i;
      if (index < 0) calibration_fail(source, kv.first.Mark(), "map." + slot, "unknown slot (expected throttle, turn, arm, mode, aux1, aux2)");
      const int id = integer(source, kv.second, "map." + slot);
      if (id < -1 || id >= kDsmMaxChannels)
        calibration_fail(source, kv.second.Mark(), "map." + slot, "must be a channel id 0.." + std::to_string(kDsmMaxChannels - 1) + " or -1, got " + std::to_string(id));
      cal.map[static_cast<std::size_t>(index)] = id;
    }
  }
  return cal;
}

DsmCalibration load_dsm_calibration(const std::string& path) {
  const InputFile f = read_input_file(path);
  if (!f.ok()) throw DsmCalibrationError(path + ": the RC calibration file " + f.error);
  return parse_dsm_calibration(f.text, path);
}

std::string format_dsm_calibration(const DsmCalibration& cal, std::uint16_t seen_mask, DsmResolution resolution) {
  std::ostringstream os;
  os << "# DSM receiver calibration (balancebot rc-calibrate). Positions in 11-bit counts\n"
        "# (0..2047; a 1024-mode receiver's positions are doubled). See docs/robot-radio.md.\n";
  if (resolution != DsmResolution::kUnknown) os << "resolution: " << to_string(resolution) << '\n';
  os << "channels:\n";
  for (int id = 0; id < kDsmMaxChannels; ++id) {
    if (seen_mask != 0 && !(seen_mask & (1u << id))) continue;
    const DsmChannelCalibration& c = cal.channels[static_cast<std::size_t>(id)];
    os << "  " << id << ": {min: " << shortest(c.min) << ", center: " << shortest(c.center) << ", max: " << shortest(c.max);
    if (c.reverse) os << ", reverse: true";
    os << "}\n";
  }
  os << "map: {";
  for (int i = 0; i < kRcChannels; ++i) os << (i ? ", " : "") << kSlotNames[i] << ": " << cal.map[static_cast<std::size_t>(i)];
  os << "}\n";
  return os.str();
}

void save_dsm_calibration(const std::string& path, const DsmCalibration& cal, std::uint16_t seen_mask,
                          DsmResolution resolution) {
  try {
    write_file_atomically(path, format_dsm_calibration(cal, seen_mask, resolution));
  } catch (const std::runtime_error& e) {
    throw DsmCalibrationError(e.what());
  }
}

}  // namespace bb
