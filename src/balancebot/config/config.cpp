#include "balancebot/config/config.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>

#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace bb {

std::string format_number(double x);  // shortest text that reads back as x

std::string format_number(double x) {
  std::array<char, 64> buf{};
  auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), x);
  std::string s(buf.data(), end);
  if (ec != std::errc{}) return "nan";
  // Keep it a YAML float, not an int, so the type reads back the same.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

namespace {
std::string short_number(double x) {
  std::string s = format_number(x);
  if (s.size() > 2 && s.compare(s.size() - 2, 2, ".0") == 0) s.resize(s.size() - 2);
  return s;
}
}  // namespace

std::string Range::describe() const {
  const bool has_lo = std::isfinite(lo);
  const bool has_hi = std::isfinite(hi);
  if (!has_lo && !has_hi) return "any finite value";
  if (has_lo && !has_hi) return std::string(lo_closed ? ">= " : "> ") + short_number(lo);
  if (!has_lo && has_hi) return std::string(hi_closed ? "<= " : "< ") + short_number(hi);
  return std::string("in ") + (lo_closed ? "[" : "(") + short_number(lo) + ", " + short_number(hi) +
         (hi_closed ? "]" : ")");
}

std::string ConfigIssue::str() const {
  std::ostringstream os;
  os << source;
  if (line > 0) os << ':' << line << ':' << column;
  os << ": ";
  if (!key.empty()) os << key << ": ";
  os << reason;
  return os.str();
}

namespace {

std::string join_issues(const std::vector<ConfigIssue>& issues) {
  std::string out = "invalid configuration:";
  for (const auto& i : issues) out += "\n  " + i.str();
  return out;
}

std::string scalar_text(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  return "nothing";
}

/// Collects issues and knows where each key came from.
class Reporter {
 public:
  Reporter(std::string source, std::map<std::string, std::string> overridden, std::vector<ConfigIssue>& out)
      : source_(std::move(source)), overridden_(std::move(overridden)), out_(out) {}

  void add(const std::string& key, const YAML::Mark& mark, const std::string& reason) {
    ConfigIssue issue;
    issue.key = key;
    issue.reason = reason;
    if (const auto* set = override_for(key)) {
      issue.source = "--set " + *set;
    } else {
      issue.source = source_;
      if (mark.line >= 0) {
        issue.line = mark.line + 1;
        issue.column = mark.column + 1;
      }
    }
    out_.push_back(std::move(issue));
  }
  /// Remembers where `key` was read so later cross-key rules can point at it.
  void remember(const std::string& key, const YAML::Mark& mark) { marks_[key] = mark; }
  void add(const std::string& key, const std::string& reason) {
    auto it = marks_.find(key);
    add(key, it == marks_.end() ? YAML::Mark::null_mark() : it->second, reason);
  }

 private:
  const std::string* override_for(const std::string& key) const {
    // The key itself or a section above it was given with --set.
    for (const auto& [k, text] : overridden_) {
      if (key == k || (key.size() > k.size() && key.compare(0, k.size(), k) == 0 && key[k.size()] == '.') ||
          (k.size() > key.size() && k.compare(0, key.size(), key) == 0 && k[key.size()] == '.'))
        return &text;
    }
    return nullptr;
  }
  std::string source_;
  std::map<std::string, std::string> overridden_;
  std::vector<ConfigIssue>& out_;
  std::map<std::string, YAML::Mark> marks_;
};

/// True for a numeric literal too large for a double (e.g. 1e400), which YAML decoding rejects
/// as "not a number" although it is one.
bool overflows_double(const std::string& text) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && errno == ERANGE && std::isinf(v);
}

/// Reads a YAML tree into a Config, checking types, presence, ranges and unknown keys.
class Loader {
 public:
  Loader(const YAML::Node& root, Reporter& rep) : rep_(rep) { frames_.push_back({root, "", true, {}}); }

