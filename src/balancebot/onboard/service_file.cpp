#include "balancebot/onboard/service_file.hpp"

#include "balancebot/core/input_file.hpp"
#include "balancebot/params/yaml_text.hpp"
#include "balancebot/params/yaml_visitors.hpp"

#include <algorithm>
#include <filesystem>

namespace bb {

using yaml_visit::Loader;
using yaml_visit::Reporter;

namespace {

/// `missions`: a non-empty list of distinct names from service_missions().
void read_missions(const YAML::Node& n, Reporter& rep, ServiceFile& s) {
  const auto& known = service_missions();
  if (!n.IsSequence() || n.size() == 0) {
    rep.add("missions", n.Mark(), "expected a list of one or more of balance, square, rc, got " + yaml_visit::scalar_text(n));
    return;
  }
  std::vector<std::string> out;
  for (const YAML::Node& item : n) {
    const std::string name = item.IsScalar() ? item.Scalar() : "";
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      rep.add("missions", item.Mark(), "must be balance, square or rc, got " + yaml_visit::scalar_text(item) + did_you_mean(name, known));
      return;
    }
    if (std::find(out.begin(), out.end(), name) != out.end()) {
      rep.add("missions", item.Mark(), "names " + name + " twice; give each mission once");
      return;
    }
    out.push_back(name);
  }
  s.missions = out;
}

/// The rules past each key's own: a configuration is named, and no path is empty.
void check_rules(const YAML::Node& root, bool has_config, const ServiceFile& s, Reporter& rep) {
  if (!has_config) rep.add("config", root.Mark(), "missing key (required): the robot configuration file, e.g. /etc/balancebot/robot.yaml");
  for (const auto& [key, value] : {std::pair<const char*, const std::string*>{"config", &s.config}, {"board", &s.board}, {"runs_dir", &s.runs_dir}})
    if (root[key] && value->empty()) rep.add(key, "must not be empty");
}

}  // namespace

const std::vector<std::string>& service_missions() {
  static const std::vector<std::string> m{"balance", "square", "rc"};
  return m;
}

const char* to_string(ServiceDirection d) { return d == ServiceDirection::cw ? "cw" : "ccw"; }

ServiceFile parse_service_file(const std::string& text, const std::string& source) {
  YAML::Node root = load_yaml_map_or_throw<ServiceFileError>(text, source, "keys");
  std::vector<ConfigIssue> issues;
  Reporter rep(source, {}, issues);
  ServiceFile s;
  const bool has_config = static_cast<bool>(root["config"]);
  if (const YAML::Node m = root["missions"]) {
    read_missions(m, rep, s);
    root.remove("missions");  // read: not an unknown key for the Loader
  }
  Loader loader(root, rep, false);
  s.visit(loader);
  loader.finish();
  check_rules(root, has_config, s, rep);
  if (!issues.empty()) throw ServiceFileError(std::move(issues));
  return s;
}

ServiceFile load_service_file(const std::string& path) {
  const InputFile f = read_input_file(path);
  if (!f.ok()) throw ServiceFileError({{path, 0, 0, "", "the service file " + f.error}});
  ServiceFile s = parse_service_file(f.text, path);
  // Relative paths are the service file's neighbours, wherever it is started from.
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  auto resolve = [&dir](std::string& p) {
    if (!p.empty() && std::filesystem::path(p).is_relative()) p = (dir / p).lexically_normal().string();
  };
  resolve(s.config);
  resolve(s.runs_dir);
  resolve(s.rc_calibration);
  if (s.board.find('/') != std::string::npos || s.board.ends_with(".yaml") || s.board.ends_with(".yml")) resolve(s.board);
  return s;
}

}  // namespace bb
