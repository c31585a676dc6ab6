#pragma once
/// @file ws_test_client.hpp
/// For tests only: a blocking HTTP/1.1 and WebSocket (RFC 6455) client on
/// plain POSIX sockets, written apart from the server's library so the tests
/// check the server against an independent implementation of the framing.
/// Loopback only, timeouts on every read.

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>

namespace bb::live::test {

class TcpClient {
 public:
  explicit TcpClient(std::uint16_t port, int rcvbuf = 0) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (fd_ < 0) throw std::runtime_error("socket");
    if (rcvbuf > 0) ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) throw std::runtime_error("connect");
  }
  ~TcpClient() {
    if (fd_ >= 0) ::close(fd_);
  }
  TcpClient(const TcpClient&) = delete;
  TcpClient& operator=(const TcpClient&) = delete;

  void send_all(const std::string& s) {
    std::size_t off = 0;
    while (off < s.size()) {
      const ssize_t n = ::send(fd_, s.data() + off, s.size() - off, MSG_NOSIGNAL);
      if (n <= 0) throw std::runtime_error("send");
      off += static_cast<std::size_t>(n);
    }
  }
  /// Up to `n` bytes, waiting at most timeout_ms; "" on close or timeout.
  std::string recv_some(std::size_t n, int timeout_ms = 3000) {
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return {};
    std::string buf(n, '\0');
    const ssize_t r = ::recv(fd_, buf.data(), n, 0);
    if (r <= 0) return {};
    buf.resize(static_cast<std::size_t>(r));
    return buf;
  }
  bool recv_exact(std::string& out, std::size_t n, int timeout_ms = 3000) {
    while (pending_.size() < n) {
      const std::string more = recv_some(65536, timeout_ms);
      if (more.empty()) return false;
      pending_ += more;
    }
    out = pending_.substr(0, n);
    pending_.erase(0, n);
    return true;
  }
  /// Reads a whole HTTP response (headers + Content-Length body).
  std::string http_response(int timeout_ms = 3000) {
    for (;;) {
      const auto end = pending_.find("\r\n\r\n");
      if (end != std::string::npos) {
        std::size_t len = 0;
        const auto cl = pending_.find("Content-Length: ");
        if (cl != std::string::npos && cl < end) len = std::stoul(pending_.substr(cl + 16));
        const std::size_t total = end + 4 + len;
        std::string body;
        if (!recv_exact(body, total, timeout_ms)) return {};
        return body;
      }
      const std::string more = recv_some(65536, timeout_ms);
      if (more.empty()) return pending_;
      pending_ += more;
    }
  }
  /// True once the server has closed the connection (end of stream or reset),
  /// reading and discarding what it sends meanwhile; false if it is still
  /// open after timeout_ms.
  bool closed_within(int timeout_ms) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now()).count();
      if (left <= 0) return false;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, static_cast<int>(left)) <= 0) continue;
      char buf[4096];
      const ssize_t r = ::recv(fd_, buf, sizeof buf, 0);
      if (r <= 0) return true;
    }
  }
  std::string& pending() { return pending_; }
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
  std::string pending_;
};

inline std::string http_get(std::uint16_t port, const std::string& target, const std::string& extra_headers = "",
                            const std::string& host = "") {
  TcpClient c(port);
  c.send_all("GET " + target + " HTTP/1.1\r\nHost: " + (host.empty() ? "127.0.0.1:" + std::to_string(port) : host) +
             "\r\n" + extra_headers + "Connection: close\r\n\r\n");
  return c.http_response();
}

inline int http_status(const std::string& response) {
  if (response.size() < 12 || response.compare(0, 5, "HTTP/") != 0) return -1;
  return std::stoi(response.substr(9, 3));
}

struct WsFrame {
  int opcode = 0;  ///< 1 text, 2 binary, 8 close
  std::string data;
};