  void num(const char* key, double& x, const char*, Range r, const char*) {
    YAML::Node n = child(key);
    if (!n) return;
    double v = 0.0;
    if (n.IsScalar() && !is_bool_text(n.Scalar()) && overflows_double(n.Scalar())) {
      rep_.add(path(key), n.Mark(), "must be a finite number (out of the range of a double), got " + scalar_text(n));
      return;
    }
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || is_bool_text(n.Scalar())) {
      rep_.add(path(key), n.Mark(), "expected a number, got " + scalar_text(n));
      return;
    }
    if (!std::isfinite(v)) {
      rep_.add(path(key), n.Mark(), "must be a finite number, got " + scalar_text(n));
      return;
    }
    if (!r.contains(v)) {
      rep_.add(path(key), n.Mark(), "must be " + r.describe() + ", got " + short_number(v));
      return;
    }
    x = v;
  }

  void integer(const char* key, int& x, const char*, Range r, const char*) {
    YAML::Node n = child(key);
    if (!n) return;
    int v = 0;
    if (!n.IsScalar() || !YAML::convert<int>::decode(n, v)) {
      rep_.add(path(key), n.Mark(), "expected an integer, got " + scalar_text(n));
      return;
    }
    if (!r.contains(v)) {
      rep_.add(path(key), n.Mark(), "must be " + r.describe() + ", got " + std::to_string(v));
      return;
    }
    x = v;
  }

  void flag(const char* key, bool& x, const char*) {
    YAML::Node n = child(key);
    if (!n) return;
    bool v = false;
    if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v)) {
      rep_.add(path(key), n.Mark(), "expected true or false, got " + scalar_text(n));
      return;
    }
    x = v;
  }

  void text(const char* key, std::string& x, const char*) {
    YAML::Node n = child(key);
    if (!n) return;
    if (!n.IsScalar()) {
      rep_.add(path(key), n.Mark(), "expected text, got " + scalar_text(n));
      return;
    }
    x = n.Scalar();
  }

  template <class E>
  void choice(const char* key, E& x, ChoiceList<E> choices, const char*) {
    YAML::Node n = child(key);
    if (!n) return;
    std::string names;
    for (const auto& [name, value] : choices) {
      if (n.IsScalar() && n.Scalar() == name) {
        x = value;
        return;
      }
      names += (names.empty() ? "" : ", ") + std::string(name);
    }
    rep_.add(path(key), n.Mark(), "must be one of " + names + ", got " + scalar_text(n));
  }

  template <int N>
  void matrix(const char* key, Eigen::Matrix<double, N, N>& m, const char*, const char*) {
    YAML::Node n = child(key);
    if (!n) return;
    const std::string want = "expected a list of " + std::to_string(N) + " numbers (the diagonal) or " +
                             std::to_string(N) + " rows of " + std::to_string(N) + " numbers";
    if (!n.IsSequence() || n.size() != static_cast<std::size_t>(N)) {
      rep_.add(path(key), n.Mark(), want + ", got " + (n.IsSequence() ? std::to_string(n.size()) + " items" : scalar_text(n)));
      return;
    }
    Eigen::Matrix<double, N, N> out = Eigen::Matrix<double, N, N>::Zero();
    const bool rows = n[0].IsSequence();
    for (int i = 0; i < N; ++i) {
      const YAML::Node row = n[static_cast<std::size_t>(i)];
      for (int j = 0; j < N; ++j) {
        if (!rows && j != i) continue;
        const YAML::Node cell = rows ? (row.IsSequence() && row.size() == static_cast<std::size_t>(N)
                                            ? row[static_cast<std::size_t>(j)]
                                            : YAML::Node())
                                     : row;
        double v = 0.0;
        if (!cell.IsDefined() || !cell.IsScalar() || !YAML::convert<double>::decode(cell, v)) {
          rep_.add(path(key), row.Mark(), want);
          return;
        }
        if (!std::isfinite(v)) {
          rep_.add(path(key), cell.Mark(), "must hold finite numbers, got " + scalar_text(cell));
          return;
        }
        out(i, j) = v;
      }
    }
    rep_.remember(path(key), n.Mark());
    m = out;
  }

  template <class S>
  void section(const char* key, S& s, const char*, Presence presence = Presence::required) {
    const bool required = frames_.back().required && presence == Presence::required;
    YAML::Node n = child(key, required);
    if (!n) return;
    if (!n.IsMap()) {
      rep_.add(path(key), n.Mark(), "expected a section (a map of keys), got " + scalar_text(n));
      return;
    }
    frames_.push_back({n, path(key), required, {}});
    s.visit(*this);
    finish_frame();
    frames_.pop_back();
  }

  /// Unknown keys at the top level; call after Config::visit.
  void finish() { finish_frame(); }

 private:
  struct Frame {
    YAML::Node node;
    std::string path;
    bool required;
    std::set<std::string> seen;
  };

  static bool is_bool_text(const std::string& s) {
    bool b = false;
    return YAML::convert<bool>::decode(YAML::Node(s), b);
  }

  std::string path(const char* key) const {
    return frames_.back().path.empty() ? std::string(key) : frames_.back().path + "." + key;
  }

  YAML::Node child(const char* key) { return child(key, frames_.back().required); }
  YAML::Node child(const char* key, bool required) {
    Frame& f = frames_.back();
    f.seen.insert(key);
    const YAML::Node& parent = f.node;
    YAML::Node n = parent[key];
    if (!n.IsDefined() || n.IsNull()) {
      if (n.IsDefined() && n.IsNull()) {
        rep_.add(path(key), n.Mark(), "has no value");
      } else if (required) {
        rep_.add(path(key), parent.Mark(), "missing key (required" +
                                             std::string(f.path.empty() ? "" : " in section " + f.path) + ")");
      }
      return YAML::Node(YAML::NodeType::Undefined);
    }
    rep_.remember(path(key), n.Mark());
    return n;
  }

  void finish_frame() {
    const Frame& f = frames_.back();
    for (auto it = f.node.begin(); it != f.node.end(); ++it) {
      const std::string k = it->first.IsScalar() ? it->first.Scalar() : "?";
      if (!f.seen.count(k)) {
        const std::string full = f.path.empty() ? k : f.path + "." + k;
        rep_.add(full, it->first.Mark(), "unknown key" + std::string(f.path.empty() ? "" : " in section " + f.path));
      }
    }
  }

  Reporter& rep_;
  std::vector<Frame> frames_;
};

