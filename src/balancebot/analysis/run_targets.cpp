#include "balancebot/analysis/run_targets.hpp"

#include <cmath>

namespace bb {

namespace {

using T = RunTarget::Test;

constexpr RunTarget kFell{"fell", "fell", "", T::is_false, 0.0, "false"};
constexpr RunTarget kDiverged{"physics_diverged", "physics became non-finite", "", T::is_false, 0.0, "no"};
constexpr RunTarget kArmed{"safety.armed_at_end", "armed at the end", "", T::is_true, 0.0, "yes"};
constexpr RunTarget kRecovered{"recovered", "recovered", "", T::is_true, 0.0, "yes"};
constexpr RunTarget kSquareCompleted{"square.completed", "completed", "", T::is_true, 0.0, "yes"};
constexpr RunTarget kSettling{"stepinfo.settling_time_s", "settling time", "s", T::at_most, 5.0, "≤ 5 s"};
constexpr RunTarget kOvershoot{"stepinfo.overshoot_pct", "overshoot", "%", T::at_most, 20.0, "≤ 20 %"};
constexpr RunTarget kCrossTrack{"path.max_cross_track_m", "max cross-track error", "m", T::at_most, 0.05, "≤ 0.05 m"};
constexpr RunTarget kEndError{"end_error.distance_m", "end position error", "m", T::at_most, 0.05, "≤ 0.05 m"};

/// The scenario's own targets.
std::vector<RunTarget> scenario_targets(std::string_view s) {
  if (s == "step-position")
    return {kSettling, kOvershoot, {"stepinfo.steady_state_error", "steady-state error", "m", T::abs_at_most, 0.01, "≤ 0.01 m"}};
  if (s == "step-heading") return {kSettling, kOvershoot};
  if (s == "step-velocity") return {kSettling};
  if (s == "balance")
    return {{"max_displacement_m", "max displacement", "m", T::at_most, 0.05, "≤ 0.05 m"},
            {"max_abs_theta_rad", "max |θ|", "rad", T::at_most, 0.05, "≤ 0.05 rad"}};
  if (s == "push") return {kRecovered, {"max_displacement_m", "max displacement", "m", T::at_most, 0.5, "≤ 0.5 m"}};
  if (s == "tilt-recovery") return {kRecovered};
  if (s == "square") return {kSquareCompleted, kCrossTrack, kEndError};
  if (s == "waypoints") return {{"waypoints.completed", "completed", "", T::is_true, 0.0, "yes"}, kCrossTrack, kEndError};
  return {};
}

/// The value at a dotted key, or nullptr if the summary has none there.
const nlohmann::json* find_key(const nlohmann::json& s, std::string_view key) {
  const nlohmann::json* at = &s;
  for (;;) {
    const auto dot = key.find('.');
    const std::string part(key.substr(0, dot));
    if (!at->is_object()) return nullptr;
    const auto it = at->find(part);
    if (it == at->end()) return nullptr;
    at = &*it;
    if (dot == std::string_view::npos) return at;
    key.remove_prefix(dot + 1);
  }
}

bool passes(const RunTarget& t, const nlohmann::json& v) {
  switch (t.test) {
    case T::is_false:
      return v.is_boolean() && !v.get<bool>();
    case T::is_true:
      return v.is_boolean() && v.get<bool>();
    case T::at_most:
      return v.is_number() && std::isfinite(v.get<double>()) && v.get<double>() <= t.limit;
    case T::abs_at_most:
      return v.is_number() && std::isfinite(v.get<double>()) && std::abs(v.get<double>()) <= t.limit;
  }
  return false;
}

}  // namespace

std::vector<RunTarget> run_targets(std::string_view scenario) {
  std::vector<RunTarget> all = {kFell, kDiverged, kArmed};
  auto add = [&all](const RunTarget& t) {
    for (const auto& a : all)
      if (a.key == t.key) return;
    all.push_back(t);
  };
  for (const auto& t : scenario_targets(scenario)) add(t);
  add(kRecovered);
  add(kSquareCompleted);
  return all;
}

std::vector<std::string> RunVerdict::failed_targets() const {
  std::vector<std::string> out;
  if (!pass && checks.empty()) out.emplace_back("summary");
  for (const auto& c : checks)
    if (!c.pass) out.emplace_back(c.target.key);
  return out;
}

RunVerdict run_verdict(const nlohmann::json& summary, std::string_view fallback_scenario) {
  RunVerdict v;
  if (!summary.is_object()) return v;
  const auto name = [&summary](const char* k) -> std::string {
    const auto it = summary.find(k);
    return it != summary.end() && it->is_string() ? it->get<std::string>() : std::string();
  };
  v.scenario = name("scenario");
  if (v.scenario.empty()) v.scenario = name("mission");
  if (v.scenario.empty()) v.scenario = fallback_scenario;
  v.pass = true;
  for (const RunTarget& t : run_targets(v.scenario)) {
    const nlohmann::json* value = find_key(summary, t.key);
    if (!value) continue;
    TargetCheck c{t, *value, passes(t, *value)};
    v.pass = v.pass && c.pass;
    v.checks.push_back(std::move(c));
  }
  return v;
}

nlohmann::json run_verdict_json(const RunVerdict& v) {
  nlohmann::json checks = nlohmann::json::array();
  for (const auto& c : v.checks)
    checks.push_back({{"key", c.target.key},
                      {"label", c.target.label},
                      {"unit", c.target.unit},
                      {"target", c.target.target},
                      {"value", c.value},
                      {"pass", c.pass}});
  return {{"scenario", v.scenario}, {"pass", v.pass}, {"failed_targets", v.failed_targets()}, {"checks", checks}};
}

}  // namespace bb
