#!/usr/bin/env bash
# telemetry.mcap read back with the reference MCAP reader from npm (@mcap/core,
# in web/report/node_modules): schemas, channels, statistics and per-topic
# message counts and contents against telemetry.csv.
set -euo pipefail
BIN=${1:?usage: mcap_test.sh path/to/balancebot}
ROOT=$(pwd)
command -v node >/dev/null || { echo "node is missing: run scripts/install-deps.sh"; exit 1; }
[[ -d "$ROOT/web/report/node_modules/@mcap/core" ]] || { echo "@mcap/core is missing: run scripts/install-deps.sh"; exit 1; }
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
# A run long enough for several chunks, and one that drives and falls.
"$BIN" sim --scenario open-loop --duty 0 --duration 30 --mcap --out "$TMP/quiet" >/dev/null
node "$ROOT/web/report/tests/mcap_check.mjs" "$TMP/quiet"
"$BIN" sim --scenario open-loop --duty 0.3 --turn-duty 0.1 --mcap --out "$TMP/curve" >/dev/null
node "$ROOT/web/report/tests/mcap_check.mjs" "$TMP/curve"
for sc in step-position square; do
  "$BIN" sim --scenario "$sc" --mcap --out "$TMP/$sc" >/dev/null
  node "$ROOT/web/report/tests/mcap_check.mjs" "$TMP/$sc"
done
# `balancebot report --mcap` converts an existing log the same way.
rm "$TMP/curve/telemetry.mcap"
"$BIN" report "$TMP/curve" --mcap >/dev/null
node "$ROOT/web/report/tests/mcap_check.mjs" "$TMP/curve"
echo "mcap test passed"