/// Writes the YAML file: comment with meaning, unit and range above each key.
class Dumper {
 public:
  void num(const char* key, const double& x, const char* unit, Range r, const char* doc) {
    comment(doc, unit, r.describe());
    line(key, format_number(x));
  }
  void integer(const char* key, const int& x, const char* unit, Range r, const char* doc) {
    comment(doc, unit, "integer " + r.describe());
    line(key, std::to_string(x));
  }
  void flag(const char* key, const bool& x, const char* doc) {
    comment(doc, "", "true or false");
    line(key, x ? "true" : "false");
  }
  void text(const char* key, const std::string& x, const char* doc) {
    comment(doc, "", "text");
    line(key, YAML::Dump(YAML::Node(x)));
  }
  template <class E>
  void choice(const char* key, const E& x, ChoiceList<E> choices, const char* doc) {
    std::string names, current;
    for (const auto& [name, value] : choices) {
      names += (names.empty() ? "" : " | ") + std::string(name);
      if (value == x) current = name;
    }
    comment(doc, "", names);
    line(key, current);
  }
  template <int N>
  void matrix(const char* key, const Eigen::Matrix<double, N, N>& m, const char* unit, const char* doc) {
    comment(doc, unit, "");
    const bool diagonal = m.isApprox(Eigen::Matrix<double, N, N>(m.diagonal().asDiagonal()), 0.0);
    std::string v = "[";
    if (diagonal) {
      for (int i = 0; i < N; ++i) v += (i ? ", " : "") + format_number(m(i, i));
    } else {
      for (int i = 0; i < N; ++i) {
        v += i ? ", [" : "[";
        for (int j = 0; j < N; ++j) v += (j ? ", " : "") + format_number(m(i, j));
        v += "]";
      }
    }
    line(key, v + "]");
  }
  template <class S>
  void section(const char* key, S& s, const char* doc, Presence presence = Presence::required) {
    if (!out_.empty() && depth_ == 0) out_ += "\n";
    comment(doc, "", presence == Presence::optional ? "optional section: keys left out keep these defaults" : "");
    out_ += indent() + key + ":\n";
    ++depth_;
    s.visit(*this);
    --depth_;
  }
  std::string str() const { return out_; }

 private:
  std::string indent() const { return std::string(static_cast<std::size_t>(2 * depth_), ' '); }
  void comment(const char* doc, const std::string& unit, const std::string& range) {
    std::string c = indent() + "# " + doc;
    if (!unit.empty()) c += " [" + unit + "]";
    if (!range.empty()) c += " (" + range + ")";
    out_ += c + "\n";
  }
  void line(const char* key, const std::string& value) { out_ += indent() + key + ": " + value + "\n"; }
  std::string out_;
  int depth_ = 0;
};

