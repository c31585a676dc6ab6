// ScriptedBackend: its clock is the time stamp of the sample last read (0 before
// the first), every sample is read once in order, and reading past the last one
// is a BackendError, not a read past the end of the recording.
#include "balancebot/hal/scripted_backend.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace bb {
namespace {

std::vector<SensorSample> samples(int n) {
  std::vector<SensorSample> v;
  for (int k = 0; k < n; ++k) {
    SensorSample s;
    s.t_s = 0.25 + 0.01 * k;
    s.enc_left = 10 * k;
    v.push_back(s);
  }
  return v;
}

TEST(ScriptedBackend, ClockIsTheStampOfTheSampleLastRead) {
  ScriptedBackend b(samples(3));
  EXPECT_EQ(b.now_s(), 0.0);
  for (int k = 0; k < 3; ++k) {
    const SensorSample s = b.read();
    EXPECT_EQ(s.enc_left, 10 * k);
    EXPECT_EQ(b.now_s(), 0.25 + 0.01 * k) << k;
    EXPECT_EQ(b.remaining(), static_cast<std::size_t>(2 - k));
  }
}

TEST(ScriptedBackend, ReadingPastTheLastSampleThrows) {
  ScriptedBackend b(samples(2));
  (void)b.read();
  (void)b.read();
  EXPECT_THROW((void)b.read(), BackendError);
  EXPECT_THROW((void)b.read(), BackendError);
  ScriptedBackend empty({});
  EXPECT_THROW((void)empty.read(), BackendError);
}

TEST(ScriptedBackend, RecordsCommandsAndHalts) {
  ScriptedBackend b(samples(1));
  ActuatorCommand c;
  c.duty_left = 0.5;
  b.write(c);
  c.duty_left = -0.25;
  b.write(c);
  b.halt();
  ASSERT_EQ(b.commands().size(), 2u);
  EXPECT_EQ(b.commands()[1].duty_left, -0.25);
  EXPECT_EQ(b.halts(), 1);
}

}  // namespace
}  // namespace bb
