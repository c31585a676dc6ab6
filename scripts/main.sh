#!/usr/bin/env bash
# One command: install what is missing, build, run the main job — the seed robot
# driving the 1 m square in the simulator (rotate-translate-rotate on odometry).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
# The program only: the main job runs no test or benchmark.
bash scripts/build.sh --target balancebot
OUT=${OUT:-out/square}
./build/balancebot sim --scenario square --out "$OUT" "$@"
echo
echo "results: $OUT/summary.json (metrics), $OUT/telemetry.csv (one row per tick), $OUT/report.html (open in a browser)"
