#pragma once
/// @file yaml_text.hpp
/// What yaml-cpp lets pass or names badly, checked for every YAML input (the
/// configuration, the board file, the RC calibration, waypoint lists):
///   - a key given twice in one map: yaml-cpp keeps the first value without a
///     word, so an edit lower in the file silently did nothing;
///   - a tab in a line's indentation, which YAML forbids and yaml-cpp reports
///     only as "illegal map value" somewhere on the line.

#include "balancebot/params/issues.hpp"

#include <yaml-cpp/yaml.h>

#include <string>
#include <utility>
#include <vector>

namespace bb {

/// A key that a map gives twice.
struct DuplicateKey {
  std::string key;       ///< dotted path from the root, list items as [i]
  YAML::Mark again;      ///< the second occurrence
  YAML::Mark first;      ///< the first
};

/// Every key given more than once in one map of the tree (each repeat once).
std::vector<DuplicateKey> duplicate_keys(const YAML::Node& root);

/// The 1-based line and column of the first tab in a line's indentation
/// (before its first other character), or {0, 0}.
struct TextPlace {
  int line = 0;
  int column = 0;
};
TextPlace tab_in_indentation(const std::string& text);

/// The issue for a tab in the indentation of `text`, if there is one:
/// "a tab in the indentation (YAML indents with spaces only)".
bool tab_issue(const std::string& text, const std::string& source, std::vector<ConfigIssue>& out);

/// One issue per duplicate key of `root` (parsed with marks): at the second
/// occurrence, "given twice (first at line L); give each key once".
void duplicate_key_issues(const YAML::Node& root, const std::string& source, std::vector<ConfigIssue>& out);

/// A YAML file's text checked as the board and service readers take it: no
/// tab in the indentation, well-formed YAML, no key given twice, a map at the
/// top (`top` names what it holds: "sections", "keys"). Returns the root, or
/// an undefined node with the issues (file, line, column) added to `out`.
YAML::Node load_yaml_map(const std::string& text, const std::string& source, const std::string& top, std::vector<ConfigIssue>& out);

/// load_yaml_map, throwing `Error(issues)` (an IssuesError) if there are any.
template <class Error>
YAML::Node load_yaml_map_or_throw(const std::string& text, const std::string& source, const std::string& top) {
  std::vector<ConfigIssue> issues;
  YAML::Node root = load_yaml_map(text, source, top, issues);
  if (!issues.empty()) throw Error(std::move(issues));
  return root;
}

}  // namespace bb
