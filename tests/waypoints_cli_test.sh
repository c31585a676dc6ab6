#!/usr/bin/env bash
# `sim --scenario waypoints --waypoints FILE` (docs/simulator.md): the robot
# drives the figure-eight (CSV) and the slalom (YAML) of examples/, passes
# within 5 cm of every waypoint (checked on the true path in telemetry.csv,
# independently of the planner), ends at the last one, and the summary says
# so; a bad file is refused with its line, exit code 2, the same way by
# `run --mission waypoints`. $1 = path to the balancebot binary.
set -euo pipefail
BIN=$(realpath "${1:-build/balancebot}")
ROOT=$(cd "$(dirname "$0")/.." && pwd)
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

for f in figure-eight.csv slalom.yaml; do
  "$BIN" sim --scenario waypoints --waypoints "$ROOT/examples/$f" --out "$T/$f" > /dev/null || fail "sim --waypoints $f"
  S=$T/$f/summary.json
  jq -e '.waypoints.completed == true and .fell == false and .end_error.distance_m < 0.05 and .path.max_cross_track_m < 0.1' "$S" > /dev/null ||
    fail "$f: $(jq -c '{waypoints: (.waypoints | del(.points)), fell, end_error, path}' "$S")"
  # every waypoint of the file is visited by the true path (the file parsed here by Python, not by balancebot)
  python3 - "$ROOT/examples/$f" "$T/$f/telemetry.csv" <<'PY' || fail "$f: a waypoint was not visited"
import csv, math, re, sys
path, tele = sys.argv[1], sys.argv[2]
pts = []
for line in open(path):
    line = line.split("#")[0].strip()
    if not line or line.startswith("x_m"):
        continue
    nums = [float(v) for v in re.findall(r"-?\d+(?:\.\d+)?", line)]
    pts.append(nums[:2])
rows = [(float(r["true_x"]), float(r["true_y"])) for r in csv.DictReader(open(tele))]
for x, y in pts:
    d = min(math.hypot(px - x, py - y) for px, py in rows)
    if d > 0.05:
        print(f"waypoint ({x}, {y}): closest approach {d:.3f} m")
        sys.exit(1)
print(f"{len(pts)} waypoints visited")
PY
done
n=$(jq '.waypoints.count' "$T/figure-eight.csv/summary.json")
[[ $n -eq 16 ]] || fail "figure-eight has $n waypoints, expected 16"

refuse() {  # refuse WHAT EXPECTED_TEXT ARGS...
  local what=$1 want=$2; shift 2
  set +e
  "$BIN" "$@" > /dev/null 2> "$T/err"; local rc=$?
  set -e
  [[ $rc -eq 2 ]] || { cat "$T/err"; fail "$what: exit $rc, expected 2"; }
  grep -qF -- "$want" "$T/err" || { cat "$T/err"; fail "$what: no '$want'"; }
}
printf '1,0\n2,x\n' > "$T/bad.csv"
refuse "bad line" "balancebot: --waypoints $T/bad.csv:2: expected numbers" sim --scenario waypoints --waypoints "$T/bad.csv" --out "$T/x"
refuse "missing file" "--waypoints $T/none.csv: the waypoint file cannot be opened (No such file or directory)" sim --scenario waypoints --waypoints "$T/none.csv" --out "$T/x"
refuse "no file" "--waypoints FILE is required" sim --scenario waypoints --out "$T/x"
refuse "wrong scenario" "--waypoints: scenario square does not use it (used by waypoints)" sim --scenario square --waypoints "$T/bad.csv" --out "$T/x"
refuse "run, bad line" "--waypoints $T/bad.csv:2: expected numbers" run --board pil --mission waypoints --waypoints "$T/bad.csv" --out "$T/y"
echo "waypoints_cli_test: ok"
