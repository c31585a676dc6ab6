#include "balancebot/core/field_error.hpp"

#include <gtest/gtest.h>

#include <string>

namespace bb {
namespace {

std::string flag(std::string_view f) { return f == "side_m" ? "--side" : "--" + std::string(f); }

TEST(FieldError, FieldsAreTheLibrarysNamesInWhatAndTheFrontEndsInText) {
  const FieldError e("{side_m} 20: must be at most 10 m (give {laps} too)");
  EXPECT_STREQ(e.what(), "side_m 20: must be at most 10 m (give laps too)");
  EXPECT_EQ(e.text(flag), "--side 20: must be at most 10 m (give --laps too)");
}

TEST(FieldError, AUsersBracesAreNeverReadAsAField) {
  const std::string user = "a{side_m}b}{";
  const FieldError e("{direction} '" + field_literal(user) + "': must be ccw or cw");
  EXPECT_EQ(e.text(flag), "--direction 'a{side_m}b}{': must be ccw or cw");
  EXPECT_STREQ(e.what(), "direction 'a{side_m}b}{': must be ccw or cw");
}

TEST(FieldError, ABraceThatNamesNoFieldStaysAsItIs) {
  EXPECT_EQ(render_field_text("{} {Side} {side-m} {x", flag), "{} {Side} {side-m} {x");
  EXPECT_EQ(render_field_text("{{laps}}", flag), "{laps}");  // doubled: literal braces
  EXPECT_EQ(render_field_text("end {", flag), "end {");
}

}  // namespace
}  // namespace bb
