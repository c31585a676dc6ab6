#pragma once
/// @file param_visitor.hpp
/// Parameters are declared once, with unit, valid range and documentation, in a
/// `visit(V&)` member of each configuration section. The same declaration drives
/// loading and validation (config/config.cpp), writing the seed YAML file, and the
/// reference page docs/configuration.md. A visitor `V` provides:
///
///   v.num(key, double&, unit, Range, doc)        finite real number in Range
///   v.integer(key, int&, unit, Range, doc)       integer in Range
///   v.flag(key, bool&, doc)                      true/false
///   v.text(key, std::string&, doc)               free text (file names)
///   v.choice(key, E&, {{"name", E::value}, ...}, doc)   one of a set of names
///   v.matrix(key, Eigen::Matrix<double,N,N>&, unit, doc) N x N matrix, or a list
///                                                of N numbers meaning its diagonal
///   v.section(key, S&, doc, Presence)            nested map, S has visit(V&)
///
/// In a section declared Presence::optional every key may be left out of a file
/// and keeps its default; in a required section every key must be present.

#include <Eigen/Core>

#include <cmath>
#include <initializer_list>
#include <limits>
#include <string>
#include <utility>

namespace bb {

/// The longest time any configuration key takes (an hour): times become
/// control-period counts (hal/backend.hpp seconds_to_ticks), and a finite,
/// modest bound keeps every count far inside an int.
inline constexpr double kMaxConfiguredTimeS = 3600.0;

/// An interval of valid values, open or closed at each end.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_closed = false;
  bool hi_closed = false;

  [[nodiscard]] bool contains(double x) const {
    const bool above = lo_closed ? x >= lo : x > lo;
    const bool below = hi_closed ? x <= hi : x < hi;
    return above && below;
  }
  /// Human text such as "> 0", ">= 0", "in [0, 1]", "any finite value".
  [[nodiscard]] std::string describe() const;

  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), false, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range closed(double a, double b) { return {a, b, true, true}; }
  static Range open_closed(double a, double b) { return {a, b, false, true}; }
  static Range at_least(double a) { return {a, std::numeric_limits<double>::infinity(), true, false}; }
  static Range greater_than(double a) { return {a, std::numeric_limits<double>::infinity(), false, false}; }
};

enum class Presence { required, optional };

template <class E>
using ChoiceList = std::initializer_list<std::pair<const char*, E>>;

}  // namespace bb
