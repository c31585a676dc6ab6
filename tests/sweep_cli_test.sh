#!/usr/bin/env bash
# balancebot sweep from the command line (docs/sweeps.md): a failed run's
# printed command reproduces it; --jobs and --shard change nothing in
# runs.csv (byte for byte, after merge); the report of a kept run gives the
# verdict of its row (success, failed_targets); bad input is refused with exit
# code 2.
set -uo pipefail
BIN=$(realpath "$1")
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
cd "$TMP" || exit 1
fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; fi; }

# tilt-recovery with the LQR from 0.2 to 1.1 rad: the large tilts fall.
SWEEP=(sweep --scenario tilt-recovery --controller lqr --duration 4 --vary initial-tilt=grid:0.2:1.1:4
       --vary robot.body_mass_kg=uniform:1.1:1.3 --runs 2 --seed 5)
"$BIN" "${SWEEP[@]}" --jobs 2 --out whole > whole.txt 2> whole.err
check "sweep exits 0" "[ $? -eq 0 ]"
check "runs.csv has a header and 8 rows" "[ \$(wc -l < whole/runs.csv) -eq 9 ]"
check "sweep.html and sweep.json written" "[ -s whole/sweep.html ] && [ -s whole/sweep.json ]"
check "no progress when stderr is no terminal" "[ ! -s whole.err ]"
check "header" "head -1 whole/runs.csv | grep -q '^index,seed,initial-tilt,robot.body_mass_kg,fell,fall_time_s,max_abs_true_theta_rad,recovered,upright_time_s,success,failed_targets,error,command$'"
check "summary line" "grep -Eq '^sweep tilt-recovery: 8 runs, [0-9]+ succeeded' whole.txt"
check "some runs failed, some succeeded" "grep -q ',0,fell safety.armed_at_end recovered,,balancebot sim' whole/runs.csv && grep -q ',1,,,balancebot sim' whole/runs.csv"
check "a failed run's targets on stdout" "grep -q '^    failed targets: fell safety.armed_at_end recovered$' whole.txt"
check "the text map" "grep -q '^| initial-tilt | 0.2 | 0.5 | 0.8 | 1.1 |' whole.txt"

# The first failed run's command, printed on stdout, reproduces it: same
# fall, same metrics, exactly.
cmd=$(grep -m1 -E '^  run [0-9]+: balancebot sim ' whole.txt | sed -E 's/^  run [0-9]+: //')
idx=$(grep -m1 -E '^  run [0-9]+: balancebot sim ' whole.txt | sed -E 's/^  run ([0-9]+):.*/\1/')
check "a failed run is printed" "[ -n \"$cmd\" ]"
check "the CSV holds the same command" "grep -qF \"$cmd\" whole/runs.csv"
eval "${cmd/balancebot/$BIN} --json" > repro.json
check "the command runs" "[ $? -eq 0 ]"
python3 - "$idx" whole/runs.csv repro.json <<'PY' || { echo "FAIL: reproduction differs"; fail=1; }
import csv, json, math, sys
idx, rows, s = sys.argv[1], list(csv.DictReader(open(sys.argv[2]))), json.load(open(sys.argv[3]))
row = next(r for r in rows if r["index"] == idx)
assert row["success"] == "0", row
got = {"fell": float(s["fell"]), "recovered": float(s["recovered"]),
       "max_abs_true_theta_rad": s["safety_log"]["max_abs_true_theta_rad"],
       "fall_time_s": s["fall_time_s"], "upright_time_s": s["upright_time_s"]}
for k, v in got.items():
    want = float(row[k]) if row[k] != "" else None
    v = None if v is None else float(v)
    assert want == v, (k, want, v)
assert s["seed"] == int(row["seed"]), (s["seed"], row["seed"])
print("reproduced run", idx, "fell", s["fell"], "at", s["fall_time_s"])
PY

