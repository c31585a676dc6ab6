#!/usr/bin/env bash
# `balancebot run` with motion-capture truth (docs/run.md, "Motion capture"):
#  1. in the loop with --pil-mocap, the simulated robot's pose travels as relay
#     frames over UDP into the run's pose input; the square's truth metrics
#     from it agree with those from the simulator's own truth, and the
#     telemetry has true_x/true_y/true_psi but no true_theta (motion capture
#     gives no pitch);
#  2. a recording replayed by tools/mocap_replay.py lands in true_x/true_y/
#     true_psi (REP-103 axes, the world origin), stamped on arrival; when the
#     stream stops the truth goes absent after --mocap-timeout;
#  3. bad --mocap-* options are refused with exit code 2.
# $1 = path to the balancebot binary.
set -euo pipefail
BIN=${1:-build/balancebot}
ROOT=$(pwd)
T=$(mktemp -d)
# Cleanup never fails: under set -e a failing trap command would turn a passing run into exit 1
# (a background job already killed but not yet reaped makes kill fail).
cleanup() { local p; for p in $(jobs -p); do kill -9 "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; rm -rf "$T" || true; }
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# --- 1. The square judged by motion capture, in the loop (real time, 0.5 m side).
"$BIN" run --board pil --mission square --side 0.5 --mocap-udp 127.0.0.1:0 --pil-mocap --out "$T/mc" > "$T/mc.txt" 2> "$T/mc.err" ||
  { cat "$T/mc.err"; fail "run --pil-mocap"; }
"$BIN" run --board pil --mission square --side 0.5 --fast --out "$T/ref" > /dev/null 2> "$T/ref.err" || { cat "$T/ref.err"; fail "reference run"; }
grep -qE '^mocap: udp port [0-9]+$' "$T/mc.err" || { cat "$T/mc.err"; fail "no 'mocap: udp port N' line"; }
M=$T/mc/summary.json R=$T/ref/summary.json
jq -e '.truth_source == "mocap" and .mocap.checksum_errors == 0 and .mocap.read_errors == 0 and .mocap.origin == "first"
       and .mocap.frames >= .ticks - 2 and .mocap.relay_frames_sent >= .ticks - 2 and .mocap.ticks_without_truth == 0
       and (.final_truth | has("theta") | not) and (has("fell") | not) and .square.completed == true' "$M" > /dev/null ||
  fail "mocap summary: $(jq -c '{truth_source, mocap, ticks, final_truth, square}' "$M")"
jq -e '.truth_source == "simulator"' "$R" > /dev/null || fail "reference run's truth_source: $(jq -c .truth_source "$R")"
# The same robot, the same seed: the truth metrics agree to well within a millimetre.
python3 - "$M" "$R" <<'PY' || fail "mocap metrics differ from the simulator's truth"
import json, sys
m, r = (json.load(open(p)) for p in sys.argv[1:])
for key in ("rms_cross_track_m", "max_cross_track_m"):
    a, b = m["path"][key], r["path"][key]
    print(f"path.{key}: mocap {a:.6f} m, simulator truth {b:.6f} m")
    assert abs(a - b) < 2e-4, (key, a, b)
a, b = m["end_error"]["distance_m"], r["end_error"]["distance_m"]
print(f"end_error.distance_m: mocap {a:.6f} m, simulator truth {b:.6f} m")
assert abs(a - b) < 2e-4
PY
python3 - "$T/mc/telemetry.csv" <<'PY' || fail "mocap telemetry columns"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert all(r["true_theta"] in ("", "nan") for r in rows), "true_theta should be empty with motion capture"
xs = [float(r["true_x"]) for r in rows if r["true_x"] not in ("", "nan")]
assert len(xs) >= len(rows) - 2, (len(xs), len(rows))
# Truth and odometry agree to a few centimetres along the path.
d = max(abs(float(r["true_x"]) - float(r["x"])) for r in rows if r["true_x"] not in ("", "nan"))
assert d < 0.05, d
print(f"{len(xs)} of {len(rows)} rows with truth; max |true_x - x| = {d:.4f} m")
PY

# --- 2. A recording replayed into a balancing run, in the world frame.
REC=$ROOT/examples/mocap/square_start.csv
"$BIN" run --board pil --mission balance --duration 60 --mocap-udp 127.0.0.1:0 --mocap-origin world --mocap-timeout 0.5 \
  --out "$T/rp" > /dev/null 2> "$T/rp.err" &
run=$!
for _ in $(seq 200); do grep -qE '^mocap: udp port [0-9]+$' "$T/rp.err" && break; sleep 0.05; done
port=$(sed -n 's/^mocap: udp port //p' "$T/rp.err")
[[ -n $port ]] || { cat "$T/rp.err"; fail "no port"; }
python3 "$ROOT/tools/mocap_replay.py" "$REC" --udp "127.0.0.1:$port" --speed 2
sleep 1.5  # the stream has stopped: 1.5 s without frames, then stop the run
kill -TERM "$run"
wait "$run" || { cat "$T/rp.err"; fail "run with a replayed recording"; }
rows=$(($(wc -l < "$REC") - 1))
jq -e --argjson n "$rows" '.mocap.frames == $n and .mocap.checksum_errors == 0 and .mocap.ticks_without_truth > 0
       and .mocap.origin == "world" and (.mocap | has("origin_pose") | not) and .stopped_by_signal == true' "$T/rp/summary.json" > /dev/null ||
  fail "replay summary: $(jq -c .mocap "$T/rp/summary.json")"
python3 - "$T/rp/telemetry.csv" "$REC" <<'PY' || fail "replayed poses in telemetry"
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
rec = list(csv.DictReader(open(sys.argv[2])))
have = [i for i, r in enumerate(rows) if r["true_x"] not in ("", "nan")]
assert have, "no truth in telemetry"
first, last = have[0], have[-1]
# Every logged pose is one of the recording's, turned from NED into REP-103.
poses = {(round(float(p["x"]), 5), round(-float(p["y"]), 5)) for p in rec}
for i in have:
    r = rows[i]
    assert (round(float(r["true_x"]), 5), round(float(r["true_y"]), 5)) in poses, r["true_x"]
# The last frame: NED x 0.5, yaw -pi/2 -> x 0.5, psi +pi/2.
r = rows[last]
assert abs(float(r["true_x"]) - 0.5) < 1e-5 and abs(float(r["true_psi"]) - math.pi / 2) < 1e-5, (r["true_x"], r["true_psi"])
# One continuous stretch of truth (2x speed: 20 ms frames every 10 ms, no gap over the
# 0.5 s timeout, which leaves room for a sender or receiver held up on a loaded machine) ...
assert last - first + 1 == len(have), "truth dropped out while frames were coming"
# ... and absent once the stream stopped: the timeout is 0.5 s, 50 ticks.
after = [r for r in rows[last + 1:]]
assert len(after) >= 50, len(after)  # 1.5 s without frames, 0.5 s of it within the timeout: about 100 ticks
print(f"truth on ticks {first}..{last} of {len(rows)}, absent after the stream stopped")
PY

# --- 3. Bad options: exit code 2, with the reason.
bad() {  # bad EXPECTED_TEXT ARGS...
  local want=$1; shift
  set +e; "$BIN" run --board pil --mission balance --fast --duration 1 --out "$T/bad" "$@" > /dev/null 2> "$T/bad.err"; local rc=$?; set -e
  [[ $rc -eq 2 ]] || { cat "$T/bad.err"; fail "run $*: exit $rc, expected 2"; }
  grep -qF -- "$want" "$T/bad.err" || { cat "$T/bad.err"; fail "run $*: no '$want' in the error"; }
}
bad "ADDR:PORT" --mocap-udp 5005
bad "0..65535" --mocap-udp 127.0.0.1:70000
bad "not both" --mocap-udp 127.0.0.1:0 --mocap-serial /dev/null
bad "needs --mocap-udp or --mocap-serial" --mocap-origin world
bad "--mocap-timeout must be > 0" --mocap-udp 127.0.0.1:0 --mocap-timeout 0
bad "--pil-mocap needs --mocap-udp" --pil-mocap
bad "--mocap-axes" --mocap-udp 127.0.0.1:0 --mocap-axes enu
echo "run with motion capture: OK"