/// Markdown reference table rows.
class DocWriter {
 public:
  void num(const char* key, const double& x, const char* unit, Range r, const char* doc) {
    row(key, unit, r.describe(), format_number(x), doc);
  }
  void integer(const char* key, const int& x, const char* unit, Range r, const char* doc) {
    row(key, unit, "integer " + r.describe(), std::to_string(x), doc);
  }
  void flag(const char* key, const bool& x, const char* doc) { row(key, "", "true, false", x ? "true" : "false", doc); }
  void text(const char* key, const std::string& x, const char* doc) { row(key, "", "text", "`" + x + "`", doc); }
  template <class E>
  void choice(const char* key, const E& x, ChoiceList<E> choices, const char* doc) {
    std::string names, current;
    for (const auto& [name, value] : choices) {
      names += (names.empty() ? "" : ", ") + std::string("`") + name + "`";
      if (value == x) current = name;
    }
    row(key, "", names, "`" + current + "`", doc);
  }
  template <int N>
  void matrix(const char* key, const Eigen::Matrix<double, N, N>& m, const char* unit, const char* doc) {
    Dumper d;
    d.matrix(key, m, unit, doc);
    const std::string text = d.str();
    const auto pos = text.rfind(": ");
    row(key, unit, std::to_string(N) + "x" + std::to_string(N) + " or diagonal list", "`" + text.substr(pos + 2, text.size() - pos - 3) + "`", doc);
  }
  template <class S>
  void section(const char* key, S& s, const char* doc, Presence presence = Presence::required) {
    const std::string saved = prefix_;
    prefix_ += std::string(key) + ".";
    if (std::count(prefix_.begin(), prefix_.end(), '.') == 1) {
      out_ += "\n### `" + std::string(key) + "`" + (presence == Presence::optional ? " (optional)" : "") + "\n\n" + doc +
              "\n\n| key | unit | valid | default | meaning |\n|---|---|---|---|---|\n";
    }
    s.visit(*this);
    prefix_ = saved;
  }
  std::string str() const { return out_; }

 private:
  void row(const char* key, const std::string& unit, const std::string& valid, const std::string& def, const char* doc) {
    out_ += "| `" + prefix_ + key + "` | " + (unit.empty() ? "-" : unit) + " | " + valid + " | " + def + " | " + doc + " |\n";
  }
  std::string prefix_;
  std::string out_;
};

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
  if (sp.sensor_timeout_s < dt)
    rep.add("safety.sensor_timeout_s", "must be at least one control period (" + short_number(dt) + " s)");
  const std::pair<const char*, const MotorParams*> motors[] = {{"motors.left", &c.motors.left},
                                                               {"motors.right", &c.motors.right}};
  for (const auto& [key, m] : motors) {
    if (m->motor_polarity == 0) rep.add(std::string(key) + ".motor_polarity", "must be +1 or -1, got 0");
    if (m->encoder_polarity == 0) rep.add(std::string(key) + ".encoder_polarity", "must be +1 or -1, got 0");
  }
}

/// Applies "a.b.c=value" to the tree; returns false (with an issue) when malformed.
bool apply_override(YAML::Node& root, const std::string& text, std::vector<ConfigIssue>& issues,
                    std::map<std::string, std::string>& overridden) {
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

Config load_from_text(const std::string& text, const std::string& source, const std::vector<std::string>& overrides) {
  std::vector<ConfigIssue> issues;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    issues.push_back({source, e.mark.line + 1, e.mark.column + 1, "", "malformed YAML: " + e.msg});
    throw ConfigError(std::move(issues));
  }
  Config c = load_tree(root, source, overrides, issues);
  if (!issues.empty()) throw ConfigError(std::move(issues));
  return c;
}

}  // namespace

ConfigError::ConfigError(std::vector<ConfigIssue> issues)
    : std::runtime_error(join_issues(issues)), issues_(std::move(issues)) {}

Config load_config_text(const std::string& yaml_text, const std::string& source_name,
                        const std::vector<std::string>& overrides) {
  return load_from_text(yaml_text, source_name, overrides);
}

Config load_config(const std::string& path, const std::vector<std::string>& overrides) {
  if (path.empty()) return load_from_text(dump_config_yaml(Config{}), "<built-in seed robot>", overrides);
  std::ifstream in(path);
  if (!in) {
    const int err = errno;
    throw ConfigError({{path, 0, 0, "", std::string("cannot open the configuration file: ") + std::strerror(err)}});
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return load_from_text(ss.str(), path, overrides);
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