# --jobs 1 and three shards (merged in any order): the same runs.csv, byte for byte.
"$BIN" "${SWEEP[@]}" --jobs 1 --out one > /dev/null 2>&1 || fail=1
check "--jobs 1 = --jobs 2" "cmp -s one/runs.csv whole/runs.csv"
for k in 1 2 3; do "$BIN" "${SWEEP[@]}" --shard $k/3 --out shard$k > /dev/null 2>&1 || fail=1; done
check "a shard holds its slice" "[ \$(wc -l < shard2/runs.csv) -eq 4 ]"
"$BIN" sweep merge shard3 shard1 shard2 --out merged > merged.txt 2>&1
check "merge exits 0" "[ $? -eq 0 ]"
check "merged runs.csv = unsharded" "cmp -s merged/runs.csv whole/runs.csv"
check "merged sweep.html = unsharded" "cmp -s merged/sweep.html whole/sweep.html"
check "merge prints the summary" "diff <(grep -v '^wrote' merged.txt) <(grep -v '^wrote' whole.txt) > /dev/null"

# --keep-telemetry worst:2 re-runs the two worst with their files.
"$BIN" "${SWEEP[@]}" --keep-telemetry worst:2 --out kept > kept.txt 2>&1 || fail=1
check "two worst runs kept" "[ \$(ls kept/worst | wc -l) -eq 2 ] && ls kept/worst/run-*/telemetry.csv > /dev/null && ls kept/worst/run-*/report.html > /dev/null"
check "kept runs.csv = the sweep's" "cmp -s kept/runs.csv whole/runs.csv"
# A kept run is its row's command: the same telemetry, byte for byte.
kidx=$(ls kept/worst | head -1 | sed 's/run-//')
kcmd=$(python3 -c "import csv,sys; print(next(r['command'] for r in csv.DictReader(open('whole/runs.csv')) if r['index'] == sys.argv[1]))" "$kidx")
eval "${kcmd/balancebot/$BIN}" > /dev/null 2>&1
check "a kept run = its command's run" "cmp -s run-$kidx/telemetry.csv kept/worst/run-$kidx/telemetry.csv"

# The report and the sweep judge a run alike: the PID cascade on the square
# completes every lap, but on the corrected model (the rotors turning with the
# motors, the cascade redesigned on it) the run with the centre of mass high
# (0.182 m, believed 0.14 m) rocks up to 0.42 rad and strays past the report's
# 0.05 m cross-track target (0.38 m) and its 0.05 m end-error target (0.11 m)
# without falling; the low one (0.098 m) now keeps within 38 mm. For every run
# kept with its files, the verdict of `report --json` and the one in its
# report.html (the headline's PASS/FAIL lines) are the row's success and
# failed_targets.
"$BIN" sweep --scenario square --controller pid --vary robot.com_height_m=grid:0.098:0.182:3 --keep-telemetry worst:3 --out agree > agree.txt 2>&1
check "agreement sweep exits 0" "[ $? -eq 0 ]"
check "one run completed but fails on the cross-track and end-error targets alone" "[ \$(awk -F, '\$4 == 0 && \$7 == 1 && \$12 == 0 && \$13 == \"path.max_cross_track_m end_error.distance_m\"' agree/runs.csv | wc -l) -eq 1 ]"
check "every lap completed" "[ \$(awk -F, 'NR > 1 && \$7 == 1' agree/runs.csv | wc -l) -eq 3 ]"
for d in agree/worst/run-*; do "$BIN" report "$d" --out "$d/again.html" --json > "$d/report.json" || fail=1; done
python3 - agree/runs.csv agree/worst <<'PY' || { echo "FAIL: report and sweep disagree"; fail=1; }
import csv, json, os, re, sys
rows = {r["index"]: r for r in csv.DictReader(open(sys.argv[1]))}
kept = sorted(os.listdir(sys.argv[2]))
assert len(kept) == 3, kept
verdicts = set()
for name in kept:
    row = rows[name.split("-")[1]]
    want = {"pass": row["success"] == "1", "failed_targets": row["failed_targets"].split()}
    got = json.load(open(os.path.join(sys.argv[2], name, "report.json")))["run"]["verdict"]
    assert got == want, (name, got, want)
    for page in ("report.html", "again.html"):
        html = open(os.path.join(sys.argv[2], name, page)).read()
        data = json.loads(re.search(r'<script id="bb-data" type="application/json">(.*?)</script>', html, re.S).group(1))
        v = data["runs"][0]["verdict"]
        assert {"pass": v["pass"], "failed_targets": v["failed_targets"]} == want, (name, page, v, want)
        assert [c["key"] for c in v["checks"] if not c["pass"]] == want["failed_targets"], (name, page, v)
    verdicts.add(want["pass"])
