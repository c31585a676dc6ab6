#!/usr/bin/env bash
# balancebot sim from the command line: outputs, determinism by seed, and
# bad options refused with exit code 2 and a message naming the option.
set -uo pipefail
BIN=$1
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail=0
check() { if ! eval "$2"; then echo "FAIL: $1"; fail=1; fi; }

# fall: runs until the body touches the ground, writes both files.
"$BIN" sim --scenario fall --out "$TMP/fall" > "$TMP/fall.txt" 2>&1
check "fall exits 0" "[ $? -eq 0 ]"
check "fall writes telemetry.csv" "[ -s $TMP/fall/telemetry.csv ]"
check "fall writes summary.json" "[ -s $TMP/fall/summary.json ]"
header=",$(head -1 "$TMP/fall/telemetry.csv"),"
for c in t theta theta_dot phi phi_dot x y psi u_left u_right enc_left enc_right gyro_x gyro_y gyro_z accel_x accel_y accel_z \
         mode armed true_x true_y true_psi true_theta true_phi fault; do
  check "telemetry column $c" "[[ '$header' == *,$c,* ]]"
done
check "summary says it fell" "grep -q '\"fell\": true' $TMP/fall/summary.json"
check "summary names scenario and seed" "grep -q '\"scenario\": \"fall\"' $TMP/fall/summary.json && grep -q '\"seed\": 1' $TMP/fall/summary.json"

# Same seed: byte-identical telemetry; another seed: different noise.
for d in a b; do "$BIN" sim --scenario open-loop --duty 0.1 --duration 1 --seed 7 --out "$TMP/$d" > /dev/null || fail=1; done
"$BIN" sim --scenario open-loop --duty 0.1 --duration 1 --seed 8 --out "$TMP/c" > /dev/null || fail=1
check "same seed, same bytes" "cmp -s $TMP/a/telemetry.csv $TMP/b/telemetry.csv"
check "other seed, other bytes" "! cmp -s $TMP/a/telemetry.csv $TMP/c/telemetry.csv"
# t is the tick index times the period, printed exactly (not 9.989999999999831).
"$BIN" sim --scenario balance --duration 10 --out "$TMP/t" > /dev/null || fail=1
check "t column is k dt exactly" "[[ \$(cut -d, -f1 $TMP/t/telemetry.csv | sed -n '2p;3p;1001p;1002p' | paste -sd' ') == '0 0.01 9.99 10' ]]"

# A fault shows in the fault column (imu-dropout is bit 1 -> value 2).
"$BIN" sim --scenario open-loop --duration 0.5 --fault imu-dropout@0.2:0.1 --out "$TMP/f" > /dev/null || fail=1
col=$(head -1 "$TMP/f/telemetry.csv" | tr ',' '\n' | grep -n '^fault$' | cut -d: -f1)
check "fault column marks the dropout" "[ \$(cut -d, -f$col $TMP/f/telemetry.csv | grep -c '^2$') -eq 10 ]"

# --json prints the summary.
check "--json summary" "\"$BIN\" sim --scenario fall --json --out $TMP/j | grep -q '\"fall_time_s\"'"

# Bad options: exit 2, message names the problem.
refuse() {  # description, expected text, args...
  local what=$1 want=$2; shift 2
  local err rc
  err=$("$BIN" sim --out "$TMP/bad" "$@" 2>&1 >/dev/null); rc=$?
  if [ $rc -ne 2 ]; then echo "FAIL: $what: exit $rc, expected 2"; fail=1; fi
  if ! grep -qF -- "$want" <<< "$err"; then echo "FAIL: $what: message '$err' lacks '$want'"; fail=1; fi
}
refuse "unknown scenario" "--scenario nosuch: unknown scenario" --scenario nosuch
refuse "negative duration" "--duration must be a non-negative" --scenario fall --duration -1
refuse "fault after the run" "after the end of the run" --scenario open-loop --duration 1 --fault push@2
refuse "unknown fault" "unknown fault kind 'wobble'" --scenario fall --fault wobble@1
refuse "malformed fault" "start time 'x' is not a number" --scenario fall --fault push@x
refuse "malformed plant override" "--plant-set robot.body_mass_kg: " --scenario fall --plant-set robot.body_mass_kg
refuse "bad plant value" "--plant-set robot.body_mass_kg=-1: robot.body_mass_kg: must be > 0" --scenario fall --plant-set robot.body_mass_kg=-1
refuse "missing plant file" "--plant /nonexistent.yaml" --scenario fall --plant /nonexistent.yaml
refuse "bad controller" "--controller" --scenario fall --controller mpc
refuse "bad direction" "--direction must be ccw or cw" --scenario square --direction up
refuse "option the scenario does not read" "--direction: scenario fall does not use it (used by square)" --scenario fall --direction cw
exit $fail
