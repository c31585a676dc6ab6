#include "balancebot/planning/profile.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace bb {
namespace {


TEST(SmoothProfile, LongMoveCruisesAtTheSpeedLimit) {
  // D = 1 m, v_max = 0.2 m/s, a_max = 0.2 m/s^2:
  // ramp T = pi v / (2 a) = pi * 0.2 / 0.4 = pi/2 s = 1.5708 s, each ramp covers v T / 2 = 0.15708 m,
  // cruise (1 - 2 * 0.15708) / 0.2 = 3.4292 s; total 2 T + 3.4292 = 6.5708 s = pi + 3.4292.
  const SmoothProfile p(1.0, 0.2, 0.2);
  EXPECT_NEAR(p.peak_velocity(), 0.2, 1e-15);
  EXPECT_NEAR(p.duration(), std::numbers::pi + (1.0 - 0.2 * std::numbers::pi / 2) / 0.2, 1e-12);
  EXPECT_NEAR(p.at(std::numbers::pi / 2).position, 0.2 * std::numbers::pi / 4, 1e-12);
  EXPECT_NEAR(p.at(std::numbers::pi / 2).velocity, 0.2, 1e-12);
  // Peak acceleration mid-ramp: (v/2)(pi/T) sin(pi/2) = 0.1 * 2 = 0.2 = a_max.
  EXPECT_NEAR(p.at(std::numbers::pi / 4).acceleration, 0.2, 1e-12);
  EXPECT_NEAR(p.at(p.duration()).position, 1.0, 1e-15);
  EXPECT_EQ(p.at(p.duration() + 3).velocity, 0.0);
  EXPECT_EQ(p.at(-1).position, 0.0);
}

TEST(SmoothProfile, ShortMoveNeverReachesCruise) {
  // D = 0.1 m < v_max T = 0.2 * pi/2 = 0.314 m: v_p = sqrt(2 a D / pi) = sqrt(0.04/pi) = 0.112838 m/s.
  const SmoothProfile p(0.1, 0.2, 0.2);
  EXPECT_NEAR(p.peak_velocity(), std::sqrt(0.04 / std::numbers::pi), 1e-15);
  EXPECT_NEAR(p.at(p.duration() / 2).position, 0.05, 1e-12);
  EXPECT_NEAR(p.at(p.duration() / 2).velocity, p.peak_velocity(), 1e-12);
}

TEST(SmoothProfile, NegativeMovesAndLimitsHoldEverywhere) {
  const SmoothProfile p(-std::numbers::pi / 2, 1.0, 2.0);  // a quarter turn clockwise
  EXPECT_NEAR(p.distance(), -std::numbers::pi / 2, 1e-15);
  double prev = 0.0;
  for (double t = 0; t <= p.duration() + 0.01; t += 0.001) {
    const ProfileSample s = p.at(t);
    EXPECT_LE(std::abs(s.velocity), 1.0 + 1e-12);
    EXPECT_LE(std::abs(s.acceleration), 2.0 + 1e-12);
    EXPECT_LE(s.position, prev + 1e-15);  // monotone toward -pi/2
    // velocity is the derivative of position (central difference)
    if (t > 0.001 && t < p.duration() - 0.001) {
      const double fd = (p.at(t + 1e-6).position - p.at(t - 1e-6).position) / 2e-6;
      EXPECT_NEAR(fd, s.velocity, 1e-6);
    }
    prev = s.position;
  }
  EXPECT_NEAR(p.at(p.duration()).position, -std::numbers::pi / 2, 1e-15);
}

TEST(SmoothProfile, BadLimitsGiveNoMotion) {
  EXPECT_EQ(SmoothProfile(1.0, 0.0, 1.0).duration(), 0.0);
  EXPECT_EQ(SmoothProfile(1.0, 1.0, std::nan("")).at(1.0).position, 0.0);
  EXPECT_EQ(SmoothProfile(0.0, 1.0, 1.0).duration(), 0.0);
}

}  // namespace
}  // namespace bb
