#pragma once
/// @file suggest.hpp
/// "Did you mean ...?" for misspelt names (subcommands, options, scenarios,
/// missions, fault kinds): the closest candidate by edit distance.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bb {

/// Levenshtein distance (insertions, deletions, substitutions; each 1).
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The candidate closest to `word`, if it is close enough to be a likely
/// misspelling: at most max(1, |word| / 3) edits, or `word` is a prefix of
/// exactly one candidate. Ties go to the first candidate.
std::optional<std::string> closest_match(std::string_view word, const std::vector<std::string>& candidates);

/// "; did you mean 'X'?" for closest_match, or "".
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace bb
