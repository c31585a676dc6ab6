#include "balancebot/robot/dsm_uart.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>
#include <utility>

namespace bb {

namespace {

[[noreturn]] void uart_fail(const std::string& device, const char* call, int err) {
  std::string msg = device + ": " + call + ": " + std::strerror(err);
  if (err == EACCES) msg += " (add the user to the dialout group, or run as root)";
  if (err == ENOENT) msg += " (no such device: check the board file's dsm.uart; UART4 is /dev/ttyS4 on every kernel)";
  if (err == ENOTTY) msg += " (not a serial port)";
  throw DsmUartError(msg);
}

}  // namespace

DsmUart::DsmUart(std::string device) : device_(std::move(device)) {
  fd_ = ::open(device_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) uart_fail(device_, "open", errno);
  termios tio{};
  if (::tcgetattr(fd_, &tio) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    uart_fail(device_, "tcgetattr", err);
  }
  ::cfmakeraw(&tio);  // no echo, no canonical mode, no signals, no CR/NL mapping, 8 bits
  tio.c_cflag &= ~static_cast<tcflag_t>(PARENB | CSTOPB | CSIZE | CRTSCTS);
  tio.c_cflag |= CS8 | CREAD | CLOCAL;
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;  // with O_NONBLOCK: read returns what is there
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, B115200) != 0 || ::cfsetospeed(&tio, B115200) != 0 ||
      ::tcsetattr(fd_, TCSANOW, &tio) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    uart_fail(device_, "tcsetattr (115200 8N1 raw)", err);
  }
  termios check{};
  if (::tcgetattr(fd_, &check) != 0 || ::cfgetispeed(&check) != B115200 || (check.c_cflag & CSIZE) != CS8) {
    ::close(fd_);
    fd_ = -1;
    throw DsmUartError(device_ + ": the port did not accept 115200 8N1");
  }
  ::tcflush(fd_, TCIFLUSH);
}

DsmUart::~DsmUart() {
  if (fd_ >= 0) ::close(fd_);
}

DsmUart::DsmUart(DsmUart&& other) noexcept : device_(std::move(other.device_)), fd_(std::exchange(other.fd_, -1)) {}

DsmUart& DsmUart::operator=(DsmUart&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    device_ = std::move(other.device_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

long DsmUart::read_some(std::span<std::uint8_t> out) noexcept {
  for (;;) {
    const ssize_t n = ::read(fd_, out.data(), out.size());
    if (n > 0) return static_cast<long>(n);
    if (n == 0) {
      // With VMIN = 0, "nothing waiting" and a hung-up line (adapter
      // unplugged, pseudo-terminal closed) both read 0: ask poll which.
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 0) > 0 && (p.revents & (POLLHUP | POLLERR))) return -EIO;
      return 0;
    }
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return 0;
    return -static_cast<long>(errno);
  }
}

void DsmUart::flush_input() noexcept { ::tcflush(fd_, TCIFLUSH); }

}  // namespace bb
