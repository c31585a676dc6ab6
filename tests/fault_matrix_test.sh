#!/usr/bin/env bash
# The fault matrix of docs/safety.md: every simulator fault kind x pid, lqr x
# balance, square, rc x seeds 1-3, and the fault-free scenarios, run by
# balancebot_fault_matrix and tabulated by scripts/fault-matrix.py. Fails when a
# latency target is missed, motors are driven while the body is down, a
# fault-free run raises an alarm, or docs/safety.md differs from the runs.
set -euo pipefail
BIN=$(realpath "$1")
cd "$(dirname "$0")/.."
exe="$(dirname "$BIN")/balancebot_fault_matrix"
[[ -x "$exe" ]] || { echo "$exe is missing: build the balancebot_fault_matrix target"; exit 1; }
python3 scripts/fault-matrix.py --bin-dir "$(dirname "$BIN")" --jobs 2 --check
echo "fault matrix: all targets met, docs/safety.md up to date"
