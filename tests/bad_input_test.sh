#!/usr/bin/env bash
# Bad input from the command line: each case is named after the behaviour
# that holds it; each failed before (see docs/commands.md#bad-input).
#   - a refused run leaves the output folder as it was (nothing created, an
#     existing run untouched);
#   - Ctrl-C (SIGINT) and SIGTERM end `sim` like `run`: the rows so far, a
#     summary saying it was stopped, and the report;
#   - a run killed outright into an existing run's folder leaves its own rows,
#     never beside the old run's summary and report;
#   - a hard push throws the robot down without breaking the physics;
#   - a seed outside [0, 2^64) is refused.
set -uo pipefail
BIN=$1
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; fi; }

# A refused run never creates its folder.
"$BIN" sim --scenario balance --duration 1e9 --out "$T/huge" > "$T/huge.txt" 2>&1
check "a run over the size limit exits 2" "[ $? -eq 2 ]"
check "a run over the size limit creates no folder" "[ ! -e $T/huge ]"
check "a run over the size limit names --force" "grep -q 'or --force' $T/huge.txt"

# A bad waypoint file into an existing run leaves that run as it was.
"$BIN" sim --scenario balance --duration 1 --out "$T/run" -q > /dev/null || fail=1
(cd "$T/run" && md5sum telemetry.csv config.yaml summary.json report.html) > "$T/before.md5"
printf 'x,y\n1,zz\n' > "$T/bad.csv"
"$BIN" sim --scenario waypoints --waypoints "$T/bad.csv" --out "$T/run" > "$T/wp.txt" 2>&1
check "a bad waypoint file exits 2" "[ $? -eq 2 ]"
check "a bad waypoint file names its line" "grep -q 'bad.csv:2:' $T/wp.txt"
check "a bad waypoint file leaves the existing run untouched" "(cd $T/run && md5sum -c --quiet $T/before.md5)"
"$BIN" sweep --scenario waypoints --runs 4 --out "$T/sweep" > "$T/sw.txt" 2>&1
check "a waypoint sweep without --waypoints is refused before any run" "[ $? -eq 2 ] && [ ! -e $T/sweep ] && grep -q -- '--waypoints FILE is required' $T/sw.txt"

# Ctrl-C and SIGTERM end a paced sim like run: rows, summary, report.
for sig in INT TERM; do
  "$BIN" sim --scenario balance --realtime --out "$T/rt-$sig" > "$T/rt-$sig.txt" 2>&1 &
  pid=$!
  for _ in $(seq 50); do [ -s "$T/rt-$sig/telemetry.csv" ] && break; sleep 0.1; done
  sleep 1
  kill -$sig $pid
  wait $pid
  rc=$?
  check "SIG$sig ends sim --realtime with exit 0 (rc $rc)" "[ $rc -eq 0 ]"
  check "SIG$sig: the summary says the run was stopped" "grep -q '\"stopped_by_signal\": true' $T/rt-$sig/summary.json"
  check "SIG$sig: the report is written" "[ -s $T/rt-$sig/report.html ]"
  check "SIG$sig: the rows so far are kept" "[ \$(wc -l < $T/rt-$sig/telemetry.csv) -gt 50 ]"
  check "SIG$sig: the text says stopped by a signal" "grep -q 'stopped by a signal' $T/rt-$sig.txt"
done

# A run killed outright (SIGKILL) into an existing run's folder leaves its own
# rows and configuration, never beside the old run's summary or report.
"$BIN" sim --scenario balance --duration 60 --realtime --out "$T/run" > /dev/null 2>&1 &
pid=$!
for _ in $(seq 100); do [ ! -e "$T/run/summary.json" ] && break; sleep 0.1; done
sleep 1
kill -KILL $pid
wait $pid 2> /dev/null
check "a killed run leaves no summary of the run before it" "[ ! -e $T/run/summary.json ]"
check "a killed run leaves no report of the run before it" "[ ! -e $T/run/report.html ]"
check "a killed run leaves its own rows" "[ \$(wc -l < $T/run/telemetry.csv) -gt 20 ]"
check "a killed run leaves its configuration" "[ -s $T/run/config.yaml ]"

# A hard push throws the robot down; the physics stays sane (it once blew up
# within a tick: a pose of -1.8e14 m at -5 N s, reported as a fall).
"$BIN" sim --scenario push --impulse -5 --out "$T/push" > "$T/push.txt" 2>&1
check "a 5 N s push runs to its end (exit 0)" "[ $? -eq 0 ]"
check "a 5 N s push makes the body fall" "grep -q '\"fell\": true' $T/push/summary.json"
check "a 5 N s push keeps the physics finite" "! grep -q physics_diverged $T/push/summary.json"
check "a 5 N s push moves the robot less than a metre" "python3 -c 'import json,sys; sys.exit(abs(json.load(open(\"$T/push/summary.json\"))[\"final_truth\"][\"x\"]) >= 1)'"

# Seeds: [0, 2^64) only.
for s in -1 18446744073709551616 1e3 0x10; do
  "$BIN" sim --scenario balance --duration 0.1 --seed "$s" --out "$T/seed" > "$T/seed.txt" 2>&1
  check "seed $s is refused" "[ $? -eq 2 ] && grep -q 'a seed is' $T/seed.txt"
done
"$BIN" sim --scenario balance --duration 0.1 --seed 18446744073709551615 --out "$T/seed" -q > /dev/null
check "seed 2^64 - 1 is accepted" "[ $? -eq 0 ]"

exit $fail
