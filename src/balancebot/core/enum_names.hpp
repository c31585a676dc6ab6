#pragma once
/// @file enum_names.hpp
/// An enum's names, declared once beside it: the text a configuration key, an
/// option, summary.json and a message use for each value, both ways.
///
///   inline constexpr EnumNames<OdometryModel, 3> kOdometryModelNames{{{
///       {"arc", OdometryModel::arc}, {"icr", OdometryModel::icr}, {"gyro", OdometryModel::gyro}}}};

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bb {

template <class E, std::size_t N>
struct EnumNames {
  std::array<std::pair<const char*, E>, N> names;

  /// The value's name ("?" for one not in the table).
  [[nodiscard]] constexpr std::string_view name(E value) const {
    for (const auto& [n, v] : names)
      if (v == value) return n;
    return "?";
  }
  /// The value of that name, or nullopt.
  [[nodiscard]] constexpr std::optional<E> parse(std::string_view text) const {
    for (const auto& [n, v] : names)
      if (text == n) return v;
    return std::nullopt;
  }
  /// Every name, in the table's order (a command line's list of choices).
  [[nodiscard]] std::vector<std::string> all() const {
    std::vector<std::string> out;
    for (const auto& entry : names) out.emplace_back(entry.first);
    return out;
  }
  /// "a, b or c", for a message.
  [[nodiscard]] std::string alternatives() const {
    std::string out;
    for (std::size_t i = 0; i < N; ++i) out += std::string(i == 0 ? "" : i + 1 == N ? " or " : ", ") + names[i].first;
    return out;
  }
};

}  // namespace bb
