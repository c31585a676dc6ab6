#!/usr/bin/env bash
# tools/mocap_replay.py feeds examples/mocap/square_start.csv to the live demo's
# motion-capture input, over UDP (loopback) and through a pseudo-terminal:
# every frame arrives, corrupted ones are dropped and counted, the NED poses
# come out in REP-103 axes, and a stalled stream turns the truth absent.
set -euo pipefail
BIN=${1:?usage: mocap_replay_test.sh path/to/balancebot}
DEMO="$(dirname "$BIN")/balancebot_live_demo"
ROOT=$(pwd)
REC="$ROOT/examples/mocap/square_start.csv"
[[ -x "$DEMO" ]] || { echo "$DEMO is missing: build the balancebot_live_demo target"; exit 1; }
TMP=$(mktemp -d)
PIDS=()
cleanup() { for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$TMP"; }
trap cleanup EXIT
wait_for() {  # wait_for FILE REGEX: up to 10 s
  for _ in $(seq 1 200); do grep -qE "$2" "$1" 2>/dev/null && return 0; sleep 0.05; done
  echo "FAIL: no line matching '$2' in $1"; cat "$1"; exit 1
}
rows=$(($(wc -l <"$REC") - 1))

# 1. UDP, 4x speed: 120 frames, all valid; the stream then stops (stall). The
# demo's loop prints the latest pose once per tick (several frames may arrive
# in one tick) and its input's frame counters when it exits.
"$DEMO" --mocap-udp 127.0.0.1:0 --duration 4 >"$TMP/udp.out" 2>"$TMP/udp.err" &
PIDS+=($!)
wait_for "$TMP/udp.err" '^mocap: udp port [0-9]+'
port=$(sed -n 's/^mocap: udp port //p' "$TMP/udp.err")
python3 "$ROOT/tools/mocap_replay.py" "$REC" --udp "127.0.0.1:$port" --speed 4
wait_for "$TMP/udp.out" '^mocap absent$'
wait_for "$TMP/udp.err" '^mocap: frames'
grep -q "^mocap: frames $rows, checksum errors 0, skipped bytes 0$" "$TMP/udp.err" ||
  { echo "FAIL: UDP: expected $rows frames and no errors"; cat "$TMP/udp.err"; exit 1; }
# Last frame: NED x 0.5, y 0, yaw -pi/2 -> REP-103 x 0.5, y 0, psi +pi/2.
last=$(grep '^mocap [-0-9]' "$TMP/udp.out" | tail -n 1)
python3 - "$last" <<'PY'
import math, sys
_, x, y, psi, state = sys.argv[1].split()
assert abs(float(x) - 0.5) < 1e-6 and abs(float(y)) < 1e-6, sys.argv[1]
assert abs(float(psi) - math.pi / 2) < 1e-5, f"psi {psi} != pi/2"
assert state == "valid", state
PY
echo "ok: UDP: $rows frames, last pose '$last', then 'mocap absent' after the stream stopped"

# 2. A pseudo-terminal at 57600 baud, every 10th frame's checksum corrupted.
python3 "$ROOT/tools/mocap_replay.py" "$REC" --pty --start-delay 1.5 --speed 4 --corrupt-every 10 --hold 1 \
  >"$TMP/pty.out" 2>"$TMP/pty.err" &
PIDS+=($!)
wait_for "$TMP/pty.out" '^pty: /dev/'
dev=$(sed -n 's/^pty: //p' "$TMP/pty.out")
"$DEMO" --mocap-serial "$dev" --duration 5 >"$TMP/ser.out" 2>"$TMP/ser.err" &
PIDS+=($!)
wait_for "$TMP/ser.err" '^mocap: frames'
bad=$((rows / 10))
grep -q "^mocap: frames $((rows - bad)), checksum errors $bad," "$TMP/ser.err" ||
  { echo "FAIL: pty: expected $((rows - bad)) frames and $bad checksum errors"; cat "$TMP/ser.err"; exit 1; }
grep -qx 'mocap absent' "$TMP/ser.out" || { echo "FAIL: pty: truth never marked absent after the stream stopped"; exit 1; }
echo "ok: pty: $((rows - bad)) frames, $bad corrupted frames counted ($(grep '^mocap: frames' "$TMP/ser.err"))"
echo "mocap replay test passed"
