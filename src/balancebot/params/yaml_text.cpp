#include "balancebot/params/yaml_text.hpp"

#include <map>

namespace bb {

namespace {

void walk(const YAML::Node& n, const std::string& path, std::vector<DuplicateKey>& out) {
  if (n.IsMap()) {
    std::map<std::string, YAML::Mark> seen;
    for (auto it = n.begin(); it != n.end(); ++it) {
      const std::string k = it->first.IsScalar() ? it->first.Scalar() : "?";
      const std::string full = path.empty() ? k : path + "." + k;
      const auto [at, fresh] = seen.emplace(k, it->first.Mark());
      if (!fresh) out.push_back({full, it->first.Mark(), at->second});
      walk(it->second, full, out);
    }
  } else if (n.IsSequence()) {
    for (std::size_t i = 0; i < n.size(); ++i) walk(n[i], path + "[" + std::to_string(i) + "]", out);
  }
}

}  // namespace

std::vector<DuplicateKey> duplicate_keys(const YAML::Node& root) {
  std::vector<DuplicateKey> out;
  walk(root, "", out);
  return out;
}

TextPlace tab_in_indentation(const std::string& text) {
  int line = 1;
  int column = 1;
  bool indent = true;
  for (const char c : text) {
    if (c == '\n') {
      ++line;
      column = 1;
      indent = true;
      continue;
    }
    if (indent && c == '\t') return {line, column};
    if (c != ' ') indent = false;
    ++column;
  }
  return {};
}

bool tab_issue(const std::string& text, const std::string& source, std::vector<ConfigIssue>& out) {
  const TextPlace p = tab_in_indentation(text);
  if (p.line == 0) return false;
  out.push_back({source, p.line, p.column, "", "a tab in the indentation (YAML indents with spaces only)"});
  return true;
}

void duplicate_key_issues(const YAML::Node& root, const std::string& source, std::vector<ConfigIssue>& out) {
  for (const DuplicateKey& d : duplicate_keys(root))
    out.push_back({source, d.again.line + 1, d.again.column + 1, d.key,
                   "given twice (first at line " + std::to_string(d.first.line + 1) + "); give each key once"});
}

YAML::Node load_yaml_map(const std::string& text, const std::string& source, const std::string& top, std::vector<ConfigIssue>& out) {
  const std::size_t before = out.size();
  if (tab_issue(text, source, out)) return YAML::Node(YAML::NodeType::Undefined);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    out.push_back({source, e.mark.line + 1, e.mark.column + 1, "", "malformed YAML: " + e.msg});
    return YAML::Node(YAML::NodeType::Undefined);
  }
  duplicate_key_issues(root, source, out);
  if (out.size() > before) return YAML::Node(YAML::NodeType::Undefined);
  if (!root.IsMap()) {
    ConfigIssue i{source, 0, 0, "", root.IsDefined() && !root.IsNull() ? "expected a map of " + top + " at the top level" : "the file is empty"};
    if (root.Mark().line >= 0) {
      i.line = root.Mark().line + 1;
      i.column = root.Mark().column + 1;
    }
    out.push_back(std::move(i));
    return YAML::Node(YAML::NodeType::Undefined);
  }
  return root;
}

}  // namespace bb
