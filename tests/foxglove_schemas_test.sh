#!/usr/bin/env bash
# The Foxglove JSON schemas compiled into the program (src/balancebot/io/foxglove/)
# equal those of the npm package @foxglove/schemas in web/report/node_modules,
# and the MCAP export writes them byte for byte.
set -euo pipefail
BIN=${1:?usage: foxglove_schemas_test.sh path/to/balancebot}
ROOT=$(pwd)
command -v node >/dev/null || { echo "node is missing: run scripts/install-deps.sh"; exit 1; }
[[ -d "$ROOT/web/report/node_modules/@foxglove/schemas" ]] || { echo "@foxglove/schemas is missing: run scripts/install-deps.sh"; exit 1; }
node "$ROOT/scripts/foxglove-schemas.mjs" --check
# The check is not blind: a copy changed by one character is reported.
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
mkdir -p "$TMP/scripts" "$TMP/src/balancebot/io/foxglove" "$TMP/web/report"
cp "$ROOT/scripts/foxglove-schemas.mjs" "$TMP/scripts/"
cp "$ROOT/web/report/package.json" "$TMP/web/report/"
ln -s "$ROOT/web/report/node_modules" "$TMP/web/report/node_modules"
cp "$ROOT"/src/balancebot/io/foxglove/*.json "$TMP/src/balancebot/io/foxglove/"
sed -i 's/"Log message"/"Log messages"/' "$TMP/src/balancebot/io/foxglove/Log.json"
if node "$TMP/scripts/foxglove-schemas.mjs" --check 2>"$TMP/err"; then
  echo "FAIL: a changed Log.json passed the check"; exit 1
fi
grep -q "Log.json differs from @foxglove/schemas" "$TMP/err" || { echo "FAIL: unexpected message: $(cat "$TMP/err")"; exit 1; }
# The program writes the committed copies (mcap_check.mjs compares the MCAP's
# schemas with the package's objects).
"$BIN" sim --scenario push --duration 3 --mcap --out "$TMP/run" >/dev/null
node "$ROOT/web/report/tests/mcap_check.mjs" "$TMP/run" >/dev/null
echo "foxglove schemas test passed"
