#!/usr/bin/env bash
# UMBmark in the simulator: a plant whose left wheel is 1 % larger and whose
# baseline is 2 % wider than the configuration runs the square clockwise and
# counter-clockwise; calibrate-odometry computes the corrections and writes a
# configuration; the same runs with it show the return-position error shrink.
# Usage: bash scripts/umbmark-demo.sh [build/balancebot] [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${1:-build/balancebot}
OUT=${2:-out/umbmark}
PLANT=(--plant-set sim.wheel_radius_left_m=0.0406525 --plant-set robot.baseline_m=0.21012)
mkdir -p "$OUT"
for dir in cw ccw; do
  "$BIN" sim --scenario square --controller lqr --direction "$dir" "${PLANT[@]}" --out "$OUT/before-$dir" >/dev/null
done
"$BIN" calibrate-odometry --cw "$OUT/before-cw" --ccw "$OUT/before-ccw" --write "$OUT/calibrated.yaml"
for dir in cw ccw; do
  "$BIN" sim --scenario square --controller lqr --direction "$dir" --config "$OUT/calibrated.yaml" "${PLANT[@]}" \
    --out "$OUT/after-$dir" >/dev/null
done
echo
echo "Return-position error |true - odometry| at the end (m):"
for phase in before after; do
  cfg=()
  [[ $phase == after ]] && cfg=(--config "$OUT/calibrated.yaml")
  for dir in cw ccw; do
    printf '  %-6s %-3s ' "$phase" "$dir"
    "$BIN" odometry "${cfg[@]}" --input "$OUT/$phase-$dir/telemetry.csv" | awk '$1 == "arc" { print $5 }'
  done
done
