#pragma once
/// @file design_page.hpp
/// The design plots as a page (`balancebot design --html FILE`) and as data for the
/// design section of the run report: Bode plots of the loops with their gain and phase
/// margins, the pole-zero map, the root locus of the inner loop and the linear step
/// responses (control/design_plots.hpp computes them). Self-contained like the report.

#include "balancebot/control/design_plots.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

namespace bb {

/// A loop's margins as `balancebot design --json` writes them (null where there is none):
/// gain_margin_abs, gain_margin_db, phase_crossover_radps, phase_margin_deg, gain_crossover_radps.
nlohmann::json loop_margins_json(const LoopMargins& m);

/// The data the page plots: dt, omega (rad/s), loops (key, label, magnitude_db, phase_deg,
/// margins), pole_zero (lists of [re, im]), locus (gains, poles per gain, design_index),
/// step (t, reference, and per controller phi, theta, u).
nlohmann::json design_plots_json(const DesignPlots& p);

/// The standalone design page of the design plots `p`.
std::string render_design_html(const DesignPlots& p, const std::string& title);

/// Writes render_design_html() to `path`. @throws std::runtime_error if the file cannot be written.
void write_design_html(const std::string& path, const DesignPlots& p, const std::string& title);

}  // namespace bb
