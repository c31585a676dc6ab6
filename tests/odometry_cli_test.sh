#!/usr/bin/env bash
# The square scenario, `balancebot odometry` and `balancebot calibrate-odometry`
# from the command line. $1 = path to the balancebot binary.
set -euo pipefail
BIN=${1:-build/balancebot}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# A half-metre square each way.
"$BIN" sim --scenario square --side 0.5 --direction ccw --out "$T/ccw" --json > "$T/ccw.json"
"$BIN" sim --scenario square --side 0.5 --direction cw --controller lqr --out "$T/cw" >/dev/null
for k in '"completed": true' '"rms_cross_track_m"' '"eq46_error_m"' '"drift"' '"gyro"' '"icr"' '"arc"' '"side_m": 0.5'; do
  grep -q "$k" "$T/ccw.json" || fail "summary lacks $k"
done
head -1 "$T/ccw/telemetry.csv" | grep -q "odo_arc_x,odo_arc_y,odo_arc_psi,odo_icr_x" || fail "telemetry lacks the odometry columns"

# Replay: the three models, compared with ground truth and with the logged odometry.
"$BIN" odometry --input "$T/ccw/telemetry.csv" > "$T/replay.txt"
grep -q "^arc " "$T/replay.txt" && grep -q "^icr " "$T/replay.txt" && grep -q "^gyro " "$T/replay.txt" || fail "replay table"
"$BIN" odometry --input "$T/ccw" --json > "$T/replay.json"
diff=$(awk -F': ' '/max_difference_from_logged_m/ { gsub(",", "", $2); if ($2 > m) m = $2 } END { print m + 0 }' "$T/replay.json")
awk -v d="$diff" 'BEGIN { exit !(d < 1e-3) }' || fail "replayed odometry differs from the logged one by $diff m"

# UMBmark from the two runs; the written configuration loads.
"$BIN" calibrate-odometry --cw "$T/cw" --ccw "$T/ccw" --write "$T/cal.yaml" > "$T/cal.txt"
grep -q "left_wheel_radius_m:" "$T/cal.txt" || fail "no corrected block"
grep -q "side 0.5 m" "$T/cal.txt" || fail "side not read from summary.json"
"$BIN" config --config "$T/cal.yaml" > /dev/null || fail "written configuration does not load"
"$BIN" calibrate-odometry --cw "$T/cw" --ccw "$T/ccw" --json | grep -q '"e_d"' || fail "json"

# Bad input: exit 2 with the reason.
set +e
"$BIN" odometry --input "$T/nothing.csv" 2> "$T/err"; rc=$?
[[ $rc -eq 2 ]] && grep -q "nothing.csv" "$T/err" || fail "missing replay input: rc $rc"
"$BIN" sim --scenario square --direction up --out "$T/bad" 2> "$T/err"; rc=$?
[[ $rc -eq 2 ]] && grep -q "direction" "$T/err" || fail "bad direction: rc $rc $(cat "$T/err")"
"$BIN" calibrate-odometry --cw "$T/nowhere" --ccw "$T/ccw" 2> "$T/err"; rc=$?
[[ $rc -eq 2 ]] || fail "calibrate with a missing run: rc $rc"
set -e
echo "odometry CLI tests passed"
