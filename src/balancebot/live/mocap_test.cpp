#include "balancebot/live/mocap.hpp"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <pty.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

namespace bb::live {
namespace {

MocapFrame frame(std::uint32_t t_us, float x, float y, float yaw_ned, bool valid = true) {
  MocapFrame f;
  f.time_us = t_us;
  f.x = x;
  f.y = y;
  f.z = -0.1f;
  f.qw = std::cos(yaw_ned / 2);  // rotation about z by yaw_ned
  f.qz = std::sin(yaw_ned / 2);
  f.tracking_valid = valid ? 1u : 0u;
  return f;
}

std::vector<unsigned char> bytes_of(const std::vector<MocapFrame>& frames) {
  std::vector<unsigned char> out;
  for (const auto& f : frames) {
    const auto b = encode_mocap_frame(f);
    out.insert(out.end(), b.begin(), b.end());
  }
  return out;
}

std::vector<MocapFrame> parse(MocapParser& p, const std::vector<unsigned char>& b) {
  std::vector<MocapFrame> got;
  p.feed(b.data(), b.size(), [&](const MocapFrame& f) { got.push_back(f); });
  return got;
}

TEST(Mocap, ChecksumIsFletcher16OverThePayload) {
  // Payload 1, 2, 3: ck0 = 1+2+3 = 6, ck1 = 1 + 3 + 6 = 10.
  const unsigned char p[] = {1, 2, 3};
  EXPECT_EQ(mocap_checksum(p, 3), (std::array<unsigned char, 2>{6, 10}));
  // 0xff x 2: ck0 = 0x1fe mod 256 = 0xfe, ck1 = 0xff + 0xfe = 0x1fd mod 256 = 0xfd.
  const unsigned char q[] = {0xff, 0xff};
  EXPECT_EQ(mocap_checksum(q, 2), (std::array<unsigned char, 2>{0xfe, 0xfd}));
}

TEST(Mocap, FrameLayoutIsTheRelaysStruct) {
  MocapFrame f = frame(0x01020304u, 1.0f, -2.0f, 0.0f);
  const auto b = encode_mocap_frame(f);
  EXPECT_EQ(b[0], 0x81);
  EXPECT_EQ(b[1], 0xA1);
  // uint32 time little-endian right after the start bytes.
  EXPECT_EQ(b[2], 0x04);
  EXPECT_EQ(b[5], 0x01);
  // float x = 1.0f = 0x3f800000, little-endian at payload offset 4.
  EXPECT_EQ(b[6], 0x00);
  EXPECT_EQ(b[9], 0x3f);
  // trackingValid = 1 at payload offset 32.
  EXPECT_EQ(b[34], 1);
  const auto ck = mocap_checksum(b.data() + 2, 36);
  EXPECT_EQ(b[38], ck[0]);
  EXPECT_EQ(b[39], ck[1]);
  const MocapFrame d = decode_mocap_payload(b.data() + 2);
  EXPECT_EQ(d.time_us, f.time_us);
  EXPECT_EQ(d.x, 1.0f);
  EXPECT_EQ(d.y, -2.0f);
  EXPECT_EQ(d.tracking_valid, 1u);
}

TEST(Mocap, NedAxesFlipYAndYaw) {
  // ROB 550: x' = x, y' = -y, psi = -(3-2-1 yaw of the quaternion).
  const MocapPose p = mocap_pose(frame(0, 0.5f, 0.25f, 0.3f), MocapAxes::ned, 1.0);
  EXPECT_DOUBLE_EQ(p.x_m, 0.5);
  EXPECT_DOUBLE_EQ(p.y_m, -0.25);
  EXPECT_NEAR(p.psi_rad, -0.3, 1e-6);
  const MocapPose q = mocap_pose(frame(0, 0.5f, 0.25f, 0.3f), MocapAxes::rep103, 1.0);
  EXPECT_DOUBLE_EQ(q.y_m, 0.25);
  EXPECT_NEAR(q.psi_rad, 0.3, 1e-6);
}

TEST(Mocap, ParsesARecordedStreamSplitAnywhere) {
  std::vector<MocapFrame> frames;
  for (int i = 0; i < 20; ++i) frames.push_back(frame(20000u * static_cast<unsigned>(i), 0.01f * static_cast<float>(i), 0, 0));
  const auto b = bytes_of(frames);
  for (std::size_t chunk : {1u, 3u, 7u, 40u, 41u, 800u}) {
    MocapParser p;
    std::vector<MocapFrame> got;
    for (std::size_t off = 0; off < b.size(); off += chunk)
      p.feed(b.data() + off, std::min(chunk, b.size() - off), [&](const MocapFrame& f) { got.push_back(f); });
    ASSERT_EQ(got.size(), frames.size()) << "chunk " << chunk;
    for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].time_us, frames[i].time_us);
    EXPECT_EQ(p.counters().checksum_errors, 0u);
    EXPECT_EQ(p.counters().skipped_bytes, 0u);
  }
}

