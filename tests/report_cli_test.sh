#!/usr/bin/env bash
# `balancebot report` and `balancebot compare` at the command line: outputs,
# JSON, damaged logs read up to the damage, and bad input refused with exit 2.
set -euo pipefail
BIN=${1:?usage: report_cli_test.sh path/to/balancebot}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$BIN" sim --scenario open-loop --duty 0 --duration 2 --out "$TMP/a" >/dev/null
"$BIN" sim --scenario open-loop --duty 0.2 --out "$TMP/b" >/dev/null
for f in telemetry.csv summary.json config.yaml report.html; do [[ -s "$TMP/a/$f" ]] || fail "sim did not write $f"; done
grep -q '"report_html"' "$TMP/a/summary.json" || fail "summary.json does not list report.html in outputs"

# report: rows as in the CSV (header + 201 rows for 2 s at 100 Hz)
out=$("$BIN" report "$TMP/a" --json)
grep -q '"rows": 201' <<<"$out" || fail "report --json: $out"
"$BIN" report "$TMP/a" --out "$TMP/elsewhere.html" --title "My run" >/dev/null
grep -q '"title":"My run"' "$TMP/elsewhere.html" || fail "--title not in the page"

# a damaged log: read up to the damage, the warning names the line
sed -i '51s/^[^,]*,/xx,/' "$TMP/a/telemetry.csv"
err=$("$BIN" report "$TMP/a" 2>&1 >/dev/null)
grep -q 'telemetry.csv:51: column t' <<<"$err" || fail "no warning naming line 51: $err"
out=$("$BIN" report "$TMP/a" --json 2>/dev/null)
grep -q '"rows": 49' <<<"$out" || fail "damaged log: expected the 49 rows before line 51: $out"
grep -q '"stopped_early": true' <<<"$out" || fail "damaged log not flagged: $out"

# compare: one report, both runs
out=$("$BIN" compare "$TMP/a" "$TMP/b" --label first --label second --out "$TMP/cmp" --json 2>/dev/null)
[[ -s "$TMP/cmp/report.html" ]] || fail "compare wrote no report"
grep -q '"label": "second"' <<<"$out" || fail "compare --json: $out"

# bad input: exit code 2 and a message naming the problem
set +e
msg=$("$BIN" report "$TMP/nope" 2>&1); rc=$?
[[ $rc -eq 2 && $msg == *"nope is not a directory"* ]] || fail "report of a missing dir: rc=$rc $msg"
mkdir "$TMP/empty"
msg=$("$BIN" report "$TMP/empty" 2>&1); rc=$?
[[ $rc -eq 2 && $msg == *"has no telemetry.csv"* ]] || fail "report of a non-run dir: rc=$rc $msg"
msg=$("$BIN" compare "$TMP/a" "$TMP/b" --label one --out "$TMP/c2" 2>&1); rc=$?
[[ $rc -eq 2 && $msg == *"1 --label given for 2 directories"* ]] || fail "compare label count: rc=$rc $msg"
"$BIN" compare "$TMP/a" --out "$TMP/c3" >/dev/null 2>&1 && fail "compare accepted a single run"
set -e
echo "report cli test passed"
