#pragma once
/// @file embedded_files.hpp
/// Files compiled into the program at build time (cmake/embed_files.cmake):
/// the HTML report's template, script and style from web/report/, and the
/// uPlot charting library installed there by `npm ci`.

#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>

namespace bb {

/// The contents of the embedded file `name` (its path under web/report/, e.g.
/// "report.js" or "node_modules/uplot/dist/uPlot.iife.min.js"); empty if unknown.
std::string_view embedded_file(std::string_view name);

/// One placeholder of a page template and the embedded file that replaces it.
struct PagePart {
  std::string_view placeholder;  ///< e.g. "/*@BB_UPLOT_JS@*/"
  std::string_view file;         ///< embedded file name, e.g. "node_modules/uplot/dist/uPlot.iife.min.js"
};

/// A self-contained HTML page (the run report, the sweep page, the design
/// page): the embedded template `template_name` with each part's placeholder
/// replaced once by its embedded file, then "/*@BB_DATA@*/" by `json` made
/// safe inside <script> ("</" written "<\/", which JSON reads the same), last,
/// so that no placeholder text inside the data is ever replaced.
/// @throws std::logic_error naming the template and the missing file or
///         placeholder (a fault of the build, not of the input).
std::string embedded_page(std::string_view template_name, std::initializer_list<PagePart> parts, std::string json);

}  // namespace bb
