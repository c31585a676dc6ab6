#include "balancebot/core/enum_names.hpp"

#include <gtest/gtest.h>

namespace bb {
namespace {

enum class Colour { red, green, blue };
constexpr EnumNames<Colour, 3> kColours{{{{"red", Colour::red}, {"green", Colour::green}, {"blue", Colour::blue}}}};

TEST(EnumNames, BothWaysAndTheAlternatives) {
  static_assert(kColours.name(Colour::green) == "green");
  static_assert(kColours.parse("blue") == Colour::blue);
  EXPECT_FALSE(kColours.parse("Blue").has_value());
  EXPECT_FALSE(kColours.parse("").has_value());
  EXPECT_EQ(kColours.name(static_cast<Colour>(7)), "?");
  EXPECT_EQ(kColours.alternatives(), "red, green or blue");
  EXPECT_EQ(kColours.all(), (std::vector<std::string>{"red", "green", "blue"}));
}

}  // namespace
}  // namespace bb
