#pragma once
/// @file dsm_calibration_file.hpp
/// The DSM calibration file `balancebot rc-calibrate` writes (YAML):
///
///     resolution: 2048            # informational: what the receiver sent
///     channels:                   # DSM channel id -> positions [11-bit counts]
///       0: {min: 342, center: 1024, max: 1706}
///       2: {min: 350, center: 1020, max: 1700, reverse: true}
///     map: {throttle: 2, turn: 1, arm: 4, mode: 5, aux1: 0, aux2: 3}
///
/// Channels not listed keep the defaults (DsmChannelCalibration); `map` is
/// optional (default: DsmCalibration::map; -1 = slot unused). A bad file is
/// refused with file, line, key and reason.

#include "balancebot/robot/dsm.hpp"

#include <stdexcept>
#include <string>

namespace bb {

struct DsmCalibrationError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// @throws DsmCalibrationError ("FILE:LINE:COL: channels.3.max: must be below 2047, got 3000").
DsmCalibration load_dsm_calibration(const std::string& path);
/// Parses YAML text; `source` names it in errors.
DsmCalibration parse_dsm_calibration(const std::string& text, const std::string& source);

/// The YAML text of a calibration (with a comment header); `seen_mask` limits
/// `channels` to those ids (0 = all), `resolution` is recorded for reference.
std::string format_dsm_calibration(const DsmCalibration& cal, std::uint16_t seen_mask = 0,
                                   DsmResolution resolution = DsmResolution::kUnknown);

/// Writes format_dsm_calibration() to `path` atomically (temporary file + rename).
/// @throws DsmCalibrationError naming the path and errno text.
void save_dsm_calibration(const std::string& path, const DsmCalibration& cal, std::uint16_t seen_mask = 0,
                          DsmResolution resolution = DsmResolution::kUnknown);

}  // namespace bb
