#include "balancebot/live/token.hpp"

#include <array>
#include <charconv>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <system_error>

#include <arpa/inet.h>

namespace bb::live {

std::string make_token() {
  std::array<unsigned char, 16> bytes{};
  bool ok = false;
  if (std::FILE* f = std::fopen("/dev/urandom", "rb")) {
    ok = std::fread(bytes.data(), 1, bytes.size(), f) == bytes.size();
    std::fclose(f);
  }
  if (!ok) {
    std::random_device rd;  // throws std::system_error (a runtime_error) if it has no source
    for (std::size_t i = 0; i < bytes.size(); i += 4) {
      const auto v = rd();
      for (std::size_t k = 0; k < 4; ++k) bytes[i + k] = static_cast<unsigned char>((v >> (8 * k)) & 0xffu);
    }
  }
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(32);
  for (const unsigned char b : bytes) {
    out.push_back(kHex[b >> 4]);
    out.push_back(kHex[b & 0x0f]);
  }
  return out;
}

bool constant_time_equal(std::string_view a, std::string_view b) noexcept {
  // Compare every byte of the longer string; a length mismatch still walks it.
  const std::size_t n = a.size() > b.size() ? a.size() : b.size();
  unsigned diff = a.size() == b.size() ? 0u : 1u;
  for (std::size_t i = 0; i < n; ++i) {
    const auto x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0u;
    const auto y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0u;
    diff |= x ^ y;
  }
  return diff == 0;
}

std::optional<std::string_view> query_parameter(std::string_view target, std::string_view key) {
  const auto q = target.find('?');
  if (q == std::string_view::npos) return std::nullopt;
  std::string_view rest = target.substr(q + 1);
  const auto hash = rest.find('#');
  if (hash != std::string_view::npos) rest = rest.substr(0, hash);
  while (!rest.empty()) {
    const auto amp = rest.find('&');
    const std::string_view pair = rest.substr(0, amp);
    const auto eq = pair.find('=');
    if (pair.substr(0, eq) == key) return eq == std::string_view::npos ? std::string_view{} : pair.substr(eq + 1);
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
  return std::nullopt;
}

std::optional<std::string_view> cookie_value(std::string_view header, std::string_view name) {
  while (!header.empty()) {
    const auto semi = header.find(';');
    std::string_view item = header.substr(0, semi);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    const auto eq = item.find('=');
    if (eq != std::string_view::npos && item.substr(0, eq) == name) return item.substr(eq + 1);
    if (semi == std::string_view::npos) break;
    header = header.substr(semi + 1);
  }
  return std::nullopt;
}

std::string_view target_path(std::string_view target) {
  const auto q = target.find_first_of("?#");
  return q == std::string_view::npos ? target : target.substr(0, q);
}

bool is_loopback_address(std::string_view address) {
  const std::string a(address);
  in_addr v4{};
  if (inet_pton(AF_INET, a.c_str(), &v4) == 1) return (ntohl(v4.s_addr) >> 24) == 127u;
  in6_addr v6{};
  if (inet_pton(AF_INET6, a.c_str(), &v6) == 1) {
    static const in6_addr loop = IN6ADDR_LOOPBACK_INIT;
    bool same = true;
    for (int i = 0; i < 16; ++i) same = same && v6.s6_addr[i] == loop.s6_addr[i];
    return same;
  }
  return false;
}

ListenAddress parse_listen_address(std::string_view text) {
  ListenAddress out;
  std::string_view port_text;
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string_view::npos || close + 1 >= text.size() || text[close + 1] != ':')
      throw std::invalid_argument("listen address \"" + std::string(text) + "\": expected [IPv6]:PORT");
    out.address = std::string(text.substr(1, close - 1));
    port_text = text.substr(close + 2);
  } else {
    const auto colon = text.rfind(':');
    if (colon == std::string_view::npos || colon == 0)
      throw std::invalid_argument("listen address \"" + std::string(text) + "\": expected ADDR:PORT");
    out.address = std::string(text.substr(0, colon));
    port_text = text.substr(colon + 1);
  }
  unsigned port = 0;
  const auto* end = port_text.data() + port_text.size();
  const auto [ptr, ec] = std::from_chars(port_text.data(), end, port);
  if (port_text.empty() || ec != std::errc() || ptr != end || port > 65535)
    throw std::invalid_argument("listen address \"" + std::string(text) + "\": port must be an integer in [0, 65535]");
  in_addr v4{};
  in6_addr v6{};
  if (inet_pton(AF_INET, out.address.c_str(), &v4) != 1 && inet_pton(AF_INET6, out.address.c_str(), &v6) != 1)
    throw std::invalid_argument("listen address \"" + std::string(text) + "\": \"" + out.address +
                                "\" is not an IPv4 or IPv6 address");
  out.port = static_cast<std::uint16_t>(port);
  return out;
}

}  // namespace bb::live
