#include "balancebot/live/mocap.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <stdexcept>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

namespace bb::live {

namespace {

void put_u32(unsigned char* p, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<unsigned char>((v >> (8 * i)) & 0xffu);
}
std::uint32_t get_u32(const unsigned char* p) noexcept {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}
void put_f32(unsigned char* p, float f) noexcept {
  std::uint32_t v = 0;
  std::memcpy(&v, &f, 4);
  put_u32(p, v);
}
float get_f32(const unsigned char* p) noexcept {
  const std::uint32_t v = get_u32(p);
  float f = 0;
  std::memcpy(&f, &v, 4);
  return f;
}

std::string sys_error(const std::string& what) { return what + ": " + std::strerror(errno); }

double monotonic_s() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

speed_t baud_constant(int baud) {
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    default: break;
  }
  throw std::runtime_error("mocap: baud rate " + std::to_string(baud) +
                           " is not supported (9600, 19200, 38400, 57600, 115200, 230400)");
}

}  // namespace

std::array<unsigned char, 2> mocap_checksum(const unsigned char* payload, std::size_t n) noexcept {
  unsigned ck0 = 0, ck1 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    ck0 = (ck0 + payload[i]) & 0xffu;
    ck1 = (ck1 + ck0) & 0xffu;
  }
  return {static_cast<unsigned char>(ck0), static_cast<unsigned char>(ck1)};
}

std::array<unsigned char, kMocapFrameBytes> encode_mocap_frame(const MocapFrame& f) noexcept {
  std::array<unsigned char, kMocapFrameBytes> out{};
  out[0] = kMocapStart1;
  out[1] = kMocapStart2;
  unsigned char* p = out.data() + 2;
  put_u32(p + 0, f.time_us);
  put_f32(p + 4, f.x);
  put_f32(p + 8, f.y);
  put_f32(p + 12, f.z);
  put_f32(p + 16, f.qx);
  put_f32(p + 20, f.qy);
  put_f32(p + 24, f.qz);
  put_f32(p + 28, f.qw);
  put_u32(p + 32, f.tracking_valid);
  const auto ck = mocap_checksum(p, kMocapPayloadBytes);
  out[38] = ck[0];
  out[39] = ck[1];
  return out;
}

MocapFrame decode_mocap_payload(const unsigned char* p) noexcept {
  MocapFrame f;
  f.time_us = get_u32(p + 0);
  f.x = get_f32(p + 4);
  f.y = get_f32(p + 8);
  f.z = get_f32(p + 12);
  f.qx = get_f32(p + 16);
  f.qy = get_f32(p + 20);
  f.qz = get_f32(p + 24);
  f.qw = get_f32(p + 28);
  f.tracking_valid = get_u32(p + 32);
  return f;
}

void MocapParser::drop_to_next_start(std::size_t from) noexcept {
  std::size_t i = from;
  for (; i < len_; ++i)
    if (buf_[i] == kMocapStart1 && (i + 1 >= len_ || buf_[i + 1] == kMocapStart2)) break;
  counters_.skipped_bytes += i;
  std::memmove(buf_.data(), buf_.data() + i, len_ - i);
  len_ -= i;
}

void MocapParser::end_of_datagram() noexcept {
  if (len_ == 0) return;
  ++counters_.truncated;
  counters_.skipped_bytes += len_;
  len_ = 0;
}

MocapPose mocap_pose(const MocapFrame& f, MocapAxes axes, double arrival_s) noexcept {
  const double qw = f.qw, qx = f.qx, qy = f.qy, qz = f.qz;
  const double yaw = std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
  MocapPose p;
  p.x_m = f.x;
  // 0.0 - v rather than -v: a zero stays +0, not -0.
  p.y_m = axes == MocapAxes::ned ? 0.0 - static_cast<double>(f.y) : static_cast<double>(f.y);
  p.z_m = axes == MocapAxes::ned ? 0.0 - static_cast<double>(f.z) : static_cast<double>(f.z);
  p.psi_rad = axes == MocapAxes::ned ? 0.0 - yaw : yaw;
  p.relay_time_us = f.time_us;
  p.tracking_valid = f.tracking_valid != 0;
  p.arrival_s = arrival_s;
  return p;
}