TEST(Mocap, CorruptedChecksumDropsOnlyThatFrame) {
  auto b = bytes_of({frame(1, 0, 0, 0), frame(2, 0, 0, 0), frame(3, 0, 0, 0)});
  b[40 + 38] ^= 0x01;  // second frame's ck0
  MocapParser p;
  const auto got = parse(p, b);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].time_us, 1u);
  EXPECT_EQ(got[1].time_us, 3u);
  EXPECT_EQ(p.counters().checksum_errors, 1u);
  // A flipped payload bit is caught the same way.
  auto c = bytes_of({frame(4, 0, 0, 0)});
  c[10] ^= 0x40;
  MocapParser p2;
  EXPECT_TRUE(parse(p2, c).empty());
  EXPECT_EQ(p2.counters().checksum_errors, 1u);
}

TEST(Mocap, TruncatedFrameThenWholeFrameRecovers) {
  const auto whole = bytes_of({frame(10, 0, 0, 0), frame(11, 0, 0, 0)});
  std::vector<unsigned char> b(whole.begin(), whole.begin() + 25);  // first frame cut after 25 bytes
  b.insert(b.end(), whole.begin() + 40, whole.end());               // then a whole frame
  MocapParser p;
  const auto got = parse(p, b);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].time_us, 11u);
  EXPECT_EQ(p.counters().checksum_errors, 1u);  // the cut frame, read as 40 bytes, fails
}

TEST(Mocap, GarbageBetweenFramesIsSkipped) {
  std::vector<unsigned char> b = {0x00, 0x81, 0x00, 0xA1, 0x81, 0x81};
  const auto f = bytes_of({frame(5, 0, 0, 0)});
  b.insert(b.end(), f.begin(), f.end());
  MocapParser p;
  const auto got = parse(p, b);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].time_us, 5u);
  EXPECT_EQ(p.counters().skipped_bytes, 6u);
}

