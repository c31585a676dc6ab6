#pragma once
/// @file random.hpp
/// Reproducible random numbers for the simulator. std::mt19937_64's output is
/// fixed by the C++ standard, but std::normal_distribution and
/// std::uniform_real_distribution are implementation-defined; these transforms
/// are written out here so the same seed gives the same draws with any
/// standard library (the only libm call is std::log in the polar method).

#include <cmath>
#include <cstdint>
#include <random>

namespace bb {

class SimRandom {
 public:
  explicit SimRandom(std::uint64_t seed = 1) : engine_(seed) {}

  /// Uniform in [0, 1): the top 53 bits of one 64-bit draw.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  /// Standard normal by Marsaglia's polar method (pairs, the second one cached).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u = 0.0, v = 0.0, s = 0.0;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double m = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * m;
    has_spare_ = true;
    return u * m;
  }

  /// Normal with standard deviation `sigma` (0 gives exactly 0 without a draw).
  double normal(double sigma) { return sigma > 0.0 ? sigma * normal() : 0.0; }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace bb
