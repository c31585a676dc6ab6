#pragma once
/// @file test_thrown.hpp
/// Tests only: the message of what a call throws, for the tests that check
/// how a bad input is refused.

#include <string>
#include <utility>

namespace bb {

/// what() of the `E` that `f()` throws; `if_none` when it returns.
template <class E, class F>
std::string what_thrown(F&& f, const std::string& if_none = "") {
  try {
    std::forward<F>(f)();
  } catch (const E& e) {
    return e.what();
  }
  return if_none;
}

}  // namespace bb
