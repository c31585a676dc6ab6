#include "balancebot/params/yaml_text.hpp"

#include <gtest/gtest.h>

namespace bb {
namespace {

TEST(YamlText, DuplicateKeysAreFoundInNestedMapsAndListItems) {
  const YAML::Node root = YAML::Load("a:\n  b: 1\n  c: 2\n  b: 3\nl:\n  - {x: 1, x: 2}\n  - {x: 1}\n");
  const auto d = duplicate_keys(root);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0].key, "a.b");
  EXPECT_EQ(d[0].first.line, 1);
  EXPECT_EQ(d[0].again.line, 3);
  EXPECT_EQ(d[1].key, "l[0].x");
}

TEST(YamlText, UniqueKeysGiveNoIssue) {
  std::vector<ConfigIssue> issues;
  duplicate_key_issues(YAML::Load("a: 1\nb: {a: 2}\n"), "f.yaml", issues);
  EXPECT_TRUE(issues.empty());
}

TEST(YamlText, OnlyATabInTheIndentationCounts) {
  EXPECT_EQ(tab_in_indentation("a:\n  b: 1\n").line, 0);
  EXPECT_EQ(tab_in_indentation("a: \"x\ty\"\n").line, 0);  // inside a value: allowed
  const TextPlace p = tab_in_indentation("a:\n  b: 1\n  \tc: 2\n");
  EXPECT_EQ(p.line, 3);
  EXPECT_EQ(p.column, 3);
}

}  // namespace
}  // namespace bb
