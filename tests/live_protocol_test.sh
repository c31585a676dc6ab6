#!/usr/bin/env bash
# The live server checked with an independent client: @foxglove/ws-protocol's
# FoxgloveClient over `ws` (web/live/node_modules) against balancebot_live_demo
# (built beside balancebot): channels, messages equal to what the C++ side
# published, parameters get/set/subscribe with refusals reaching no loop,
# client publish on a command topic, refusals without the token; the listening
# sockets (loopback only unless --listen asks otherwise).
set -euo pipefail
BIN=${1:?usage: live_protocol_test.sh path/to/balancebot}
DEMO="$(dirname "$BIN")/balancebot_live_demo"
ROOT=$(pwd)
command -v node >/dev/null || { echo "node is missing: run scripts/install-deps.sh"; exit 1; }
[[ -d "$ROOT/web/live/node_modules/@foxglove/ws-protocol" ]] || { echo "web/live npm packages missing: run scripts/install-deps.sh"; exit 1; }
[[ -x "$DEMO" ]] || { echo "$DEMO is missing: build the balancebot_live_demo target"; exit 1; }
TMP=$(mktemp -d)
PIDS=()
cleanup() { for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$TMP"; }
trap cleanup EXIT

# Starts the demo with the given options; sets URL and PORT from its first stderr line.
start_demo() {
  local name=$1; shift
  "$DEMO" "$@" >"$TMP/$name.out" 2>"$TMP/$name.err" &
  PIDS+=($!)
  for _ in $(seq 1 100); do
    if grep -q '^live: ' "$TMP/$name.err" 2>/dev/null; then break; fi
    sleep 0.05
  done
  URL=$(sed -n 's/^live: //p' "$TMP/$name.err" | head -n 1)
  [[ -n "$URL" ]] || { echo "FAIL: $name printed no 'live: URL' line"; cat "$TMP/$name.err"; exit 1; }
  PORT=$(sed -E 's|^http://[^/]*:([0-9]+)/.*|\1|' <<<"$URL")
}

# Listening sockets on PORT from /proc/net/tcp{,6}: local addresses in hex.
listeners() {
  local hexport
  hexport=$(printf '%04X' "$1")
  awk -v p=":$hexport" '$4 == "0A" && substr($2, length($2) - 4) == p { print $2 }' /proc/net/tcp /proc/net/tcp6 2>/dev/null || true
}

# 1. Default: loopback only.
start_demo loop --rate 20 --duration 60 --record "$TMP/published.jsonl"
[[ "$URL" =~ ^http://127\.0\.0\.1:[0-9]+/\?token=[0-9a-f]{32}$ ]] || { echo "FAIL: URL $URL"; exit 1; }
L=$(listeners "$PORT")
[[ "$L" == "0100007F:$(printf '%04X' "$PORT")" ]] || { echo "FAIL: listening sockets on $PORT: $L (expected 127.0.0.1 only)"; exit 1; }
echo "ok: default bind is 127.0.0.1 only ($L)"
node "$ROOT/web/live/tests/protocol_check.mjs" loopback "$URL" "$TMP/published.jsonl"
# What the tick loop drained: the accepted parameter and the command, nothing refused.
sleep 0.3
grep -qx 'param demo.frequency_hz 0.25' "$TMP/loop.out" || { echo "FAIL: the loop did not get demo.frequency_hz"; cat "$TMP/loop.out"; exit 1; }
grep -qx 'client /cmd/drive {"v":0.1,"w":-0.2}' "$TMP/loop.out" || { echo "FAIL: the loop did not get the command"; cat "$TMP/loop.out"; exit 1; }
n_param=$(grep -c '^param ' "$TMP/loop.out")
n_client=$(grep -c '^client ' "$TMP/loop.out")
[[ $n_param -eq 1 && $n_client -eq 1 ]] || { echo "FAIL: the loop got $n_param parameter changes and $n_client client messages (1 and 1 expected)"; cat "$TMP/loop.out"; exit 1; }
echo "ok: the loop drained exactly the accepted change and the authorised command"

# 2. --listen 0.0.0.0:0: exposed, and then the token is needed everywhere.
start_demo exposed --listen 0.0.0.0:0 --duration 60
L=$(listeners "$PORT")
[[ "$L" == "00000000:$(printf '%04X' "$PORT")" ]] || { echo "FAIL: --listen 0.0.0.0 listeners: $L"; exit 1; }
echo "ok: --listen 0.0.0.0:0 binds all IPv4 addresses ($L)"
node "$ROOT/web/live/tests/protocol_check.mjs" exposed "$URL"

# 3. The runtime: `balancebot sim --realtime --live` serves the MCAP's topics;
# the messages a Foxglove client decodes equal the rows of telemetry.csv, and
# a parameter set through the protocol reaches the loop (the tune column).
"$BIN" sim --scenario balance --realtime --live --duration 7 --mcap --out "$TMP/sim" >"$TMP/sim.out" 2>"$TMP/sim.err" &
SIM=$!
PIDS+=($SIM)
for _ in $(seq 1 200); do grep -q '^live: ' "$TMP/sim.err" 2>/dev/null && break; sleep 0.05; done
[[ "$(head -n 1 "$TMP/sim.err")" =~ ^live:\ http://127\.0\.0\.1:[0-9]+/\?token=[0-9a-f]{32}$ ]] || { echo "FAIL: sim's first stderr line: $(head -n 1 "$TMP/sim.err")"; exit 1; }
URL=$(sed -n 's/^live: //p' "$TMP/sim.err" | head -n 1)
PORT=$(sed -E 's|^http://[^/]*:([0-9]+)/.*|\1|' <<<"$URL")
L=$(listeners "$PORT")
[[ "$L" == "0100007F:$(printf '%04X' "$PORT")" ]] || { echo "FAIL: sim --live listening sockets: $L (expected 127.0.0.1 only)"; exit 1; }
echo "ok: sim --live binds 127.0.0.1 only"
node "$ROOT/web/live/tests/sim_check.mjs" during "$URL" "$TMP/heard.json"
wait "$SIM" || { echo "FAIL: sim --live exited with $?"; cat "$TMP/sim.err"; exit 1; }
node "$ROOT/web/live/tests/sim_check.mjs" after "$TMP/heard.json" "$TMP/sim"
grep -q '"changes_accepted": 1' "$TMP/sim/summary.json" || { echo "FAIL: summary.json live.changes_accepted"; exit 1; }

# 4. Usage errors: exit code 2 with the reason.
set +e
"$BIN" sim --scenario balance --live --duration 1 --out "$TMP/x" >/dev/null 2>"$TMP/e1"; rc1=$?
"$BIN" sim --scenario balance --realtime --listen nonsense --duration 1 --out "$TMP/x" >/dev/null 2>"$TMP/e2"; rc2=$?
"$BIN" sim --scenario balance --realtime --live 70000 --duration 1 --out "$TMP/x" >/dev/null 2>"$TMP/e3"; rc3=$?
set -e
[[ $rc1 -eq 2 ]] && grep -q -- "--live needs --realtime" "$TMP/e1" || { echo "FAIL: --live without --realtime: rc $rc1: $(cat "$TMP/e1")"; exit 1; }
[[ $rc2 -eq 2 ]] && grep -q "ADDR:PORT" "$TMP/e2" || { echo "FAIL: --listen nonsense: rc $rc2: $(cat "$TMP/e2")"; exit 1; }
[[ $rc3 -eq 2 ]] && grep -q "port" "$TMP/e3" || { echo "FAIL: --live 70000: rc $rc3: $(cat "$TMP/e3")"; exit 1; }
echo "ok: bad --live/--listen values are usage errors"
echo "live protocol test passed"
