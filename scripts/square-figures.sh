#!/usr/bin/env bash
# The square task's figures for every controller and odometry model, with sensor
# noise on and the plant 5 % off the controller's configuration (masses, inertias
# heavier; motor constants weaker) plus a gyro bias. Prints one line per run.
# Usage: bash scripts/square-figures.sh [build/balancebot] [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${1:-build/balancebot}
OUT=${2:-out/square-figures}
MISMATCH=(
  --plant-set robot.body_mass_kg=1.1151 --plant-set robot.wheel_mass_kg=0.0231
  --plant-set robot.body_pitch_inertia_kgm2=0.003948 --plant-set robot.body_yaw_inertia_kgm2=5.4957e-4
  --plant-set motors.left.inertia_kgm2=0.00126 --plant-set motors.right.inertia_kgm2=0.00126
  --plant-set motors.left.torque_constant_nm_per_a=0.2641 --plant-set motors.right.torque_constant_nm_per_a=0.26695
  --plant-set motors.left.stall_torque_nm=0.532 --plant-set motors.right.stall_torque_nm=0.513
  --plant-set motors.left.no_load_speed_radps=44.898 --plant-set motors.right.no_load_speed_radps=44.688
  --plant-set sim.imu.gyro_bias_radps=0.005
)
for controller in pid lqr; do
  for model in arc icr gyro; do
    dir="$OUT/$controller-$model"
    "$BIN" sim --scenario square --controller "$controller" --set odometry.model="$model" "${MISMATCH[@]}" --out "$dir" >/dev/null
    echo "== $controller, odometry $model: $dir/summary.json"
    "$BIN" odometry --input "$dir/telemetry.csv" | tail -n 4
  done
done
