#include "balancebot/core/suggest.hpp"

#include <gtest/gtest.h>

namespace bb {
namespace {

TEST(EditDistance, CountsInsertionsDeletionsAndSubstitutions) {
  EXPECT_EQ(edit_distance("", ""), 0u);
  EXPECT_EQ(edit_distance("abc", ""), 3u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);  // the textbook pair
  EXPECT_EQ(edit_distance("desgin", "design"), 2u);   // a transposition is two edits
  EXPECT_EQ(edit_distance("blance", "balance"), 1u);
  EXPECT_EQ(edit_distance("flaw", "lawn"), 2u);
}

TEST(ClosestMatch, SuggestsLikelyMisspellingsOnly) {
  const std::vector<std::string> cmds = {"board", "config", "design", "report", "run", "sim"};
  EXPECT_EQ(closest_match("desgin", cmds), "design");
  EXPECT_EQ(closest_match("confg", cmds), "config");
  EXPECT_EQ(closest_match("rn", cmds), "run");
  EXPECT_EQ(closest_match("xyzzy", cmds), std::nullopt);
  EXPECT_EQ(closest_match("", cmds), std::nullopt);
  // A unique prefix is a match; an ambiguous one is not.
  EXPECT_EQ(closest_match("--dur", {"--duration", "--duty"}), "--duration");
  EXPECT_EQ(closest_match("re", {"report", "reset"}), std::nullopt);
  EXPECT_EQ(did_you_mean("blance", {"balance", "fall"}), "; did you mean 'balance'?");
  EXPECT_EQ(did_you_mean("qqq", {"balance", "fall"}), "");
}

}  // namespace
}  // namespace bb
