#pragma once
/// @file dsm_uart.hpp
/// The serial port a DSM satellite receiver is wired to (on the BeagleBone
/// Blue: UART4, RX only, /dev/ttyS4 or the /dev/ttyO4 link), opened once with
/// termios: 115200 baud, 8 data bits, no parity, 1 stop bit, raw (no line
/// discipline processing, no flow control), non-blocking reads.

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>

namespace bb {

/// Opening or configuring the port failed: names the device and the errno text.
struct DsmUartError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class DsmUart {
 public:
  /// Opens and configures `device`.
  /// @throws DsmUartError naming the device, the failing call and errno text
  ///         (e.g. "/dev/ttyS4: open: Permission denied (add the user to the dialout group)").
  explicit DsmUart(std::string device);
  ~DsmUart();
  DsmUart(const DsmUart&) = delete;
  DsmUart& operator=(const DsmUart&) = delete;
  DsmUart(DsmUart&& other) noexcept;
  DsmUart& operator=(DsmUart&& other) noexcept;

  /// Reads what is waiting, without blocking. Returns the number of bytes
  /// (0 when nothing is waiting) or -errno on a read error (-EIO when the line
  /// hung up: a USB adapter unplugged, a pseudo-terminal's other side closed). No allocation.
  long read_some(std::span<std::uint8_t> out) noexcept;

  /// Discards bytes received but not read.
  void flush_input() noexcept;

  [[nodiscard]] int fd() const { return fd_; }
  [[nodiscard]] const std::string& device() const { return device_; }

 private:
  std::string device_;
  int fd_ = -1;
};

}  // namespace bb
