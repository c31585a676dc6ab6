#pragma once
/// @file text.hpp
/// Numbers in text a user reads (messages, progress lines, tables): printf's
/// %g, the shortest of fixed and scientific notation with `significant`
/// digits and no trailing zeros ("2", "0.1", "1.5e-05"), where
/// std::to_string would print "2.000000". (GCC 12 has no <format>.)

#include <string>
#include <vector>

namespace bb {

/// `v` with up to `significant` significant digits (%g); "nan", "inf", "-inf".
std::string num_text(double v, int significant = 6);

/// The shortest text that reads back as exactly `x` (std::to_chars), always
/// with a point or an exponent ("2.0", "0.1", "1e-05") so that YAML reads it
/// back as a float; "nan" if it cannot be written.
std::string format_number(double x);

/// format_number without a trailing ".0" ("2", "0.1"): a bound or a value in a message.
std::string short_number(double x);

/// `v` with exactly `decimals` digits after the point (%.*f), e.g. for a column of times.
std::string fixed_text(double v, int decimals);

}  // namespace bb

namespace bb {

/// A CSV header's columns checked for a name given twice (a reader would
/// otherwise take one of them without a word): "" when every name is
/// unique, else "column 'NAME' appears twice in the header (columns I and J)",
/// counted from 1.
std::string repeated_column(const std::vector<std::string>& header);

}  // namespace bb
