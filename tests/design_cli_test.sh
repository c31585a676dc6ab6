#!/usr/bin/env bash
# `balancebot design --json` carries the keys of docs/commands.md; a design that cannot succeed fails cleanly.
set -uo pipefail
BIN=$1
fail=0
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
json=$("$BIN" design --json) || { echo "design --json failed"; exit 1; }
/usr/bin/env python3 - "$json" <<'PY' || fail=1
import json, math, sys
d = json.loads(sys.argv[1])
for k in ["dt", "A", "B", "Ad", "Bd", "open_loop_poles", "G1", "G2", "lqr", "pid"]:
    assert k in d, f"missing key {k}"
l = d["lqr"]
assert len(l["K"]) == 4 and all(math.isfinite(v) for v in l["K"]), l["K"]
assert math.isfinite(l["Nbar"])
assert len(l["closed_loop_poles"]) == 4 and all(math.hypot(*p) < 1 for p in l["closed_loop_poles"])
p = d["pid"]
for k in ["gains", "D1", "D2", "D3", "closed_loop_poles", "stable", "inner_loop_margins"]:
    assert k in p, f"missing pid.{k}"
assert p["gains"]["theta"]["kp"] == 2.8  # control.pid.theta.kp, the seed's D1 designed on the corrected model (Table I: 3.0)
assert p["D1"]["num"] and p["D1"]["den"][0] == 1.0
assert p["stable"] is True and all(math.hypot(*z) < 1 for z in p["closed_loop_poles"])
m = p["inner_loop_margins"]
for k in ["gain_margin_abs", "gain_margin_db", "phase_crossover_radps", "phase_margin_deg", "gain_crossover_radps"]:
    assert k in m, f"missing pid.inner_loop_margins.{k}"
PY
# Human text names the results.
text=$("$BIN" design) || fail=1
for word in "K    =" "Nbar" "Verdict: stable" "phase margin"; do
  grep -qF "$word" <<<"$text" || { echo "text output lacks '$word'"; fail=1; }
done
# A design with no stabilising LQR: exit 1, reason and keys on stderr, nothing on stdout.
out=$("$BIN" design --json --set 'control.lqr.q=[0,0,0,0]' 2>"$T/err"); rc=$?
[ "$rc" -eq 1 ] || { echo "expected exit 1, got $rc"; fail=1; }
[ -z "$out" ] || { echo "stdout not empty on failure"; fail=1; }
grep -q "control.lqr.q" "$T/err" && grep -q "not weighted by Q" "$T/err" || { cat "$T/err"; fail=1; }
# Bad input: exit 2.
"$BIN" design --set control.lqr.r=-1 >/dev/null 2>&1; rc=$?
[ "$rc" -eq 2 ] || { echo "expected exit 2 for R <= 0, got $rc"; fail=1; }
# --html FILE: the design page, and stdout stays JSON with --json; an unwritable path: exit 1 naming it.
html_dir=$T/html
mkdir "$html_dir"
"$BIN" design --json --html "$html_dir/design.html" | python3 -c 'import json,sys; d=json.load(sys.stdin); assert "outer_loop_margins" in d["pid"] and "loop_margins" in d["lqr"]' || { echo "design --json --html: stdout is not the JSON"; fail=1; }
grep -q 'data-page="design"' "$html_dir/design.html" && grep -q '"pid_outer"' "$html_dir/design.html" || { echo "design --html wrote no design page"; fail=1; }
"$BIN" design --html "$html_dir/missing/design.html" >/dev/null 2>"$T/err"; rc=$?
[ "$rc" -eq 1 ] && grep -q "cannot create $html_dir/missing/design.html" "$T/err" || { echo "unwritable --html: exit $rc, $(cat "$T/err")"; fail=1; }
exit $fail
