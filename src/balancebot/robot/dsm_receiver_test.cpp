#include "balancebot/robot/dsm_receiver.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace bb {
namespace {

/// A pseudo-terminal: the receiver opens the slave side as its serial port,
/// the test writes DSM frames into the master side.
class Pty {
 public:
  Pty() {
    char name[256] = {};
    if (::openpty(&master_, &slave_, name, nullptr, nullptr) != 0) throw std::runtime_error("openpty failed");
    name_ = name;
  }
  ~Pty() {
    close_master();
    if (slave_ >= 0) ::close(slave_);
  }
  Pty(const Pty&) = delete;
  Pty& operator=(const Pty&) = delete;
  void write_frame(const std::array<std::uint8_t, kDsmFrameBytes>& f) {
    ASSERT_EQ(::write(master_, f.data(), f.size()), static_cast<ssize_t>(f.size()));
  }
  /// A frame, and 2 ms for it to reach the slave side before the receiver reads.
  void deliver_frame(const std::array<std::uint8_t, kDsmFrameBytes>& f) {
    write_frame(f);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  void close_master() {
    if (master_ >= 0) ::close(master_);
    master_ = -1;
  }
  [[nodiscard]] const std::string& name() const { return name_; }

 private:
  int master_ = -1, slave_ = -1;  // the test keeps the slave open so closing the receiver's fd is harmless
  std::string name_;
};

std::array<std::uint8_t, kDsmFrameBytes> frame_with(std::uint16_t elevator, std::uint16_t aileron,
                                                    DsmResolution r = DsmResolution::k2048) {
  const std::vector<DsmChannelValue> ch = {{0, 338}, {1, aileron}, {2, elevator}, {3, 1024}, {4, 1710}, {5, 338}};
  return encode_dsm_frame(ch, r, {0x00, r == DsmResolution::k2048 ? std::uint8_t{0xB2} : std::uint8_t{0x01}});
}

/// A receiver on `pty` without its reader thread: poll() reads the port and stamps bytes with its now_s.
DsmReceiverConfig polled_on(const Pty& pty) {
  DsmReceiverConfig cfg;
  cfg.device = pty.name();
  cfg.reader_thread = false;
  return cfg;
}

/// A polled receiver on a pty of its own, and the channels its polls fill.
struct PolledReceiver {
  Pty pty;
  DsmReceiver rx{polled_on(pty)};
  std::array<double, kRcChannels> ch{};

