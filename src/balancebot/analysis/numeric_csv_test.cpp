#include "balancebot/analysis/numeric_csv.hpp"
#include "balancebot/core/test_thrown.hpp"
#include "balancebot/core/test_temp_dir.hpp"

#include <gtest/gtest.h>

#include <string>

namespace bb {
namespace {

std::string error_of(const std::string& text) {
  return what_thrown<MeasurementError>([&] { (void)parse_numeric_csv(text, "bench.csv", {"t", "duty"}); });
}

TEST(NumericCsv, AColumnGivenTwiceIsRefusedNamingBoth) {
  EXPECT_EQ(error_of("# bench\nt,duty,speed,duty\n0,0.1,0,0.2\n"),
            "bench.csv:2: column 'duty' appears twice in the header (columns 2 and 4)");
}

TEST(NumericCsv, UniqueColumnsAreRead) {
  const NumericColumns c = parse_numeric_csv("t,duty\n0,0.5\n0.01,0.25\n", "bench.csv", {"t", "duty"});
  ASSERT_EQ(c.rows(), 2u);
  EXPECT_DOUBLE_EQ(c.col("duty")[1], 0.25);
}

TEST(NumericCsv, ADirectoryGivenAsTheLogIsNamedAsADirectory) {
  try {
    (void)read_numeric_csv(test_temp_dir(), {"t"});
    FAIL() << "accepted";
  } catch (const MeasurementError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory, not a file"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace bb
