#include "balancebot/onboard/mocap_truth.hpp"

#include "balancebot/estimation/odometry.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace bb {

std::pair<std::string, std::uint16_t> parse_udp_endpoint(const std::string& text, const std::string& option) {
  const auto colon = text.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    throw std::invalid_argument(option + " must be ADDR:PORT (for example 0.0.0.0:5005), got '" + text + "'");
  const std::string port_text = text.substr(colon + 1);
  if (port_text.size() > 5 || port_text.find_first_not_of("0123456789") != std::string::npos || std::stoul(port_text) > 65535)
    throw std::invalid_argument(option + ": the port must be a number in 0..65535, got '" + port_text + "'");
  return {text.substr(0, colon), static_cast<std::uint16_t>(std::stoul(port_text))};
}

namespace {

live::MocapInput open_source(Backend& inner, const MocapSourceOptions& o) {
  if (o.udp.empty() == o.serial.empty()) throw std::invalid_argument("mocap: give exactly one of a UDP address and a serial device");
  live::MocapOptions mo;
  mo.axes = o.axes;
  mo.timeout_s = o.timeout_s;
  mo.clock = [&inner] { return inner.now_s(); };
  if (!o.udp.empty()) {
    const auto [addr, port] = parse_udp_endpoint(o.udp, "mocap_udp");
    return live::MocapInput::open_udp(addr, port, mo);
  }
  return live::MocapInput::open_serial(o.serial, o.baud, mo);
}

}  // namespace

MocapTruthBackend::MocapTruthBackend(Backend& inner, const MocapSourceOptions& options)
    : inner_(inner), origin_(options.origin), input_(open_source(inner, options)) {}

SensorSample MocapTruthBackend::read() {
  SensorSample s = inner_.read();
  update();
  return s;
}

void MocapTruthBackend::update() {
  try {
    input_.poll(0);
  } catch (const std::exception& e) {
    // A failed device (unplugged): the truth goes absent; the run goes on.
    if (stats_.read_errors++ == 0) stats_.first_error = e.what();
  }
  std::optional<GroundTruth> g = input_.truth(inner_.now_s());
  if (!g) {
    if (seen_) ++stats_.ticks_without_truth;
    truth_.reset();
    return;
  }
  seen_ = true;
  ++stats_.ticks_with_truth;
  if (origin_ == MocapOrigin::first) {
    if (!stats_.origin) stats_.origin = input_.latest();
    const live::MocapPose& o = *stats_.origin;
    const double dx = g->x_m - o.x_m, dy = g->y_m - o.y_m;
    const double c = std::cos(o.psi_rad), s = std::sin(o.psi_rad);
    g->x_m = c * dx + s * dy;
    g->y_m = -s * dx + c * dy;
    g->psi_rad = wrap_angle(g->psi_rad - o.psi_rad);
  }
  truth_ = g;
}

PilMocapRelay::PilMocapRelay(std::uint16_t port) : port_(port) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("mocap relay: socket: ") + std::strerror(errno));
}

PilMocapRelay::~PilMocapRelay() {
  if (fd_ >= 0) ::close(fd_);
}

void PilMocapRelay::send(const GroundTruth& g, double t_s) noexcept {
  // The relay's frame is NED: y and the heading change sign, and a forward
  // lean is a negative pitch about NED's y (to the right).
  const double yaw = -g.psi_rad, pitch = -g.theta_rad;
  live::MocapFrame f;
  f.time_us = static_cast<std::uint32_t>(std::llround(t_s * 1e6) & 0xffffffffLL);
  f.x = static_cast<float>(g.x_m);
  f.y = static_cast<float>(-g.y_m);
  f.z = 0.0F;
  // q = q_z(yaw) q_y(pitch): the relay's 3-2-1 yaw of it is `yaw` for |pitch| < pi/2.
  const double cz = std::cos(yaw / 2), sz = std::sin(yaw / 2), cy = std::cos(pitch / 2), sy = std::sin(pitch / 2);
  f.qw = static_cast<float>(cz * cy);
  f.qx = static_cast<float>(-sz * sy);
  f.qy = static_cast<float>(cz * sy);
  f.qz = static_cast<float>(sz * cy);
  f.tracking_valid = 1;
  const auto bytes = live::encode_mocap_frame(f);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(port_);
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to) == static_cast<ssize_t>(bytes.size())) {
    ++sent_;
  } else {
    ++failed_;
  }
}

}  // namespace bb
