#include "balancebot/config/config.hpp"
#include "balancebot/config/plausibility.hpp"
#include "balancebot/core/input_file.hpp"
#include "balancebot/params/yaml_text.hpp"
#include "balancebot/params/yaml_visitors.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <list>
#include <map>
#include <optional>
#include <set>
#include <sstream>

namespace bb {

namespace {

using yaml_visit::DocWriter;
using yaml_visit::Dumper;
using yaml_visit::Loader;
using yaml_visit::Reporter;
using yaml_visit::scalar_text;

bool is_psd(const Eigen::Matrix4d& q) {
  if (!q.isApprox(q.transpose(), 1e-12) && (q - q.transpose()).cwiseAbs().maxCoeff() > 1e-12) return false;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> es(q);
  return es.eigenvalues().minCoeff() >= -1e-12 * std::max(1.0, q.cwiseAbs().maxCoeff());
}

/// Rules that tie several keys together.
void check_rules(const Config& c, Reporter& rep) {
  const auto& q = c.control.lqr.q;
  if ((q - q.transpose()).cwiseAbs().maxCoeff() > 1e-12) {
    rep.add("control.lqr.q", "must be symmetric");
  } else if (!is_psd(q)) {
    rep.add("control.lqr.q", "must be positive semi-definite (an eigenvalue is negative)");
  }
  const double dt = c.control.dt_s;
  const std::pair<const char*, const PidGains*> pids[] = {
      {"control.pid.theta.tf_s", &c.control.pid.theta},
      {"control.pid.phi.tf_s", &c.control.pid.phi},
      {"control.pid.heading.tf_s", &c.control.pid.heading}};
  for (const auto& [key, g] : pids) {
    if (g->tf_s < dt / 2.0)
      rep.add(key, "must be at least dt/2 = " + short_number(dt / 2.0) + " s (the discrete derivative filter is unstable otherwise), got " +
                       short_number(g->tf_s));
  }
  const SafetyParams& sp = c.safety;
  if (sp.pickup_upright_angle_rad >= sp.pickup_lying_angle_rad)
    rep.add("safety.pickup_upright_angle_rad", "must be below safety.pickup_lying_angle_rad (" + short_number(sp.pickup_lying_angle_rad) + ")");
  if (sp.pickup_upright_angle_rad >= c.control.limits.tip_angle_rad)
    rep.add("safety.pickup_upright_angle_rad", "must be below control.limits.tip_angle_rad (" + short_number(c.control.limits.tip_angle_rad) + ")");
  if (sp.battery_min_v >= sp.battery_max_v)
    rep.add("safety.battery_min_v", "must be below safety.battery_max_v (" + short_number(sp.battery_max_v) + ")");
  if (sp.battery_low_v <= sp.battery_min_v || sp.battery_low_v >= sp.battery_max_v)
    rep.add("safety.battery_low_v", "must lie between safety.battery_min_v and safety.battery_max_v");
  if (sp.battery_stop_v <= sp.battery_min_v || sp.battery_stop_v >= sp.battery_low_v)
    rep.add("safety.battery_stop_v", "must lie between safety.battery_min_v and safety.battery_low_v");
  if (sp.motor_dead_strength >= sp.motor_weak_strength)
    rep.add("safety.motor_dead_strength", "must be below safety.motor_weak_strength (" + short_number(sp.motor_weak_strength) + ")");
  if (sp.sensor_timeout_s < dt)
    rep.add("safety.sensor_timeout_s", "must be at least one control period (" + short_number(dt) + " s)");
  const std::pair<const char*, const MotorParams*> motors[] = {{"motors.left", &c.motors.left},
                                                               {"motors.right", &c.motors.right}};
  for (const auto& [key, m] : motors) {
    if (m->motor_polarity == 0) rep.add(std::string(key) + ".motor_polarity", "must be +1 or -1, got 0");
    if (m->encoder_polarity == 0) rep.add(std::string(key) + ".encoder_polarity", "must be +1 or -1, got 0");
    if (c.robot.wheel_inertia_kgm2 > m->inertia_kgm2)
      rep.add("robot.wheel_inertia_kgm2", "must not exceed " + std::string(key) + ".inertia_kgm2 (" + short_number(m->inertia_kgm2) +
                                              "), the wheel-shaft inertia it is part of");
  }
}

/// Applies "a.b.c=value" to the tree; returns false (with an issue) when
/// malformed. `map_value` (if given) is set when the value is a map (a
/// section given whole).
bool apply_override(YAML::Node& root, const std::string& text, std::vector<ConfigIssue>& issues,
                    std::map<std::string, std::string>& overridden, bool* map_value = nullptr) {
  const auto eq = text.find('=');
  auto bad = [&](const std::string& key, const std::string& reason) {
    issues.push_back({"--set " + text, 0, 0, key, reason});
    return false;
  };
  if (eq == std::string::npos || eq == 0) return bad("", "expected key.path=value");
  const std::string key = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const auto dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (parts.back().empty()) return bad(key, "empty part in key path");
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  YAML::Node parsed;
  try {
    parsed = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    return bad(key, "value is not valid YAML: " + e.msg);
  }
  if (value.empty() || parsed.IsNull()) return bad(key, "no value given");
  if (map_value && parsed.IsMap()) *map_value = true;
  YAML::Node cur = root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node next = cur[parts[i]];
    if (!next.IsDefined() || next.IsNull()) {
      next = YAML::Node(YAML::NodeType::Map);
    } else if (!next.IsMap()) {
      return bad(key, "'" + parts[i] + "' is a value, not a section");
    }
    cur.reset(next);
  }
  cur[parts.back()] = parsed;
  overridden[key] = text;
  return true;
}

Config load_tree(YAML::Node root, const std::string& source, const std::vector<std::string>& overrides,
                 std::vector<ConfigIssue>& issues) {
  std::map<std::string, std::string> overridden;
  for (const auto& o : overrides) apply_override(root, o, issues, overridden);
  Reporter rep(source, overridden, issues);
  Config c;
  if (!root.IsMap()) {
    rep.add("", root.Mark(), root.IsDefined() && !root.IsNull() ? "expected a map of sections at the top level"
                                                                 : "the file is empty");
    return c;
  }
  Loader loader(root, rep);
  c.visit(loader);
  loader.finish();
  if (issues.empty()) check_rules(c, rep);
  return c;
}

/// YAML::Load(text), from a small per-thread cache of the texts parsed last:
/// a sweep (sweep/sweep.hpp) loads the same configuration text thousands of
/// times, and parsing it is most of a short run's cost. A text parsed now is
/// returned as parsed (with its marks: line numbers) and a clone of it is
/// cached; a cached text is returned as a clone of the cached tree (overrides
/// are applied to it), so a cached tree never changes; per thread because
/// yaml-cpp's nodes are not safe to share between threads. A clone carries no
/// marks: a cached configuration with issues of its own text is loaded again
/// from a fresh parse for their line numbers. Whether the text repeats a key
/// is kept with its tree (overrides are applied after that check).
/// A list, never a vector: erasing from a vector move-assigns the entries
/// after it, and assigning a YAML::Node assigns into the node it refers to and
/// merges the two documents' memory, so every document ever cached stayed
/// alive (180 kB per configuration file loaded, found by the `config` fuzz
/// target's memory growth; ConfigLoad.CacheKeepsNoDocumentItEvicted).
struct ParsedText {
  YAML::Node tree;
  bool repeats = false;
  bool marked = false;  ///< the tree has its marks (parsed now, not a clone)
};
ParsedText load_yaml_cached(const std::string& text) {
  struct Entry {
    std::string text;
    YAML::Node tree;
    bool repeats;
  };
  thread_local std::list<Entry> cache;  // the most recent last
  for (const Entry& e : cache)
    if (e.text == text) return {YAML::Clone(e.tree), e.repeats, false};
  YAML::Node n = YAML::Load(text);
  const bool repeats = !duplicate_keys(n).empty();
  if (cache.size() >= 4) cache.pop_front();
  cache.push_back({text, YAML::Clone(n), repeats});
  return {n, repeats, true};
}

Config load_from_text_uncached(const std::string& text, const std::string& source, const std::vector<std::string>& overrides);

/// load_from_text_uncached(), remembering the last few configurations loaded
/// on this thread: the controller's configuration of a sweep's runs is the
/// same in every run (only the plant's differs). Only accepted configurations
/// are kept; a bad one throws every time.
Config load_from_text(const std::string& text, const std::string& source, const std::vector<std::string>& overrides) {
  struct Entry {
    std::string text, source;
    std::vector<std::string> overrides;
    Config config;
  };
  thread_local std::vector<Entry> cache;  // the most recent last
  for (const Entry& e : cache)
    if (e.overrides == overrides && e.source == source && e.text == text) return e.config;
  Config c = load_from_text_uncached(text, source, overrides);
  if (cache.size() >= 4) cache.erase(cache.begin());
  cache.push_back({text, source, overrides, c});
  return c;
}

Config load_checked(const std::string& text, const std::string& source, const std::vector<std::string>& overrides);

/// The configuration of `text` alone (no overrides), from this thread's last
/// few, or nullptr when the text has issues of its own.
const Config* base_config(const std::string& text, const std::string& source) {
  struct Entry {
    std::string text, source;
    std::optional<Config> config;
  };
  thread_local std::list<Entry> cache;  // the most recent last
  for (const Entry& e : cache)
    if (e.source == source && e.text == text) return e.config ? &*e.config : nullptr;
  std::optional<Config> c;
  try {
    c = load_checked(text, source, {});
  } catch (const ConfigError&) {
  }
  if (cache.size() >= 4) cache.pop_front();
  cache.push_back({text, source, std::move(c)});
  return cache.back().config ? &*cache.back().config : nullptr;
}

/// Whether the patch's issues are the whole load's, word for word: each names
/// an override (the text's own keys are not read by the patch, so an issue
/// of theirs would lack its line), and none read from the patch tree lies at
/// a key an override passes through, unless that key is unknown: the whole
/// load refuses "a.b.c=..." through a value a.b of the text as "'b' is a
/// value", where the patch tree made a.b a section and the Loader finds a
/// section for a value. The first `parsed` issues are the overrides' own
/// (malformed, not YAML, no value), the same on either tree.
bool patch_issues_exact(const std::vector<ConfigIssue>& issues, std::size_t parsed,
                        const std::map<std::string, std::string>& overridden) {
  for (std::size_t n = 0; n < issues.size(); ++n) {
    const ConfigIssue& i = issues[n];
    if (i.source.rfind("--set ", 0) != 0) return false;
    if (n < parsed || i.reason.rfind("unknown key", 0) == 0) continue;
    for (const auto& entry : overridden)
      if (entry.first.size() > i.key.size() && entry.first.compare(0, i.key.size(), i.key) == 0 && entry.first[i.key.size()] == '.')
        return false;
  }
  return true;
}

/// The overrides applied to the loaded configuration of the text, not to its
/// tree: a tree of the overridden keys alone, read by a Loader whose keys are
/// all optional into a copy of the text's configuration, then the cross-key
/// rules. A key the overrides do not name keeps the value the text gave it,
/// and one they name is decoded from the same node the whole load would
/// read, in the same order, so the result is the whole load's: the same
/// configuration, or the same issues (thrown). Where it might not be, nullopt
/// and the whole load: a text with issues of its own, an override giving a
/// section whole (a map: the whole load drops the keys it leaves out), or
/// issues patch_issues_exact() does not vouch for. A `--set` or a fuzz input
/// then costs its own keys, not a clone and a visit of the whole tree.
std::optional<Config> load_patched(const std::string& text, const std::string& source, const std::vector<std::string>& overrides) {
  const Config* base = base_config(text, source);
  if (!base) return std::nullopt;
  YAML::Node tree(YAML::NodeType::Map);
  std::vector<ConfigIssue> issues;
  std::map<std::string, std::string> overridden;
  bool map_value = false;
  for (const auto& o : overrides) apply_override(tree, o, issues, overridden, &map_value);
  if (map_value) return std::nullopt;
  const std::size_t parsed = issues.size();
  Reporter rep(source, overridden, issues);
  Config c = *base;
  Loader loader(tree, rep, false);
  c.visit(loader);
  loader.finish();
  if (issues.empty()) check_rules(c, rep);  // on the whole patched configuration
  if (issues.empty()) return c;
  if (!patch_issues_exact(issues, parsed, overridden)) return std::nullopt;
  throw ConfigError(std::move(issues));
}

Config load_from_text_uncached(const std::string& text, const std::string& source, const std::vector<std::string>& overrides) {
  std::optional<Config> c = overrides.empty() ? std::nullopt : load_patched(text, source, overrides);
  if (!c) c = load_checked(text, source, overrides);
  send_config_warnings(*c, source, overrides);
  return *c;
}

/// The full load: the text's tree (from the cache), the overrides applied to
/// it, every key visited and checked; throws ConfigError with every issue.
Config load_checked(const std::string& text, const std::string& source, const std::vector<std::string>& overrides) {
  std::vector<ConfigIssue> issues;
  if (tab_issue(text, source, issues)) throw ConfigError(std::move(issues));
  ParsedText parsed;
  try {
    parsed = load_yaml_cached(text);
  } catch (const YAML::ParserException& e) {
    issues.push_back({source, e.mark.line + 1, e.mark.column + 1, "", "malformed YAML: " + e.msg});
    throw ConfigError(std::move(issues));
  }
  Config c;
  if (!parsed.repeats) c = load_tree(parsed.tree, source, overrides, issues);
  else if (parsed.marked) duplicate_key_issues(parsed.tree, source, issues);
  // Only an issue of the text itself needs a line number (one of a --set
  // override names the override), and only a cached tree lacks them.
  const bool lines_missing =
      !parsed.marked && (parsed.repeats || std::any_of(issues.begin(), issues.end(),
                                                       [&](const ConfigIssue& i) { return i.source == source; }));
  if (lines_missing) {
    // The messages come from the text parsed anew.
    issues.clear();
    const YAML::Node fresh = YAML::Load(text);
    duplicate_key_issues(fresh, source, issues);
    if (!issues.empty()) throw ConfigError(std::move(issues));
    c = load_tree(fresh, source, overrides, issues);
  }
  if (!issues.empty()) throw ConfigError(std::move(issues));
  return c;
}

}  // namespace

