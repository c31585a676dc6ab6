#pragma once
/// @file token.hpp
/// The live server's per-run access token and the checks around it
/// (docs/live.md, "Security"). Pure functions: no sockets.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace bb::live {

/// 128 random bits from /dev/urandom (std::random_device if it cannot be
/// read), as 32 lower-case hex digits. @throws std::runtime_error if neither
/// source gives entropy.
std::string make_token();

/// True iff a == b. The time taken depends only on the lengths, never on where
/// the strings first differ (no early exit), so a remote client cannot find
/// the token byte by byte from response times.
bool constant_time_equal(std::string_view a, std::string_view b) noexcept;

/// The value of query parameter `key` in an HTTP request target such as
/// "/?token=abc&x=1"; nullopt if absent. Percent-escapes are not decoded (a
/// token is hex).
std::optional<std::string_view> query_parameter(std::string_view target, std::string_view key);

/// The value of cookie `name` in a Cookie header ("a=1; bb_live_token=..").
std::optional<std::string_view> cookie_value(std::string_view cookie_header, std::string_view name);

/// The path of a request target, without the query ("/live.js?token=x" -> "/live.js").
std::string_view target_path(std::string_view target);

/// True for an IPv4 127.0.0.0/8 or IPv6 ::1 address literal ("localhost" is
/// not an address: resolve names before asking).
bool is_loopback_address(std::string_view address);

/// Splits "ADDR:PORT" or "[v6]:PORT" into address and port. @throws
/// std::invalid_argument with the reason (missing port, port not in 0..65535).
struct ListenAddress {
  std::string address;
  std::uint16_t port = 0;
};
ListenAddress parse_listen_address(std::string_view text);

}  // namespace bb::live
