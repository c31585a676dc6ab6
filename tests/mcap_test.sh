#!/usr/bin/env bash
# telemetry.mcap read back with the reference MCAP reader from npm (@mcap/core,
# in web/report/node_modules, zstd through fzstd): schemas, channels,
# compression, statistics, metadata, attachments and per-topic message counts
# and contents against telemetry.csv, summary.json and config.yaml; then
# `balancebot report` from the MCAP file against the report from the CSV, and
# damaged MCAP files refused with a clear error.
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
# A fall (a tip-over on /log) and uncompressed chunks.
"$BIN" sim --scenario push --impulse 1.5 --duration 4 --mcap --mcap-compression none --out "$TMP/fall" >/dev/null
node "$ROOT/web/report/tests/mcap_check.mjs" "$TMP/fall" none
node "$ROOT/web/report/tests/mcap_check.mjs" "$TMP/fall" zstd >/dev/null 2>&1 && { echo "FAIL: the check took uncompressed chunks for zstd"; exit 1; }
jq -e '.safety_log.events | map(.reason) | index("tip_over")' "$TMP/fall/summary.json" >/dev/null || { echo "FAIL: the push did not tip over"; exit 1; }

# The report from the MCAP file alone equals the report from the CSV: the same
# data, metrics, configuration and summary; only the configuration's source differs.
strip_source() { sed 's/"config_source":"[^"]*"//' "$1"; }
for run in fall square; do
  "$BIN" report "$TMP/$run" --out "$TMP/$run-csv.html" >/dev/null
  "$BIN" report "$TMP/$run/telemetry.mcap" --out "$TMP/$run-mcap.html" --json >"$TMP/$run-mcap.json"
  jq -e --arg s "$TMP/$run/telemetry.mcap" '.source == $s and (.run.config_source | endswith("(attachment config.yaml)"))' "$TMP/$run-mcap.json" >/dev/null ||
    { echo "FAIL: report --json from the MCAP: $(cat "$TMP/$run-mcap.json")"; exit 1; }
  cmp -s "$TMP/$run-csv.html" "$TMP/$run-mcap.html" && { echo "FAIL: the configuration's source is not named"; exit 1; }
  cmp <(strip_source "$TMP/$run-csv.html") <(strip_source "$TMP/$run-mcap.html") || { echo "FAIL: $run: the report from the MCAP differs from the CSV's"; exit 1; }
done
# A run directory holding only telemetry.mcap is read from it.
mkdir "$TMP/only"
cp "$TMP/fall/telemetry.mcap" "$TMP/only/"
"$BIN" report "$TMP/only" --json | jq -e --arg s "$TMP/only/telemetry.mcap" '.source == $s and .run.label == "only"' >/dev/null
cmp <(strip_source "$TMP/fall-csv.html" | sed 's/"label":"fall"/"label":"only"/g') <(strip_source "$TMP/only/report.html") ||
  { echo "FAIL: report of a directory with only telemetry.mcap"; exit 1; }
"$BIN" report "$TMP/only" --mcap >"$TMP/out" 2>"$TMP/err" && { echo "FAIL: --mcap from an MCAP was accepted"; exit 1; }
grep -q "^balancebot: report: --mcap writes telemetry.mcap from telemetry.csv" "$TMP/err"

# Damaged MCAP files: exit code 2, a "balancebot: report: FILE: reason" line, no crash.
refused() {  # FILE PATTERN
  local rc=0
  "$BIN" report "$1" --out "$TMP/x.html" >"$TMP/out" 2>"$TMP/err" || rc=$?
  [[ $rc == 2 ]] || { echo "FAIL: report $1 exited $rc: $(cat "$TMP/err")"; exit 1; }
  grep -q "^balancebot: $1: $2" "$TMP/err" || { echo "FAIL: report $1 said: $(cat "$TMP/err")"; exit 1; }
}
M="$TMP/fall/telemetry.mcap"
SIZE=$(stat -c %s "$M")
head -c $((SIZE / 2)) "$M" >"$TMP/half.mcap"
refused "$TMP/half.mcap" "record 0x06 at byte [0-9]* is [0-9]* bytes long, but the file ends at byte $((SIZE / 2)) (truncated?)"
head -c $((SIZE - 20)) "$M" >"$TMP/tail.mcap"
refused "$TMP/tail.mcap" "no Footer and closing magic after the DataEnd record (truncated?)"
cp "$M" "$TMP/flip.mcap"
printf '\x00' | dd of="$TMP/flip.mcap" bs=1 seek=$((SIZE / 3)) conv=notrunc status=none
refused "$TMP/flip.mcap" ".*\(CRC mismatch\|needs\|truncated\|is not\)"
printf 'not an mcap' >"$TMP/text.mcap"
rc=0; "$BIN" report "$TMP/text.mcap" 2>"$TMP/err" >/dev/null || rc=$?
[[ $rc == 2 ]] && grep -q "^balancebot: report: $TMP/text.mcap is neither a run directory nor an MCAP file" "$TMP/err" ||
  { echo "FAIL: a text file as MCAP: $rc $(cat "$TMP/err")"; exit 1; }
# `balancebot report --mcap` converts an existing log the same way.
rm "$TMP/curve/telemetry.mcap"
"$BIN" report "$TMP/curve" --mcap >/dev/null
node "$ROOT/web/report/tests/mcap_check.mjs" "$TMP/curve"
echo "mcap test passed"