MocapInput::MocapInput(int fd, bool datagram, MocapOptions options)
    : fd_(fd), datagram_(datagram), options_(std::move(options)) {
  if (!(options_.timeout_s > 0.0)) {
    ::close(fd_);
    fd_ = -1;
    throw std::invalid_argument("mocap: timeout_s must be > 0");
  }
}

MocapInput::MocapInput(MocapInput&& o) noexcept
    : fd_(o.fd_), datagram_(o.datagram_), port_(o.port_), options_(std::move(o.options_)), parser_(o.parser_),
      latest_(o.latest_) {
  o.fd_ = -1;
}

MocapInput& MocapInput::operator=(MocapInput&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    datagram_ = o.datagram_;
    port_ = o.port_;
    options_ = std::move(o.options_);
    parser_ = o.parser_;
    latest_ = o.latest_;
    o.fd_ = -1;
  }
  return *this;
}

MocapInput::~MocapInput() {
  if (fd_ >= 0) ::close(fd_);
}

MocapInput MocapInput::open_serial(const std::string& device, int baud, MocapOptions options) {
  const speed_t speed = baud_constant(baud);
  const int fd = ::open(device.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(sys_error("mocap: cannot open serial device " + device));
  termios tio{};
  if (tcgetattr(fd, &tio) != 0) {
    const std::string e = sys_error("mocap: " + device + " is not a serial device (tcgetattr)");
    ::close(fd);
    throw std::runtime_error(e);
  }
  cfmakeraw(&tio);  // 8 data bits, no parity, no echo, no line editing
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  cfsetispeed(&tio, speed);
  cfsetospeed(&tio, speed);
  if (tcsetattr(fd, TCSANOW, &tio) != 0) {
    const std::string e = sys_error("mocap: cannot configure " + device + " (tcsetattr)");
    ::close(fd);
    throw std::runtime_error(e);
  }
  tcflush(fd, TCIFLUSH);
  return MocapInput(fd, false, std::move(options));
}

MocapInput MocapInput::open_udp(const std::string& address, std::uint16_t port, MocapOptions options) {
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  if (inet_pton(AF_INET, address.c_str(), &addr.sin_addr) != 1)
    throw std::runtime_error("mocap: UDP address \"" + address + "\" is not an IPv4 address");
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(sys_error("mocap: socket"));
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    const std::string e = sys_error("mocap: cannot bind UDP " + address + ":" + std::to_string(port));
    ::close(fd);
    throw std::runtime_error(e);
  }
  socklen_t len = sizeof addr;
  getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  MocapInput in(fd, true, std::move(options));
  in.port_ = ntohs(addr.sin_port);
  return in;
}

double MocapInput::now() const { return options_.clock ? options_.clock() : monotonic_s(); }

int MocapInput::poll(int timeout_ms) {
  if (fd_ < 0) throw std::runtime_error("mocap: input is closed");
  if (timeout_ms > 0) {
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, timeout_ms);
    if (r < 0 && errno != EINTR) throw std::runtime_error(sys_error("mocap: poll"));
  }
  int frames = 0;
  unsigned char buf[2048];
  for (;;) {
    const ssize_t n = datagram_ ? ::recv(fd_, buf, sizeof buf, 0) : ::read(fd_, buf, sizeof buf);
    if (n < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK) break;
      if (errno == EINTR) continue;
      // A pseudo-terminal whose writer closed reports EIO: no data now, not a
      // failure of ours; a stalled stream then turns the truth absent.
      if (errno == EIO && !datagram_) break;
      throw std::runtime_error(sys_error("mocap: read"));
    }
    if (n == 0) break;  // serial: no data (VMIN 0); UDP: empty datagram
    const double arrival = now();
    parser_.feed(buf, static_cast<std::size_t>(n), [&](const MocapFrame& f) {
      latest_ = mocap_pose(f, options_.axes, arrival);
      ++frames;
    });
    if (datagram_) parser_.end_of_datagram();
  }
  return frames;
}

std::optional<GroundTruth> MocapInput::truth(std::optional<double> now_s) const {
  if (!latest_ || !latest_->tracking_valid) return std::nullopt;
  const double t = now_s ? *now_s : now();
  if (t - latest_->arrival_s > options_.timeout_s) return std::nullopt;
  GroundTruth g;
  g.t_s = latest_->arrival_s;
  g.x_m = latest_->x_m;
  g.y_m = latest_->y_m;
  g.psi_rad = latest_->psi_rad;
  g.pose_only = true;
  return g;
}

}  // namespace bb::live