TEST(Mocap, TruthAbsentWhenStaleOrTrackingLost) {
  double now = 0.0;
  MocapOptions o;
  o.timeout_s = 0.1;
  o.clock = [&] { return now; };
  MocapInput in = MocapInput::open_udp("127.0.0.1", 0, o);
  EXPECT_FALSE(in.truth().has_value());  // nothing yet
  const int tx = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(in.port());
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  auto send = [&](const std::vector<unsigned char>& b) {
    ASSERT_EQ(::sendto(tx, b.data(), b.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to),
              static_cast<ssize_t>(b.size()));
  };
  now = 1.0;
  send(bytes_of({frame(100, 1.5f, 0.5f, 0.2f)}));
  ASSERT_EQ(in.poll(1000), 1);
  auto t = in.truth();
  ASSERT_TRUE(t.has_value());
  EXPECT_DOUBLE_EQ(t->t_s, 1.0);  // time-stamped on arrival
  EXPECT_NEAR(t->x_m, 1.5, 1e-7);
  EXPECT_NEAR(t->y_m, -0.5, 1e-7);
  EXPECT_NEAR(t->psi_rad, -0.2, 1e-6);
  now = 1.0999;
  EXPECT_TRUE(in.truth().has_value());
  now = 1.1001;  // the stream stalled for more than 0.1 s
  EXPECT_FALSE(in.truth().has_value());
  EXPECT_TRUE(in.latest().has_value());  // the stale pose is still inspectable
  now = 2.0;
  send(bytes_of({frame(200, 1.5f, 0.5f, 0.2f, /*valid=*/false)}));
  ASSERT_EQ(in.poll(1000), 1);
  EXPECT_FALSE(in.truth().has_value());  // the relay lost the rigid body
  ::close(tx);
}

TEST(Mocap, UdpDatagramsAreParsedSeparately) {
  MocapInput in = MocapInput::open_udp("127.0.0.1", 0);
  const int tx = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(in.port());
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const auto two = bytes_of({frame(1, 0, 0, 0), frame(2, 0, 0, 0)});
  const auto half = bytes_of({frame(3, 0, 0, 0)});
  ::sendto(tx, half.data(), 20, 0, reinterpret_cast<sockaddr*>(&to), sizeof to);  // truncated datagram
  ::sendto(tx, two.data(), two.size(), 0, reinterpret_cast<sockaddr*>(&to), sizeof to);
  int n = 0;
  for (int i = 0; i < 50 && n < 2; ++i) n += in.poll(100);
  EXPECT_EQ(n, 2);
  EXPECT_EQ(in.latest()->relay_time_us, 2u);
  EXPECT_EQ(in.counters().truncated, 1u);
  ::close(tx);
}

TEST(Mocap, SerialThroughAPseudoTerminal) {
  int master = -1, slave = -1;
  char name[128] = {};
  ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
  MocapInput in = MocapInput::open_serial(name, 57600);
  std::vector<MocapFrame> frames;
  for (int i = 0; i < 10; ++i) frames.push_back(frame(20000u * static_cast<unsigned>(i), 0.1f * static_cast<float>(i), 0.0f, 0.0f));
  auto b = bytes_of(frames);
  b[3 * 40 + 20] ^= 0x10;                 // corrupt frame 3's payload
  b.erase(b.begin() + 6 * 40 + 30, b.begin() + 7 * 40);  // truncate frame 6
  ASSERT_EQ(::write(master, b.data(), b.size()), static_cast<ssize_t>(b.size()));
  int n = 0;
  for (int i = 0; i < 50 && n < 8; ++i) n += in.poll(100);
  EXPECT_EQ(n, 8);  // 10 frames minus the corrupted and the truncated one
  EXPECT_EQ(in.counters().checksum_errors, 2u);
  ASSERT_TRUE(in.latest().has_value());
  EXPECT_NEAR(in.latest()->x_m, 0.9, 1e-6);
  EXPECT_TRUE(in.truth().has_value());
  // Stalled: nothing more arrives; after the 0.1 s timeout the truth is absent.
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  EXPECT_EQ(in.poll(0), 0);
  EXPECT_FALSE(in.truth().has_value());
  ::close(master);
  ::close(slave);
}

TEST(Mocap, BadDevicesAreRefusedWithTheReason) {
  try {
    MocapInput::open_serial("/nonexistent/tty");
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/tty"), std::string::npos);
  }
  EXPECT_THROW(MocapInput::open_serial("/dev/null"), std::runtime_error);  // not a tty
  EXPECT_THROW(MocapInput::open_serial("/dev/null", 12345), std::runtime_error);
  EXPECT_THROW(MocapInput::open_udp("not-an-address", 0), std::runtime_error);
}

}  // namespace
}  // namespace bb::live
