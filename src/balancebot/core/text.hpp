#pragma once
/// @file text.hpp
/// Numbers in text a user reads (messages, progress lines, tables): printf's
/// %g, the shortest of fixed and scientific notation with `significant`
/// digits and no trailing zeros ("2", "0.1", "1.5e-05"), where
/// std::to_string would print "2.000000". (GCC 12 has no <format>.)

#include <string>

namespace bb {

/// `v` with up to `significant` significant digits (%g); "nan", "inf", "-inf".
std::string num_text(double v, int significant = 6);

/// `v` with exactly `decimals` digits after the point (%.*f), e.g. for a column of times.
std::string fixed_text(double v, int decimals);

}  // namespace bb
