#!/usr/bin/env bash
# `balancebot design`'s damp table (docs/control.md, "Poles: damp") against an
# independent computation in Python (cmath, from the closed-loop poles that
# design --json prints): s = ln(z)/dt, wn = |s|, zeta = -Re(s)/|s|, tau = -1/Re(s),
# for the LQR and the PID cascade, and the text table carries the same rows.
# $1 = path to the balancebot binary.
set -euo pipefail
BIN=${1:-build/balancebot}
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
"$BIN" design --json > "$T/d.json"
"$BIN" design > "$T/d.txt"
python3 - "$T/d.json" "$T/d.txt" <<'PY'
import cmath, json, math, sys
d = json.load(open(sys.argv[1]))
text = open(sys.argv[2]).read()
dt = d["dt"]
for loop, poles in (("lqr", d["lqr"]["closed_loop_poles"]), ("pid", d["pid"]["closed_loop_poles"])):
    rows = d["damp"][loop]
    assert len(rows) == len(poles), (loop, len(rows), len(poles))
    want = []
    for re_, im in poles:
        s = cmath.log(complex(re_, im)) / dt
        wn = abs(s)
        want.append((wn, im, -s.real / wn, -1.0 / s.real, abs(complex(re_, im))))
    want.sort()
    for w, r in zip(want, rows):
        wn, im, zeta, tau, mag = w
        got = (r["natural_frequency_radps"], r["pole"][1], r["damping"], r["time_constant_s"], r["magnitude"])
        for a, b in zip(got, (wn, im, zeta, tau, mag)):
            assert math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12), (loop, got, w)
        # the text table shows the row with 4 significant digits
        line = f"{r['magnitude']:10.3e} {r['damping']:10.3e} {r['natural_frequency_radps']:14.3e} {r['time_constant_s']:14.3e}"
        assert line in text, (loop, line)
    # every pole is stable, so every time constant is positive
    assert all(r["time_constant_s"] > 0 for r in rows), loop
print("design_damp_test: ok")
PY
