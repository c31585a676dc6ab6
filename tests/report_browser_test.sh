#!/usr/bin/env bash
# End-to-end: generate reports with the simulator and `balancebot compare`,
# open them in headless Chromium (Debian's package, driven by playwright-core
# from web/report/node_modules) and check: no console errors, no network
# requests, every plot drawn with data, the replay moves after Play, and the
# step response / top view where the scenario has them; the headline (at most
# 10 lines, verdicts), the decoded safety event list and its bands, the
# cross-track plot of a path, and a linear prediction close to the run; the
# corner insets, the PNG/SVG/CSV exports, the print stylesheet and the design
# section; and the page of `balancebot design --html`. Screenshots are kept in
# build/test-artifacts/ for a person to look at.
#
#   report_browser_test.sh BIN [PART]   PART 1: the time-series reports (quiet,
#   10-minute, step, step comparison); 2: the path report with its exports and
#   print view, the comparison, the design page, the sweep page and `report`;
#   all (default): both. ctest runs the two parts as two tests, side by side.
set -euo pipefail
BIN=${1:?usage: report_browser_test.sh path/to/balancebot [1|2|all]}
PART=${2:-all}
[[ $PART == 1 || $PART == 2 || $PART == all ]] || { echo "report_browser_test.sh: PART must be 1, 2 or all, got $PART" >&2; exit 2; }
part() { [[ $PART == all || $PART == "$1" ]]; }
BIN=$(realpath "$BIN")
ROOT=$(pwd)
CHECK="$ROOT/web/report/tests/browser_check.mjs"
command -v node >/dev/null || { echo "node is missing: run scripts/install-deps.sh"; exit 1; }
[[ -x /usr/bin/chromium ]] || { echo "/usr/bin/chromium is missing: run scripts/install-deps.sh"; exit 1; }
[[ -d "$ROOT/web/report/node_modules/playwright-core" ]] || { echo "playwright-core is missing: run scripts/install-deps.sh"; exit 1; }
ART="$ROOT/build/test-artifacts"
mkdir -p "$ART"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
export HOME="$TMP"  # Chromium writes caches under HOME; keep them out of the user's

scenarios=$("$BIN" sim --list)
has() { grep -qE "^  $1:" <<<"$scenarios"; }

# Every report and the design page are checked in one browser session (one
# node run): the runs are made first, the groups collected in CHECKS.
CHECKS=()
check() { [[ ${#CHECKS[@]} -eq 0 ]] || CHECKS+=(--and); CHECKS+=("$@"); }

# A long, quiet run (the replay needs several seconds to move through).
"$BIN" sim --scenario open-loop --duty 0 --duration 20 --out "$TMP/quiet" >/dev/null

part 1 && check "$TMP/quiet/report.html" "$ART/report_quiet.png"

# A 10-minute run at 100 Hz (60 001 rows): loads and zooms without stalling.
if part 1; then
  "$BIN" sim --scenario open-loop --duty 0 --duration 600 --out "$TMP/long" >/dev/null
  check "$TMP/long/report.html" "$ART/report_10min.png"
fi

if part 1 && has step-position; then
  # the default controller (control.controller) is the LQR
  "$BIN" sim --scenario step-position --out "$TMP/step" >/dev/null
  # the design section against `design --json` of the run's own configuration
  "$BIN" design --config "$TMP/step/config.yaml" --json >"$TMP/step-design.json"
  check "$TMP/step/report.html" "$ART/report_step.png" --expect-step --expect-prediction \
    --expect-headline "step-position (lqr)|completed|PASSfell: false" --expect-events 2 "armed" --expect-design "$TMP/step-design.json"
  # the PID cascade's run first: the comparison's prediction is the cascade's
  "$BIN" sim --scenario step-position --controller pid --out "$TMP/step-pid" >/dev/null
  "$BIN" compare "$TMP/step-pid" "$TMP/step" --label PID --label LQR --out "$TMP/step-cmp" >/dev/null
  check "$TMP/step-cmp/report.html" "$ART/report_step_compare.png" --expect-step --expect-prediction --runs 2
fi
if part 2 && has square; then
  # exports (PNG, SVG, CSV of a zoomed plot), print stylesheet, corner insets
  "$BIN" sim --scenario square --out "$TMP/square" >/dev/null
  check "$TMP/square/report.html" "$ART/report_square.png" --expect-path --expect-crosstrack --expect-insets 4 \
    --expect-headline "square (lqr)|completed|PASScompleted: true" --expect-events 2 "armed" --check-exports --check-print
fi

if part 2; then
  # Driving open loop (a curve until it falls) against the quiet run, in one report.
  "$BIN" sim --scenario open-loop --duty 0.2 --turn-duty 0.1 --duration 5 --out "$TMP/curve" >/dev/null
  "$BIN" compare "$TMP/quiet" "$TMP/curve" --out "$TMP/cmp" >/dev/null
  check "$TMP/cmp/report.html" "$ART/report_compare.png" --runs 2

  # The design page (docs/control.md): plots, margins equal to design --json, root locus.
  "$BIN" design --html "$TMP/design.html" --json >"$TMP/design.json"
  check --design-page "$TMP/design.html" "$TMP/design.json" "$ART/design.png"
fi

node "$CHECK" "${CHECKS[@]}"
part 2 || { echo "report browser test (part $PART) passed"; exit 0; }

# A sweep's page (docs/sweeps.md): heat maps, histograms, worst runs.
"$BIN" sweep --scenario tilt-recovery --controller lqr --duration 3 --vary initial-tilt=grid:0.1:0.9:5 \
  --vary initial-rate=grid:-1:1:3 --vary robot.body_mass_kg=uniform:1.1:1.3 --quiet --out "$TMP/sweep" >/dev/null
node "$ROOT/web/report/tests/sweep_check.mjs" "$TMP/sweep/sweep.html" "$ART/sweep.png" --maps 3

# `balancebot report` rebuilds the same page from the files alone.
cp "$TMP/quiet/report.html" "$TMP/first.html"
rm "$TMP/quiet/report.html"
"$BIN" report "$TMP/quiet" >/dev/null
cmp -s "$TMP/first.html" "$TMP/quiet/report.html" || { echo "FAIL: balancebot report did not rebuild the same report.html"; exit 1; }
echo "report browser test (part $PART) passed"
