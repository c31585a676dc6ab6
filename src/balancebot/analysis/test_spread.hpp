#pragma once
/// @file test_spread.hpp
/// Tests only: the scatter of estimates over seeded runs, against the standard
/// errors reported with them (the uncertainty tests of motor_id and bifilar).

#include "balancebot/analysis/motor_id.hpp"

#include <cmath>
#include <vector>

namespace bb {

struct Spread {
  double mean = 0.0, sd = 0.0, mean_reported = 0.0;
};

/// The estimates' mean and sample standard deviation, and the mean of their reported standard errors.
inline Spread spread(const std::vector<MeasuredValue>& v) {
  Spread s;
  const double n = static_cast<double>(v.size());
  for (const auto& x : v) s.mean += x.value / n, s.mean_reported += x.std_error / n;
  double ss = 0.0;
  for (const auto& x : v) ss += (x.value - s.mean) * (x.value - s.mean);
  s.sd = std::sqrt(ss / (n - 1));
  return s;
}

}  // namespace bb
