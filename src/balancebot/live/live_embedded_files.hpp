#pragma once
/// @file live_embedded_files.hpp
/// The built-in live page (web/live/: index.html, live.js, live.css), compiled
/// into the program at build time by cmake/embed_files.cmake, like the report's
/// files (io/embedded_files.hpp). uPlot is not repeated here: the live server
/// serves the copy the report embeds.

#include <string_view>

namespace bb::live {

/// The contents of `name` (its path under web/live/, e.g. "live.js"); empty if unknown.
std::string_view live_embedded_file(std::string_view name);

}  // namespace bb::live