assert verdicts == {True, False}, verdicts  # a run of each kind
print("report and sweep agree on", len(kept), "runs")
PY

# On a terminal (a pty from script(1)), the progress goes to stderr; --quiet silences it.
if command -v script > /dev/null; then
  script -qec "'$BIN' sweep --scenario balance --duration 2 --runs 3 --out tty > /dev/null" /dev/null > tty.txt 2>&1
  check "progress on a terminal" "grep -q 'sweep: 3/3 runs, 0 failed' tty.txt"
  script -qec "'$BIN' sweep --scenario balance --duration 2 --runs 3 --quiet --out tty > /dev/null" /dev/null > tty.txt 2>&1
  check "--quiet: no progress" "! grep -q 'sweep:' tty.txt"
fi

# Bad input: "balancebot: sweep: ..." and exit code 2.
bad() {  # bad NAME EXPECTED-TEXT ARGS...
  local name=$1 want=$2; shift 2
  "$BIN" sweep --duration 1 --out bad "$@" > bad.out 2>&1
  local rc=$?
  if [ $rc -ne 2 ] || ! grep -qF -- "$want" bad.out || ! grep -q '^balancebot: ' bad.out; then
    echo "FAIL: $name (exit $rc):"; cat bad.out; fail=1
  fi
}
bad "unknown option key" "did you mean 'initial-tilt'" --vary initial-tlit=grid:0:1:3
bad "unknown config key" "robot.body_mas_kg" --vary robot.body_mas_kg=uniform:1:2
bad "malformed distribution" "unknown kind 'gauss'" --vary robot.body_mass_kg=gauss:1:2
bad "LO > HI" "LO > HI" --vary robot.body_mass_kg=uniform:2:1
bad "grid N < 1" "N must be in [1, 100000]" --vary initial-tilt=grid:0:1:0
bad "not a number" "'x' is not a finite number" --vary robot.body_mass_kg=uniform:1:x
bad "N < 1 runs" "--runs must be >= 1" --runs 0
bad "bad shard" "need 1 <= K <= N" --shard 4/3
bad "malformed shard" "expected K/N" --shard two
bad "option with --vary-config" "use --vary" --vary-config initial-tilt=uniform:0:1
bad "unknown scenario" "did you mean 'balance'" --scenario balanse
bad "jobs 0" "--jobs must be in [1, 1024]" --jobs 0
bad "keep-telemetry" "expected worst:K" --keep-telemetry best:3
bad "fault key without a fault" "no --fault to vary" --vary fault-start=uniform:0:1
bad "fault field missing" "has no VALUE to vary" --fault imu-stuck@0.5:0.1 --vary fault-value=uniform:0:1
bad "misspelt option" "did you mean '--vary'" --vry robot.body_mass_kg=uniform:1:2
"$BIN" sweep merge whole nothing --out m2 > bad.out 2>&1
check "merge of a non-sweep dir: exit 2" "[ $? -eq 2 ] && grep -q 'nothing is not a sweep directory' bad.out"
"$BIN" sweep merge shard1 shard2 --out m3 > bad.out 2>&1
check "merge with a shard missing: exit 2" "[ $? -eq 2 ] && grep -q 'runs missing' bad.out"

# tune's own options: named once, by their flags
for args in "--iterations -1|--iterations must be in [0, 10000]" "--population 0|--population must be in [1, 100]" \
            "--max-overshoot -1|--max-overshoot must be >= 0 and --max-settling > 0"; do
  "$BIN" tune --controller lqr ${args%%|*} --out tune-bad > bad.out 2>&1
  check "tune ${args%%|*}: exit 2, one 'tune:' and the flag" "[ $? -eq 2 ] && [ \"\$(cat bad.out)\" = 'balancebot: tune: ${args#*|}' ]"
done

exit $fail
