// bisect: the root of an analytic function to its tolerance, the absolute and
// the relative stopping width, and the iteration bound.
#include "balancebot/core/bisect.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace bb {
namespace {

TEST(Bisect, FindsTheRootToTheTolerance) {
  int calls = 0;
  const double r = bisect(0.0, 2.0, [&](double x) { return ++calls, x * x - 2.0; }, {1e-12, 0.0, 200});
  EXPECT_NEAR(r, std::sqrt(2.0), 1e-12);
  EXPECT_LE(calls, 1 + 42);  // 2 / 2^41 < 1e-12: 41 halvings and f(a)
  // Decreasing through zero as well.
  EXPECT_NEAR(bisect(0.0, 3.0, [](double x) { return std::cos(x); }, {1e-13, 0.0, 200}), std::acos(0.0), 1e-12);
}

TEST(Bisect, RelativeWidthAndIterationBound) {
  // rel_tol 1e-6 of b ~ 1e6: width 1 at the end.
  const double r = bisect(0.0, 2e6, [](double x) { return x - 1234567.25; }, {0.0, 1e-6, 200});
  EXPECT_NEAR(r, 1234567.25, 1.0);
  EXPECT_GT(std::abs(r - 1234567.25), 1e-6);  // it stopped at the relative width, not at the root
  // Two halvings only: [0, 8] -> [0, 4] -> [2, 4], middle 3.
  EXPECT_EQ(bisect(0.0, 8.0, [](double x) { return x - 2.5; }, {0.0, 0.0, 2}), 3.0);
}

}  // namespace
}  // namespace bb
