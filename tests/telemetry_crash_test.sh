#!/usr/bin/env bash
# Logs survive a crash: a real-time simulator run is killed with SIGKILL
# mid-way; telemetry.csv must hold every row up to at most the last second
# before the kill, every row intact (all fields, t strictly increasing by the
# control period from 0), and the tools must still read the run. The loss is
# measured from the first row written (t = 0 on the wall clock), not from the
# start of the process: start-up writes no rows, so it loses none. The run is
# started late on purpose (STARTUP_DELAY, as a loaded machine starts it) to
# keep it so.
set -euo pipefail
BIN=${1:?usage: telemetry_crash_test.sh path/to/balancebot}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
RUN="$TMP/run"
DT=0.01
now() { date +%s.%N; }

STARTUP_DELAY=1.5
start=$(now)
# shellcheck disable=SC2016  # $0 and $@ are the inner shell's
bash -c 'sleep "$0"; exec "$@"' "$STARTUP_DELAY" "$BIN" sim --scenario open-loop --duty 0 --duration 60 --realtime --out "$RUN" >/dev/null 2>&1 &
pid=$!
# The first row on disk (the header and one whole line): the writer flushes
# every 0.25 s, so it is seen at most that long (and a poll) after it was written.
first=""
for _ in $(seq 1 1500); do
  if [[ -f "$RUN/telemetry.csv" && $(wc -l <"$RUN/telemetry.csv") -ge 2 ]]; then first=$(now); break; fi
  sleep 0.02
done
[[ -n $first ]] || { kill -KILL "$pid" 2>/dev/null; echo "FAIL: no row in telemetry.csv 30 s after the start"; exit 1; }
sleep 3.5
kill -KILL "$pid"
killed=$(now)
status=0; { wait "$pid"; } 2>/dev/null || status=$?
[[ $status -eq 137 ]] || { echo "FAIL: the run ended with status $status, not by SIGKILL"; exit 1; }
[[ -f "$RUN/telemetry.csv" ]] || { echo "FAIL: no telemetry.csv"; exit 1; }
[[ ! -f "$RUN/summary.json" ]] || { echo "FAIL: summary.json exists, so the run was not killed mid-way"; exit 1; }

# Every complete line: as many fields as the header, t numeric and exactly
# one control period after the previous row. A last line without its newline
# is the one being written at the kill and is not counted.
read -r rows last_t < <(awk -F, -v dt="$DT" '
  NR == 1 { n = NF; if ($1 != "t") { print "header does not start with t" > "/dev/stderr"; exit 3 } next }
  {
    if (NF != n) { printf "line %d: %d fields, header %d\n", NR, NF, n > "/dev/stderr"; exit 3 }
    if ($1 !~ /^[0-9.eE+-]+$/) { printf "line %d: t=%s is not a number\n", NR, $1 > "/dev/stderr"; exit 3 }
    want = (NR - 2) * dt
    if ($1 - want > 1e-9 || want - $1 > 1e-9) { printf "line %d: t=%s, expected %.2f\n", NR, $1, want > "/dev/stderr"; exit 3 }
    rows++; last = $1
  }
  END { printf "%d %s\n", rows, last }' <(if [[ -n $(tail -c1 "$RUN/telemetry.csv") ]]; then sed '$d' "$RUN/telemetry.csv"; else cat "$RUN/telemetry.csv"; fi))

elapsed=$(awk -v a="$first" -v b="$killed" 'BEGIN { printf "%.3f", b - a }')
since_start=$(awk -v a="$start" -v b="$killed" 'BEGIN { printf "%.3f", b - a }')
echo "killed ${elapsed} s after the first row (${since_start} s after the start); telemetry.csv holds ${rows} intact rows up to t = ${last_t} s"
# The loop is paced to the wall clock from its first row, so at the kill it was
# at t ~ elapsed (a little more: the first row is seen up to a flush period late).
awk -v l="$last_t" -v e="$elapsed" 'BEGIN { exit !(l >= e - 1.0) }' ||
  { echo "FAIL: rows up to t = $last_t s survive, more than the last second before t = $elapsed s is missing"; exit 1; }
awk -v l="$last_t" -v e="$since_start" 'BEGIN { exit !(l <= e) }' || { echo "FAIL: rows past the kill?"; exit 1; }

# The tools read the killed run: the report is rebuilt from what survived.
json=$("$BIN" report "$RUN" --json 2>/dev/null)
grep -q "\"rows\": $rows" <<<"$json" || { echo "FAIL: balancebot report read a different number of rows: $json"; exit 1; }
[[ -s "$RUN/report.html" ]] || { echo "FAIL: no report.html"; exit 1; }
echo "telemetry crash test passed"
