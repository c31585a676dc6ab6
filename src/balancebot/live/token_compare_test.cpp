// constant_time_equal: strings of different lengths are unequal even when the
// shorter is the longer's prefix padded with NUL bytes (the comparison walks the
// longer string, reading 0 past the end of the shorter one).
#include "balancebot/live/token.hpp"

#include <gtest/gtest.h>

#include <string_view>

namespace bb::live {
namespace {

TEST(TokenCompare, ALengthMismatchIsUnequalEvenWithTrailingNuls) {
  using namespace std::string_view_literals;
  EXPECT_FALSE(constant_time_equal("ab\0"sv, "ab"sv));
  EXPECT_FALSE(constant_time_equal("ab"sv, "ab\0\0"sv));
  EXPECT_FALSE(constant_time_equal(""sv, "\0"sv));
  EXPECT_TRUE(constant_time_equal("ab\0"sv, "ab\0"sv));
}

}  // namespace
}  // namespace bb::live
