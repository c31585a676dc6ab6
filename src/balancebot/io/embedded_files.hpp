#pragma once
/// @file embedded_files.hpp
/// Files compiled into the program at build time (cmake/embed_files.cmake):
/// the HTML report's template, script and style from web/report/, and the
/// uPlot charting library installed there by `npm ci`.

#include <string_view>

namespace bb {

/// The contents of the embedded file `name` (its path under web/report/, e.g.
/// "report.js" or "node_modules/uplot/dist/uPlot.iife.min.js"); empty if unknown.
std::string_view embedded_file(std::string_view name);

}  // namespace bb
