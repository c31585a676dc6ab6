#!/usr/bin/env bash
# Regenerates the files that are produced from the parameter declarations:
# config/seed.yaml and docs/configuration.md, and from the telemetry column
# table: docs/telemetry.md. Run after changing a parameter or a column.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${1:-build/balancebot}
"$BIN" config > config/seed.yaml
{ cat docs/configuration.md.in; "$BIN" config --reference; } > docs/configuration.md
{ cat docs/telemetry.md.in; "$BIN" config --telemetry; } > docs/telemetry.md