Config detail::load_config_text_whole(const std::string& yaml_text, const std::string& source_name,
                                      const std::vector<std::string>& overrides) {
  return load_checked(yaml_text, source_name, overrides);
}

Config load_config_text(const std::string& yaml_text, const std::string& source_name,
                        const std::vector<std::string>& overrides) {
  return load_from_text(yaml_text, source_name, overrides);
}

Config load_config(const std::string& path, const std::vector<std::string>& overrides) {
  if (path.empty()) {
    static const std::string seed_text = dump_config_yaml(Config{});
    return load_from_text(seed_text, "<built-in seed robot>", overrides);
  }
  const InputFile f = read_input_file(path);
  if (!f.ok()) throw ConfigError({{path, 0, 0, "", "the configuration file " + f.error}});
  return load_from_text(f.text, path, overrides);
}

Config load_plant_config(const std::string& config_path, const std::vector<std::string>& sets, const std::string& plant_path,
                         const std::vector<std::string>& plant_sets) {
  std::vector<std::string> overrides;
  if (plant_path.empty()) overrides = sets;
  const std::size_t n_inherited = overrides.size();
  overrides.insert(overrides.end(), plant_sets.begin(), plant_sets.end());
  try {
    return load_config(plant_path.empty() ? config_path : plant_path, overrides);
  } catch (const ConfigError& e) {
    std::vector<ConfigIssue> issues = e.issues();
    for (auto& i : issues) {
      for (std::size_t k = n_inherited; k < overrides.size(); ++k)
        if (i.source == "--set " + overrides[k]) i.source = "--plant-set " + overrides[k];
      if (i.source.rfind("--set ", 0) != 0 && i.source.rfind("--plant-set ", 0) != 0 && !plant_path.empty() && i.source == plant_path)
        i.source = "--plant " + i.source;
    }
    throw ConfigError(std::move(issues));
  }
}

std::string dump_config_yaml(const Config& config) {
  Dumper d;
  Config copy = config;
  copy.visit(d);
  return "# balancebot robot configuration (see docs/configuration.md)\n" + d.str();
}

std::string config_reference_markdown() {
  DocWriter w;
  Config c;
  c.visit(w);
  return w.str();
}

}  // namespace bb
