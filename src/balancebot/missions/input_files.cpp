#include "balancebot/missions/input_files.hpp"

#include "balancebot/core/text.hpp"
#include "balancebot/core/input_file.hpp"
#include "balancebot/params/yaml_text.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace bb {

std::vector<RcScriptLine> load_rc_script(const std::string& path) {
  const InputFile f = read_input_file(path);
  if (!f.ok()) throw InputFileError(path + ": the RC script " + f.error);
  std::istringstream in(f.text);
  std::vector<RcScriptLine> out;
  std::string line;
  int no = 0;
  while (std::getline(in, line)) {
    ++no;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream is(line);
    std::vector<double> v;
    std::string tok;
    if (out.empty() && (line.find("throttle") != std::string::npos)) continue;  // header line t,throttle,turn[,arm]
    while (is >> tok) {
      double x = 0.0;
      auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), x);
      if (ec != std::errc{} || p != tok.data() + tok.size() || !std::isfinite(x))
        throw InputFileError(path + ":" + std::to_string(no) + ": '" + tok + "' is not a number");
      v.push_back(x);
    }
    if (v.empty()) continue;
    if (v.size() == 3 || v.size() == 4) {
      // Short form t,throttle,turn[,arm] (link valid).
      RcScriptLine l;
      l.t_s = v[0];
      l.channels[kRcThrottle] = v[1];
      l.channels[kRcTurn] = v[2];
      if (v.size() == 4) l.channels[kRcArm] = v[3];
      for (std::size_t i = 1; i < v.size(); ++i)
        if (std::abs(v[i]) > 1.0)
          throw InputFileError(path + ":" + std::to_string(no) + ": channel value " + num_text(v[i]) + " outside [-1, 1]");
      if (!out.empty() && l.t_s <= out.back().t_s)
        throw InputFileError(path + ":" + std::to_string(no) + ": times must increase");
      out.push_back(l);
      continue;
    }
    if (v.size() != 1 + kRcChannels && v.size() != 2 + kRcChannels)
      throw InputFileError(path + ":" + std::to_string(no) + ": expected t,throttle,turn[,arm] or t and " +
                                std::to_string(kRcChannels) + " channels (and optionally valid), got " +
                                std::to_string(v.size()) + " numbers");
    RcScriptLine l;
    l.t_s = v[0];
    for (int i = 0; i < kRcChannels; ++i) l.channels[static_cast<std::size_t>(i)] = v[static_cast<std::size_t>(i + 1)];
    l.valid = v.size() == 1 + kRcChannels || v.back() != 0.0;
    if (!out.empty() && l.t_s <= out.back().t_s)
      throw InputFileError(path + ":" + std::to_string(no) + ": times must increase");
    out.push_back(l);
  }
  return out;
}

const RcScriptLine* rc_script_line_at(const std::vector<RcScriptLine>& script, double t_s) {
  const RcScriptLine* line = nullptr;
  for (const auto& l : script) {
    if (l.t_s > t_s + 1e-9) break;
    line = &l;
  }
  return line;
}

namespace {

InputFileError file_error(const std::string& path, int line, const std::string& reason) {
  return InputFileError(path + (line > 0 ? ":" + std::to_string(line) : "") + ": " + reason);
}

bool parse_number(const std::string& text, double& out) {
  std::size_t pos = 0;
  std::string t = text;
  t.erase(0, t.find_first_not_of(" \t\r"));
  t.erase(t.find_last_not_of(" \t\r") + 1);
  if (t.empty()) return false;
  try {
    out = std::stod(t, &pos);
  } catch (const std::exception&) {
    return false;
  }
  return pos == t.size();
}

std::vector<Waypoint> load_yaml_waypoints(const std::string& path) {
  const InputFile f = read_input_file(path);
  if (!f.ok()) throw file_error(path, 0, "the waypoint file " + f.error);
  std::vector<ConfigIssue> issues;
  if (tab_issue(f.text, path, issues)) throw InputFileError(issues.front().str());
  YAML::Node root;
  try {
    root = YAML::Load(f.text);
  } catch (const YAML::ParserException& e) {
    throw file_error(path, e.mark.line + 1, "malformed YAML: " + e.msg);
  }
  duplicate_key_issues(root, path, issues);
  if (!issues.empty()) throw InputFileError(issues.front().str());
  if (!root.IsSequence()) throw file_error(path, root.Mark().line + 1, "expected a list of waypoints");
  std::vector<Waypoint> out;
  for (const YAML::Node& item : root) {
    const int line = item.Mark().line + 1;
    auto num = [&](const YAML::Node& n, const char* what) {
      double v = 0.0;
      if (!n || !n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v))
        throw file_error(path, n ? n.Mark().line + 1 : line, std::string(what) + ": expected a finite number");
      return v;
    };
    Waypoint w;
    if (item.IsSequence()) {
      if (item.size() < 2 || item.size() > 3)
        throw file_error(path, line, "a waypoint is [x, y] or [x, y, heading], got " + std::to_string(item.size()) + " items");
      w.x_m = num(item[0], "x");
      w.y_m = num(item[1], "y");
      if (item.size() == 3) w.heading_rad = num(item[2], "heading");
    } else if (item.IsMap()) {
      for (const auto& kv : item) {
        const std::string k = kv.first.as<std::string>();
        if (k != "x" && k != "y" && k != "heading")
          throw file_error(path, kv.first.Mark().line + 1, "unknown key '" + k + "' (expected x, y, heading)");
      }
      w.x_m = num(item["x"], "x");
      w.y_m = num(item["y"], "y");
      if (item["heading"]) w.heading_rad = num(item["heading"], "heading");
    } else {
      throw file_error(path, line, "a waypoint is [x, y], [x, y, heading] or {x:, y:, heading:}");
    }
    out.push_back(w);
  }
  if (out.empty()) throw file_error(path, 0, "no waypoints");
  return out;
}

}  // namespace

std::vector<Waypoint> load_waypoints(const std::string& path) {
  const auto ends_with = [&](const char* suffix) {
    const std::string s(suffix);
    return path.size() >= s.size() && path.compare(path.size() - s.size(), s.size(), s) == 0;
  };
  if (ends_with(".yaml") || ends_with(".yml")) return load_yaml_waypoints(path);
  const InputFile file = read_input_file(path);
  if (!file.ok()) throw file_error(path, 0, "the waypoint file " + file.error);
  std::vector<Waypoint> out;
  bool seen_data = false;
  for_each_data_line(file.text, [&](int n, const std::string& line) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) fields.push_back(f);
    std::vector<double> v;
    bool numeric = true;
    for (const auto& field : fields) {
      double x = 0.0;
      if (!parse_number(field, x)) {
        numeric = false;
        break;
      }
      v.push_back(x);
    }
    if (!numeric) {
      if (!seen_data && out.empty()) {  // a header line of names
        seen_data = true;
        return;
      }
      throw file_error(path, n, "expected numbers x_m,y_m[,heading_rad], got '" + line + "'");
    }
    seen_data = true;
    if (v.size() < 2 || v.size() > 3)
      throw file_error(path, n, "expected 2 or 3 values (x_m,y_m[,heading_rad]), got " + std::to_string(v.size()));
    for (double x : v)
      if (!std::isfinite(x)) throw file_error(path, n, "values must be finite");
    Waypoint w{v[0], v[1]};
    if (v.size() == 3) w.heading_rad = v[2];
    out.push_back(w);
  });
  if (out.empty()) throw file_error(path, 0, "no waypoints");
  return out;
}

}  // namespace bb