  /// `n` frames `f`, 11 ms apart on the caller's clock from `t` on, each polled
  /// for as it arrives (so each poll sees exactly one); what each poll said. `t`
  /// ends 11 ms past the last poll.
  std::vector<bool> deliver(const std::array<std::uint8_t, kDsmFrameBytes>& f, int n, double& t) {
    std::vector<bool> valid;
    for (int i = 0; i < n; ++i, t += 0.011) {
      pty.deliver_frame(f);
      valid.push_back(rx.poll(ch, t));
    }
    return valid;
  }
};

TEST(DsmUart, ConfiguresThePortRaw115200_8N1) {
  Pty pty;
  DsmUart uart(pty.name());
  termios tio{};
  ASSERT_EQ(::tcgetattr(uart.fd(), &tio), 0);
  EXPECT_EQ(::cfgetispeed(&tio), static_cast<speed_t>(B115200));
  EXPECT_EQ(tio.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(tio.c_cflag & (PARENB | CSTOPB), 0u) << "no parity, 1 stop bit";
  EXPECT_EQ(tio.c_lflag & (ICANON | ECHO | ISIG), 0u) << "raw";
  EXPECT_NE(::fcntl(uart.fd(), F_GETFL) & O_NONBLOCK, 0) << "non-blocking";
  std::array<std::uint8_t, 16> buf{};
  EXPECT_EQ(uart.read_some(buf), 0) << "nothing waiting: returns 0 at once";
}

TEST(DsmUart, RefusesMissingDevicesAndNonTerminals) {
  try {
    DsmUart u("/nonexistent/ttyS4");
    FAIL() << "opened a missing device";
  } catch (const DsmUartError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/ttyS4: open: No such file or directory"), std::string::npos)
        << e.what();
  }
  try {
    DsmUart u("/dev/null");
    FAIL() << "accepted /dev/null as a serial port";
  } catch (const DsmUartError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/null: tcgetattr"), std::string::npos) << e.what();
  }
}

TEST(DsmReceiver, SynchronousPollDecodesNormalisesAndTimesOut) {
  PolledReceiver p;
  auto& [pty, rx, ch] = p;
  double t = 10.0;
  const std::vector<bool> detecting = p.deliver(frame_with(1024, 1024), 4, t);
  for (std::size_t i = 0; i < detecting.size(); ++i)
    EXPECT_FALSE(detecting[i]) << "still detecting the resolution, frame " << i;
  // Default calibration 338 / 1024 / 1710: elevator 1367 -> (1367-1024)/(1710-1024) = 0.5;
  // aileron 681 -> (681-1024)/(1024-338) = -0.5.
  pty.deliver_frame(frame_with(1367, 681));
  ASSERT_TRUE(rx.poll(ch, t));
  EXPECT_DOUBLE_EQ(ch[kRcThrottle], 0.5);  // default map: throttle <- elevator (id 2)
  EXPECT_DOUBLE_EQ(ch[kRcTurn], -0.5);     // turn <- aileron (id 1)
  EXPECT_DOUBLE_EQ(ch[kRcArm], 1.0);       // gear (id 4) at 1710
  EXPECT_DOUBLE_EQ(ch[kRcMode], -1.0);     // aux1 (id 5) at 338
  // No more frames: valid until 0.3 s after the last one, then lost with zeros.
  EXPECT_TRUE(rx.poll(ch, t + 0.29));
  EXPECT_FALSE(rx.poll(ch, t + 0.31));
  for (double v : ch) EXPECT_EQ(v, 0.0);
  // Frames again: the link comes back.
  pty.deliver_frame(frame_with(1024, 1024));
  EXPECT_TRUE(rx.poll(ch, t + 0.4));
  EXPECT_DOUBLE_EQ(ch[kRcThrottle], 0.0);
}

TEST(DsmReceiver, ReaderThreadSyncsRealTimeFramesOfBothResolutions) {
  for (const DsmResolution r : {DsmResolution::k2048, DsmResolution::k1024}) {
    Pty pty;
    DsmReceiverConfig cfg;
    cfg.device = pty.name();
    DsmReceiver rx(cfg);
    std::array<double, kRcChannels> ch{};
    const auto t0 = std::chrono::steady_clock::now();
    auto now_s = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
    // 30 frames at the 22 ms DSM2 rate, as a receiver sends them.
    bool valid = false;
    for (int i = 0; i < 30; ++i) {
      pty.write_frame(frame_with(1367, 681, r));
      std::this_thread::sleep_for(std::chrono::milliseconds(22));
      valid = rx.poll(ch, now_s());
    }
    const DsmSnapshot s = rx.snapshot(now_s());
    ASSERT_TRUE(valid) << "resolution " << to_string(r) << ", frames " << s.stats.frames << ", rejected "
                       << s.stats.rejected;
    EXPECT_EQ(s.resolution, r);
    // A loaded machine may delay the reader and split a frame; most frames must get through.
    EXPECT_GE(s.stats.frames, 20u);
    const double step = r == DsmResolution::k1024 ? 2.0 / 686.0 : 1e-12;  // 1024 mode rounds to even counts
    EXPECT_NEAR(ch[kRcThrottle], 0.5, step);
    EXPECT_NEAR(ch[kRcTurn], -0.5, step);
  }
}

TEST(DsmReceiver, ClosedPortMeansNoLink) {
  PolledReceiver p;
  auto& [pty, rx, ch] = p;
  double t = 0.0;
  (void)p.deliver(frame_with(1367, 681), 6, t);
  ASSERT_TRUE(rx.poll(ch, t));
  pty.close_master();  // the adapter went away: reads fail with EIO
  EXPECT_FALSE(rx.poll(ch, t + 0.01));
  EXPECT_NE(rx.snapshot(t + 0.01).read_errno, 0);
  EXPECT_EQ(ch[kRcThrottle], 0.0);
}

TEST(DsmReceiver, TracksExtremesPerFrameForCalibration) {
  Pty pty;
  DsmReceiver rx(polled_on(pty));
  double t = 0.0;
  const std::uint16_t elevator[] = {1024, 1024, 1024, 1024, 400, 1900, 1024};
  for (std::uint16_t e : elevator) {
    pty.deliver_frame(frame_with(e, 1024));
    rx.snapshot(t += 0.011);
  }
  const DsmSnapshot s = rx.snapshot(t);
  ASSERT_TRUE(s.extremes_mask & (1u << 2));
  EXPECT_EQ(s.min_counts[2], 400);
  EXPECT_EQ(s.max_counts[2], 1900);
  rx.reset_extremes();
  EXPECT_EQ(rx.snapshot(t).extremes_mask, 0);
}

}  // namespace
}  // namespace bb
