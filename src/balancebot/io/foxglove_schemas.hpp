#pragma once
/// @file foxglove_schemas.hpp
/// The Foxglove JSON schemas the MCAP export writes (foxglove.PoseInFrame,
/// foxglove.FrameTransform, foxglove.Log), compiled in from
/// src/balancebot/io/foxglove/*.json: copies of the npm package
/// @foxglove/schemas (web/report/package-lock.json) made by
/// scripts/foxglove-schemas.mjs, which tests/foxglove_schemas_test.sh runs with
/// --check so the copies cannot drift from the package.

#include <string_view>

namespace bb {

/// The schema file `name` ("PoseInFrame.json", "FrameTransform.json", "Log.json"); empty if unknown.
std::string_view foxglove_schema_file(std::string_view name);

}  // namespace bb