class WsClient {
 public:
  /// Connects and upgrades; `status` is the HTTP status of the answer (101 on success).
  /// `extra_headers`: whole header lines, each ending in "\r\n" (e.g. an Origin).
  WsClient(std::uint16_t port, const std::string& target, const std::string& protocol = "foxglove.websocket.v1",
           int rcvbuf = 0, const std::string& extra_headers = "")
      : tcp_(port, rcvbuf) {
    std::string req = "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
                      "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n"
                      "Sec-WebSocket-Version: 13\r\n";
    if (!protocol.empty()) req += "Sec-WebSocket-Protocol: " + protocol + "\r\n";
    tcp_.send_all(req + extra_headers + "\r\n");
    for (;;) {
      const auto end = tcp_.pending().find("\r\n\r\n");
      if (end != std::string::npos) {
        response_ = tcp_.pending().substr(0, end + 4);
        tcp_.pending().erase(0, end + 4);
        break;
      }
      const std::string more = tcp_.recv_some(65536);
      if (more.empty()) break;
      tcp_.pending() += more;
    }
    status_ = http_status(response_);
  }

  int status() const { return status_; }
  const std::string& response() const { return response_; }

  void send(int opcode, const std::string& payload) {
    std::string f;
    f.push_back(static_cast<char>(0x80 | opcode));
    const std::size_t n = payload.size();
    if (n < 126) {
      f.push_back(static_cast<char>(0x80 | n));
    } else if (n < 65536) {
      f.push_back(static_cast<char>(0x80 | 126));
      f.push_back(static_cast<char>((n >> 8) & 0xff));
      f.push_back(static_cast<char>(n & 0xff));
    } else {
      f.push_back(static_cast<char>(0x80 | 127));
      for (int i = 7; i >= 0; --i) f.push_back(static_cast<char>((static_cast<std::uint64_t>(n) >> (8 * i)) & 0xff));
    }
    const unsigned char mask[4] = {0x12, 0x34, 0x56, 0x78};
    for (unsigned char m : mask) f.push_back(static_cast<char>(m));
    for (std::size_t i = 0; i < n; ++i) f.push_back(static_cast<char>(payload[i] ^ static_cast<char>(mask[i % 4])));
    tcp_.send_all(f);
  }
  void send_text(const std::string& s) { send(1, s); }
  void send_binary(const std::string& s) { send(2, s); }

  /// The next frame, or nullopt on timeout / close of the TCP stream.
  std::optional<WsFrame> recv(int timeout_ms = 3000) {
    std::string h;
    if (!tcp_.recv_exact(h, 2, timeout_ms)) return std::nullopt;
    WsFrame f;
    f.opcode = static_cast<unsigned char>(h[0]) & 0x0f;
    std::uint64_t n = static_cast<unsigned char>(h[1]) & 0x7f;
    std::string ext;
    if (n == 126) {
      if (!tcp_.recv_exact(ext, 2, timeout_ms)) return std::nullopt;
      n = (static_cast<std::uint64_t>(static_cast<unsigned char>(ext[0])) << 8) | static_cast<unsigned char>(ext[1]);
    } else if (n == 127) {
      if (!tcp_.recv_exact(ext, 8, timeout_ms)) return std::nullopt;
      n = 0;
      for (int i = 0; i < 8; ++i) n = (n << 8) | static_cast<unsigned char>(ext[static_cast<std::size_t>(i)]);
    }
    if (!tcp_.recv_exact(f.data, static_cast<std::size_t>(n), timeout_ms)) return std::nullopt;
    return f;
  }
  /// Reads frames for `ms`, answering each ping with its pong (as a browser
  /// does by itself); false if the connection closed meanwhile.
  bool answer_pings_for(int ms) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
    while (std::chrono::steady_clock::now() < end) {
      auto f = recv(50);
      if (!f) {
        pollfd p{tcp_.fd(), POLLIN, 0};
        char c = 0;
        if (::poll(&p, 1, 0) > 0 && ::recv(tcp_.fd(), &c, 1, MSG_PEEK) <= 0) return false;
        continue;
      }
      if (f->opcode == 8) return false;
      if (f->opcode == 9) send(10, f->data);
    }
    return true;
  }

  /// The next text frame whose JSON contains `needle`, skipping others.
  std::optional<std::string> recv_text_containing(const std::string& needle, int timeout_ms = 3000) {
    for (int i = 0; i < 10000; ++i) {
      auto f = recv(timeout_ms);
      if (!f) return std::nullopt;
      if (f->opcode == 1 && f->data.find(needle) != std::string::npos) return f->data;
      if (f->opcode == 8) return std::nullopt;
    }
    return std::nullopt;
  }
  TcpClient& tcp() { return tcp_; }

 private:
  TcpClient tcp_;
  std::string response_;
  int status_ = -1;
};

}  // namespace bb::live::test
