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

# sim makes its report from the rows it wrote, not from the file read back:
# the same page as `balancebot report` of the folder, byte for byte (a
# closed-loop run, whose columns change every row, and the open-loop one)
"$BIN" sim --scenario square --out "$TMP/sq" >/dev/null
for d in sq a; do
  "$BIN" report "$TMP/$d" --out "$TMP/$d-again.html" >/dev/null
  cmp -s "$TMP/$d/report.html" "$TMP/$d-again.html" || fail "sim's report of $d is not the one report makes from the folder"
done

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

# A run that cannot make a report is refused by `report` and `compare` alike:
# exit 2, the file, line, row, column and reason, and no output written. Each
# case is named after the behaviour; every case runs, the failures are counted.
"$BIN" sim --scenario step-position --duration 5 --out "$TMP/step" >/dev/null
failures=0
case_fail() { echo "FAIL: $1: $2"; failures=$((failures + 1)); }
# corrupt NAME 'PYTHON' : a copy of the step run as $TMP/NAME without its report,
# changed by PYTHON (lines: telemetry.csv's lines, col(name): a column's index,
# summary: summary.json, all written back afterwards).
corrupt() {
  rm -rf "${TMP:?}/${1:?}"; cp -r "$TMP/step" "$TMP/$1"; rm -f "$TMP/$1/report.html"
  python3 - "$TMP/$1" "$2" <<'PY'
import json, sys
d, code = sys.argv[1], sys.argv[2]
lines = open(d + "/telemetry.csv").read().split("\n")[:-1]
summary = json.load(open(d + "/summary.json"))
def col(name): return lines[0].split(",").index(name)
def put(line, name, value):
    f = lines[line - 1].split(","); f[col(name)] = value; lines[line - 1] = ",".join(f)
exec(code)
open(d + "/telemetry.csv", "w").write("\n".join(lines) + "\n")
json.dump(summary, open(d + "/summary.json", "w"))
PY
}
# refused CASE DIR WANT : `report DIR` and `compare DIR` exit 2 with WANT in the message and write nothing.
refused() {
  local name=$1 dir=$TMP/$2 want=$3 msg rc
  msg=$(timeout 60 "$BIN" report "$dir" 2>&1); rc=$?
  [[ $rc -eq 2 && $msg == *"$want"* ]] || case_fail "$name" "report: exit $rc, wanted 2 and '$want': ${msg:0:300}"
  [[ ! -e "$dir/report.html" ]] || case_fail "$name" "report wrote $dir/report.html"
  rm -rf "$TMP/cmp-bad"
  msg=$(timeout 60 "$BIN" compare "$TMP/step" "$dir" --out "$TMP/cmp-bad" 2>&1); rc=$?
  [[ $rc -eq 2 && $msg == *"$want"* ]] || case_fail "$name" "compare: exit $rc, wanted 2 and '$want': ${msg:0:300}"
  [[ ! -e "$TMP/cmp-bad" ]] || case_fail "$name" "compare created $TMP/cmp-bad"
}
set +e
corrupt no-rows 'lines = lines[:1]'
refused report_refuses_a_log_without_rows no-rows "no-rows/telemetry.csv: the log has no rows"
msg=$("$BIN" odometry --input "$TMP/no-rows" 2>&1)
[[ $msg == *"the log has no rows"* ]] || case_fail report_refuses_a_log_without_rows "odometry says otherwise: $msg"
corrupt absurd-last-t 'put(len(lines), "t", "1e300")'
refused report_refuses_an_absurd_last_time absurd-last-t "absurd-last-t/telemetry.csv:502: row 501, column t: 1e+300 s is absurd (beyond 1e+06 s)"
corrupt nan-t 'put(41, "t", "")'
refused report_refuses_a_nan_time nan-t "nan-t/telemetry.csv:41: row 40, column t: empty (NaN) is not a time"
corrupt t-back 'put(41, "t", "0.2")'
refused report_refuses_times_that_go_back t-back "t-back/telemetry.csv:41: row 40, column t: 0.2 s is not after the previous row's 0.38 s"
corrupt no-t 'lines[0] = lines[0].replace("t,", "time,", 1)'
refused report_refuses_a_log_without_t no-t "no-t/telemetry.csv: header has no 't' column"
corrupt bad-event 'summary["event_time_s"] = -1e7'
refused report_refuses_an_event_time_before_the_log bad-event "bad-event/summary.json: event_time_s = -1e+07 s is before the log's first row (t = 0 s)"
corrupt nan-ref 'put(400, "ref_phi", "")'
refused report_refuses_a_nan_reference_after_the_step nan-ref \
  "nan-ref/telemetry.csv:400: row 399, column ref_phi: empty (NaN), but the linear model's prediction needs the run's reference from the event (t = 3.15 s) on"
# Bounded work: without the reference column and with a last t of 9e5 s (in
# range), the prediction has one sample per row; it once had one per control
# period up to the last t (9e7 samples, 12 GB and more than a minute).
corrupt no-ref-late-t 'i = col("ref_phi"); lines[:] = [",".join(f for k, f in enumerate(l.split(",")) if k != i) for l in lines]; put(len(lines), "t", "9e5")'
# The address-space cap cannot hold an AddressSanitizer build (its shadow
# memory alone is terabytes of address space): there the time bound alone.
msg=$( ([[ -n ${ASAN_OPTIONS:-} ]] || ulimit -v 1500000; timeout 20 "$BIN" report "$TMP/no-ref-late-t" --json) 2>&1); rc=$?
[[ $rc -eq 0 ]] || case_fail report_work_is_bounded_by_the_rows "exit $rc: ${msg:0:300}"
python3 - "$TMP/no-ref-late-t/report.html" <<'PY' || case_fail report_work_is_bounded_by_the_rows "the page lacks the raw step's prediction"
import json, re, sys
page = open(sys.argv[1]).read()
m = re.search(r'<script id="bb-data" type="application/json">(.*?)</script>', page, re.S)
run = json.loads(m.group(1))["runs"][0]
preds = run["predictions"]
assert "report_note" not in run["summary"], run["summary"].get("report_note")
assert len(preds) == 1 and preds[0]["label"].endswith("raw step)") and len(preds[0]["t"]) == 186, [(p["label"], len(p["t"])) for p in preds]
PY
set -e
[[ $failures -eq 0 ]] || fail "$failures bad-input case(s) failed"
echo "report cli test passed"
