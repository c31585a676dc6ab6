#!/usr/bin/env bash
# Tick-duration distribution of `balancebot sim --realtime` with and without
# viewers (docs/live.md, "Measured"): median, 99.9th percentile and maximum of
# the telemetry column tick_duration (the loop's own clock from the sample to
# the command written) and of the wake-up lateness tick_start - t (from
# t = 5 s on: the clients are connected, the browser has started), for
#   none     sim --realtime, no --live
#   live     --live, no client
#   page     --live, the built-in page open in headless Chromium
#   3clients --live, three Foxglove clients subscribed to every channel
#
#   tools/live_tick_stats.sh build/balancebot [SECONDS [REPEAT [sim|pil]]]  (default 60 s, once, sim)
# pil: `run --board pil --mission balance`, the robot's loop (SCHED_FIFO when
# permitted, the station's threads at the normal policy) over simulated devices.
set -euo pipefail
BIN=$(realpath "${1:?usage: live_tick_stats.sh path/to/balancebot [SECONDS]}")
SECS=${2:-60}
REPEAT=${3:-1}
MODE=${4:-sim}  # sim: sim --scenario balance --realtime; pil: run --board pil --mission balance (loop at SCHED_FIFO when permitted)
ROOT=$(cd "$(dirname "$0")/.." && pwd)
TMP=$(mktemp -d)
PIDS=()
cleanup() { for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; done; rm -rf "$TMP"; }
trap cleanup EXIT
export HOME="$TMP"

stats() {  # DIR NAME
  python3 - "$1/telemetry.csv" "$2" <<'PY'
import csv, sys, statistics
rows = list(csv.DictReader(open(sys.argv[1])))
rows = [r for r in rows if float(r["t"]) >= 5.0]  # steady state: clients connected, browser started
d = sorted(float(r["tick_duration"]) * 1e6 for r in rows if r["tick_duration"])
w = sorted((float(r["tick_start"]) - float(r["t"])) * 1e6 for r in rows if r["tick_start"])
def q(a, p): return a[min(len(a) - 1, int(p * len(a)))]
print(f"| {sys.argv[2]} | {len(d)} | {statistics.median(d):.1f} | {q(d, 0.999):.1f} | {d[-1]:.1f} | {statistics.median(w):.0f} | {q(w, 0.999):.0f} | {w[-1]:.0f} |")
PY
}
run() {  # NAME EXTRA-ARGS... ; with a client command in CLIENT
  local name=$1; shift
  if [[ $MODE == pil ]]; then
    "$BIN" run --board pil --mission balance --duration "$SECS" --out "$TMP/$name" "$@" >/dev/null 2>"$TMP/$name.err" &
  else
    "$BIN" sim --scenario balance --realtime --duration "$SECS" --out "$TMP/$name" "$@" >/dev/null 2>"$TMP/$name.err" &
  fi
  local pid=$!
  PIDS+=($pid)
  if [[ -n "${CLIENT:-}" ]]; then
    for _ in $(seq 1 200); do grep -q '^live: ' "$TMP/$name.err" && break; sleep 0.05; done
    local url
    url=$(sed -n 's/^live: //p' "$TMP/$name.err" | head -n 1)
    $CLIENT "$url" >"$TMP/$name.client" 2>&1 &
    PIDS+=($!)
  fi
  wait "$pid"
  stats "$TMP/$name" "$name"
}
page() {  # URL: the page open for the run's length
  node --input-type=module -e "
    const { chromium } = await import('$ROOT/web/report/node_modules/playwright-core/index.mjs');
    const b = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--no-sandbox', '--disable-gpu'] });
    const p = await b.newPage();
    await p.goto(process.argv[1]);
    await p.waitForTimeout(($SECS - 1) * 1000);
    console.log('page rows', await p.evaluate(() => window.bbLive.rows));
    await b.close();" "$1"
}
clients3() { node "$ROOT/web/live/tests/load_clients.mjs" "$1" 3 "$((SECS - 1))"; }

echo "| case | ticks | tick median [µs] | tick p99.9 [µs] | tick max [µs] | wake-up median [µs] | wake-up p99.9 [µs] | wake-up max [µs] |"
echo "|---|---|---|---|---|---|---|---|"
for i in $(seq 1 "$REPEAT"); do
  CLIENT="" run none
  CLIENT="" run live --live
  CLIENT=page run page --live
  CLIENT=clients3 run 3clients --live
done
for f in "$TMP"/*.client; do echo "# $(basename "$f" .client): $(cat "$f")"; done
