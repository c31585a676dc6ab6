#include "balancebot/core/text.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

namespace bb {
namespace {

TEST(NumText, ShortestWithoutTrailingZeros) {
  EXPECT_EQ(num_text(2.0), "2");
  EXPECT_EQ(num_text(0.1), "0.1");
  EXPECT_EQ(num_text(-0.25), "-0.25");
  EXPECT_EQ(num_text(1.5e-5), "1.5e-05");
  EXPECT_EQ(num_text(123456789.0), "1.23457e+08");
  EXPECT_EQ(num_text(9.999999999999831), "10");
  EXPECT_EQ(num_text(9.999999999999831, 17), "9.9999999999998312");
  EXPECT_EQ(num_text(std::nan("")), "nan");
  EXPECT_EQ(num_text(-std::numeric_limits<double>::infinity()), "-inf");
}

TEST(FixedText, Decimals) {
  EXPECT_EQ(fixed_text(2.0, 1), "2.0");
  EXPECT_EQ(fixed_text(12.345, 0), "12");
  EXPECT_EQ(fixed_text(-0.004, 2), "-0.00");
  EXPECT_EQ(fixed_text(1e308, 1).size(), 311u);
}

TEST(FormatNumber, ShortestTextThatReadsBackAsAFloat) {
  EXPECT_EQ(format_number(2.0), "2.0");  // a YAML float, not an int
  EXPECT_EQ(format_number(0.1), "0.1");
  EXPECT_EQ(format_number(1e-05), "1e-05");
  for (double x : {0.1 + 0.2, 1.0 / 3.0, 6.02214076e23, -4.9e-324})
    EXPECT_EQ(std::strtod(format_number(x).c_str(), nullptr), x) << format_number(x);
  EXPECT_EQ(short_number(2.0), "2");
  EXPECT_EQ(short_number(0.5), "0.5");
  EXPECT_EQ(short_number(-20.0), "-20");
}

}  // namespace
}  // namespace bb
