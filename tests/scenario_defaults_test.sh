#!/usr/bin/env bash
# Scenario option defaults asserted by their effect (issue 16): a run without
# the option is the same run, bit for bit, as one with the documented default
# given explicitly (docs/simulator.md), and a different value gives a different run.
#   push: --impulse 0.2 N s
set -uo pipefail
BIN=${1:?usage: scenario_defaults_test.sh path/to/balancebot}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail=0
run() { "$BIN" sim --scenario "$1" --out "$TMP/$2" "${@:3}" > /dev/null || { echo "FAIL: sim --scenario $1 ${*:3}"; exit 1; }; }
run push default
run push explicit --impulse 0.2
run push other --impulse 0.21
cmp -s "$TMP/default/telemetry.csv" "$TMP/explicit/telemetry.csv" ||
  { echo "FAIL: push without --impulse differs from --impulse 0.2 (the documented default)"; fail=1; }
cmp -s "$TMP/default/telemetry.csv" "$TMP/other/telemetry.csv" &&
  { echo "FAIL: push with --impulse 0.21 is the same run as the default: the test cannot tell"; fail=1; }
[ $fail -eq 0 ] && echo "scenario defaults: push's --impulse default is 0.2 N s by its effect"
exit $fail
