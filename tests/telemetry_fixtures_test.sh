#!/usr/bin/env bash
# Every scenario run through the runtime and the simulator backend writes, for
# the same seed, the recorded telemetry bytes (first those the simulator wrote
# before the tick loop moved into runtime/; recorded again on the corrected
# plant and the redesigned controllers): each case of tests/fixtures/telemetry_cases.txt,
# projected onto the columns recorded then, must hash to the recorded SHA-256
# (tests/fixtures/telemetry_hashes.txt, made by
# tools/fixtures/record_telemetry_hashes.sh). Columns added since are not compared.
set -euo pipefail
BIN=$(realpath "$1")
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
declare -A sums cols
while IFS='|' read -r name sum columns; do
  [[ -z "$name" || "$name" == \#* ]] && continue
  sums[$name]=$sum
  cols[$name]=$columns
done < tests/fixtures/telemetry_hashes.txt
pass=0 fail=0
while IFS='|' read -r name args; do
  [[ -z "$name" || "$name" == \#* ]] && continue
  if [[ -z "${sums[$name]:-}" ]]; then
    echo "FAIL $name: no recorded hash"; fail=$((fail + 1)); continue
  fi
  # shellcheck disable=SC2086
  "$BIN" sim $args --out "$tmp/$name" >/dev/null
  got=$(bash tests/fixtures/telemetry_project.sh "$tmp/$name/telemetry.csv" "${cols[$name]}" | sha256sum | cut -d' ' -f1)
  if [[ "$got" == "${sums[$name]}" ]]; then
    pass=$((pass + 1))
  else
    echo "FAIL $name: telemetry differs from the recorded run ($got != ${sums[$name]})"
    fail=$((fail + 1))
  fi
done < tests/fixtures/telemetry_cases.txt
echo "telemetry fixtures: $pass passed, $fail failed"
[[ $fail -eq 0 && $pass -ge 20 ]]
