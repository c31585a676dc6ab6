#pragma once
/// @file yaml_visitors.hpp
/// The YAML machinery behind the parameter declarations of param_visitor.hpp,
/// shared by every file format declared that way (the robot configuration,
/// config/config.cpp, and the board file, robot/board.cpp), the parameters
/// layer both build on:
///
///   Reporter   collects ConfigIssue records (file:line:col, key, reason) and
///              knows which keys came from --set
///   Loader     reads a YAML tree into a struct's visit(), checking types,
///              presence, ranges and unknown keys
///   Dumper     writes the struct as YAML, each key commented with unit and range
///   DocWriter  writes the Markdown reference table of every key
///
/// Only .cpp files include this header (it brings in yaml-cpp).

#include "balancebot/core/param_visitor.hpp"
#include "balancebot/core/suggest.hpp"
#include "balancebot/core/text.hpp"
#include "balancebot/params/issues.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace bb {

namespace yaml_visit {

using bb::short_number;

inline std::string scalar_text(const YAML::Node& n) {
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
inline bool overflows_double(const std::string& text) {
  if (text.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && errno == ERANGE && std::isinf(v);
}

/// Reads a YAML tree into a declared struct, checking types, presence, ranges and unknown keys.
class Loader {
 public:
  /// `required` false: every key and section optional, the keys absent from
  /// `root` left as they are (a patch of a few keys onto a loaded struct).
  Loader(const YAML::Node& root, Reporter& rep, bool required = true) : rep_(rep) {
    frames_.push_back(frame(root, "", required));
  }

  void num(const char* key, double& x, const char*, Range r, const char*) {
    YAML::Node n = child(key);
    if (!n) return;
    double v = 0.0;
    const bool boolean = n.IsScalar() && is_bool_text(n);
    if (n.IsScalar() && !boolean && overflows_double(n.Scalar())) {
      rep_.add(path(key), n.Mark(), "must be a finite number (out of the range of a double), got " + scalar_text(n));
      return;
    }
    if (!n.IsScalar() || boolean || !YAML::convert<double>::decode(n, v)) {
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
    frames_.push_back(frame(n, path(key), required));
    s.visit(*this);
    finish_frame();
    frames_.pop_back();
  }

  /// Unknown keys at the top level; call after the struct's visit().
  void finish() { finish_frame(); }

 private:
  struct Frame {
    YAML::Node node;
    std::string path;
    bool required;
    std::set<std::string> seen;
    /// The map's values by key, the first of a repeated key (as node[key]
    /// finds it). node[key] compares the key with each of the map's keys in
    /// turn, converting each to a std::string: for a section of k keys, k^2/2
    /// conversions, most of the loading time of a configuration.
    std::map<std::string, YAML::Node, std::less<>> values;
  };
  static Frame frame(const YAML::Node& node, std::string path, bool required) {
    Frame f{node, std::move(path), required, {}, {}};
    if (node.IsMap())
      for (auto it = node.begin(); it != node.end(); ++it)
        if (it->first.IsScalar()) f.values.emplace(it->first.Scalar(), it->second);
    return f;
  }

  /// A scalar YAML reads as a boolean (true, no, On...): not a number, though
  /// a double's decoding may take it. Decoded from the node itself, not from a
  /// new node made of its text (an allocation of a YAML document per number).
  static bool is_bool_text(const YAML::Node& n) {
    bool b = false;
    return YAML::convert<bool>::decode(n, b);
  }

  std::string path(const char* key) const {
    return frames_.back().path.empty() ? std::string(key) : frames_.back().path + "." + key;
  }

  YAML::Node child(const char* key) { return child(key, frames_.back().required); }
  YAML::Node child(const char* key, bool required) {
    Frame& f = frames_.back();
    f.seen.insert(key);
    const YAML::Node& parent = f.node;
    const auto found = f.values.find(std::string_view(key));
    YAML::Node n = found == f.values.end() ? YAML::Node(YAML::NodeType::Undefined) : found->second;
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
        const std::vector<std::string> known(f.seen.begin(), f.seen.end());
        rep_.add(full, it->first.Mark(),
                 "unknown key" + std::string(f.path.empty() ? "" : " in section " + f.path) + did_you_mean(k, known));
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
}  // namespace yaml_visit
}  // namespace bb
