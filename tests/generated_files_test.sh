#!/usr/bin/env bash
# config/seed.yaml and docs/configuration.md must match what the program
# generates from its parameter declarations (scripts/gen-docs.sh).
set -euo pipefail
BIN=$1
fail=0
if ! diff -u config/seed.yaml <("$BIN" config); then
  echo "config/seed.yaml is stale: run scripts/gen-docs.sh"; fail=1
fi
if ! diff -u docs/configuration.md <(cat docs/configuration.md.in; "$BIN" config --reference); then
  echo "docs/configuration.md is stale: run scripts/gen-docs.sh"; fail=1
fi
if ! diff -u docs/telemetry.md <(cat docs/telemetry.md.in; "$BIN" config --telemetry); then
  echo "docs/telemetry.md is stale: run scripts/gen-docs.sh"; fail=1
fi
# Every column of the program is in the document, each exactly once.
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$BIN" sim --scenario fall --initial-tilt 0.3 --out "$out" >/dev/null
IFS=, read -ra header < "$out/telemetry.csv"
for c in "${header[@]}"; do
  n=$(sed -n '/^## Columns/,$p' docs/telemetry.md | grep -c "^| [0-9]* | \`$c\` |" || true)
  if [[ "$n" != 1 ]]; then echo "telemetry column $c appears $n times in docs/telemetry.md"; fail=1; fi
done
# The shipped file loads and equals the built-in default.
diff -u <("$BIN" config) <("$BIN" config --config config/seed.yaml) || fail=1
# --json gives the same configuration as JSON, with --set applied.
json=$("$BIN" config --json --set control.dt_s=0.005)
if ! grep -q '"dt_s": 0.005' <<<"$json"; then
  echo "config --json does not show the --set value"; fail=1
fi
exit $fail
