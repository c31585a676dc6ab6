#!/usr/bin/env bash
# The built-in ground-station page in headless Chromium against
# `balancebot sim --scenario square --realtime --live` (web/live/tests/browser_check.mjs):
# the plots update, Start/Stop, keyboard driving with the deadman, a gain
# change in the telemetry, Disarm/Arm, the controller switch, Save, a wrong
# token refused. Then the run's files: the tune column, tuned.yaml. And
# `run --board pil --listen 0.0.0.0:0`: exposed, every request needs the token.
set -euo pipefail
BIN=${1:?usage: live_browser_test.sh path/to/balancebot}
BIN=$(realpath "$BIN")
ROOT=$(pwd)
command -v node >/dev/null || { echo "node is missing: run scripts/install-deps.sh"; exit 1; }
[[ -x /usr/bin/chromium ]] || { echo "/usr/bin/chromium is missing: run scripts/install-deps.sh"; exit 1; }
[[ -d "$ROOT/web/report/node_modules/playwright-core" ]] || { echo "playwright-core is missing: run scripts/install-deps.sh"; exit 1; }
ART="$ROOT/build/test-artifacts"
mkdir -p "$ART"
TMP=$(mktemp -d)
PIDS=()
cleanup() { for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$TMP"; }
trap cleanup EXIT
export HOME="$TMP"

wait_url() {  # FILE -> URL (the first stderr line)
  for _ in $(seq 1 300); do grep -q '^live: ' "$1" 2>/dev/null && break; sleep 0.05; done
  local first
  first=$(head -n 1 "$1")
  [[ "$first" =~ ^live:\ http://[0-9.]+:[0-9]+/\?token=[0-9a-f]{32}$ ]] || { echo "FAIL: first stderr line: $first"; cat "$1"; exit 1; }
  sed 's/^live: //' <<<"$first"
}
listeners() {
  local hexport
  hexport=$(printf '%04X' "$1")
  awk -v p=":$hexport" '$4 == "0A" && substr($2, length($2) - 4) == p { print $2 }' /proc/net/tcp /proc/net/tcp6 2>/dev/null || true
}

"$BIN" sim --scenario square --realtime --live --duration 45 --out "$TMP/sim" >"$TMP/sim.out" 2>"$TMP/sim.err" &
SIM=$!
PIDS+=($SIM)
URL=$(wait_url "$TMP/sim.err")
PORT=$(sed -E 's|^http://[^/]*:([0-9]+)/.*|\1|' <<<"$URL")
[[ "$(listeners "$PORT")" == "0100007F:$(printf '%04X' "$PORT")" ]] || { echo "FAIL: not loopback only: $(listeners "$PORT")"; exit 1; }
echo "ok: without --listen only 127.0.0.1:$PORT listens"
node "$ROOT/web/live/tests/browser_check.mjs" "$URL" "$ART/live_page.png"
wait "$SIM"
# The run's files: the two switches in the tune column, the saved configuration.
col=$(head -n 1 "$TMP/sim/telemetry.csv" | tr ',' '\n' | grep -nx tune | cut -d: -f1)
tunes=$(cut -d, -f"$col" "$TMP/sim/telemetry.csv" | tail -n +2 | uniq | tr '\n' ' ')
[[ "$tunes" == "0 1 2 " ]] || { echo "FAIL: tune column went $tunes (0 1 2 expected)"; exit 1; }
echo "ok: telemetry.csv's tune column goes 0 1 2"
if ! python3 - "$TMP/sim/tuned.yaml" <<'PY'
import re, sys
t = open(sys.argv[1]).read()
ctl = t[t.index("\ncontrol:"):]
assert re.search(r"^  controller: lqr$", ctl, re.M), "controller"
theta = ctl[ctl.index("theta:"):]
assert re.search(r"^\s+kd: 0.06$", theta[:600], re.M), "kd"
PY
then
  echo "FAIL: tuned.yaml lacks the changes"; exit 1
fi
"$BIN" sim --config "$TMP/sim/tuned.yaml" --scenario balance --duration 0.1 --out "$TMP/re" >/dev/null
echo "ok: tuned.yaml holds kd 0.06 and lqr and loads"

# run --board pil --listen 0.0.0.0:0: exposed; every request needs the token.
"$BIN" run --board pil --mission balance --duration 6 --listen 0.0.0.0:0 --out "$TMP/pil" >"$TMP/pil.out" 2>"$TMP/pil.err" &
PIL=$!
PIDS+=($PIL)
URL=$(wait_url "$TMP/pil.err")
PORT=$(sed -E 's|^http://[^/]*:([0-9]+)/.*|\1|' <<<"$URL")
TOKEN=${URL##*token=}
[[ "$(listeners "$PORT")" == "00000000:$(printf '%04X' "$PORT")" ]] || { echo "FAIL: --listen 0.0.0.0: $(listeners "$PORT")"; exit 1; }
code() { curl -s -o /dev/null -w '%{http_code}' "$@"; }
[[ $(code "http://127.0.0.1:$PORT/") == 401 ]] || { echo "FAIL: exposed, no token: not 401"; exit 1; }
[[ $(code "http://127.0.0.1:$PORT/?token=${TOKEN%?}x") == 401 ]] || { echo "FAIL: exposed, wrong token: not 401"; exit 1; }
[[ $(code "http://127.0.0.1:$PORT/?token=$TOKEN") == 200 ]] || { echo "FAIL: exposed, right token: not 200"; exit 1; }
echo "ok: run --board pil --listen: 401 without or with a wrong token, 200 with it"
wait "$PIL"
grep -q '"live"' "$TMP/pil/summary.json" || { echo "FAIL: run summary has no live section"; exit 1; }
echo "live browser test passed"
