#!/usr/bin/env bash
# End to end on the command line: simulated bench measurements (noise on) ->
# motor-id and inertia recover the simulated robot's values within 2 %; bad
# input is refused with exit code 2 and a message naming what is wrong.
set -euo pipefail
BIN=$1
DIR=$(mktemp -d)
trap 'rm -rf "$DIR"' EXIT
fail=0

# within A B TOL NAME: |A/B - 1| <= TOL
within() {
  if awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN { e = a / b - 1; if (e < 0) e = -e; exit !(e <= t) }'; then
    printf '  ok   %-28s %-14s true %-14s\n' "$4" "$1" "$2"
  else
    printf '  FAIL %-28s %-14s true %-14s (more than %s off)\n' "$4" "$1" "$2" "$3"; fail=1
  fi
}

"$BIN" sim --scenario motor-test --seed 4 --out "$DIR/mt" --plant-set sim.battery.sensor_noise_v=0.02 > /dev/null
for side in left right; do
  truth=$(jq ".motor_test.motors.$side.true" "$DIR/mt/summary.json")
  R=$(jq -r .resistance_ohm <<< "$truth")
  "$BIN" motor-id --input "$DIR/mt/motor_$side.csv" --resistance "$R" --side "$side" --json > "$DIR/$side.json"
  echo "motor-id $side:"
  within "$(jq .K.value "$DIR/$side.json")" "$(jq .torque_constant_nm_per_a <<< "$truth")" 0.02 K
  within "$(jq .b.value "$DIR/$side.json")" "$(jq .friction_nms_per_rad <<< "$truth")" 0.02 b
  within "$(jq .inertia_kgm2.value "$DIR/$side.json")" "$(jq .inertia_kgm2 <<< "$truth")" 0.02 inertia
  within "$(jq .stall_torque_nm.value "$DIR/$side.json")" "$(jq .stall_torque_nm <<< "$truth")" 0.02 stall_torque
  within "$(jq .no_load_speed_radps.value "$DIR/$side.json")" "$(jq .no_load_speed_radps <<< "$truth")" 0.02 no_load_speed
  # The YAML block names the side's keys exactly as the configuration does, and loads.
  jq -r .yaml "$DIR/$side.json" > "$DIR/$side.yaml"
  grep -q "^  $side:$" "$DIR/$side.yaml" || { echo "  FAIL yaml block lacks motors.$side"; fail=1; }
  key=$(jq -r '.config | keys[]' "$DIR/$side.json" | grep -c "^motors\.$side\.")
  [[ $key -eq 7 ]] || { echo "  FAIL expected 7 config keys, got $key"; fail=1; }
done
# The pasted block is a valid configuration section: replace the seed's motors.left with it.
"$BIN" config | awk '/^motors:/ { skip = 1; next } skip && /^[^ #]/ { skip = 0 } !skip' > "$DIR/robot.yaml"
{ sed -n '/^motors:/,$p' "$DIR/left.yaml"; sed -n '/^  right:/,$p' "$DIR/right.yaml"; } >> "$DIR/robot.yaml"
if ! "$BIN" config --config "$DIR/robot.yaml" > /dev/null; then echo "  FAIL pasted YAML does not load"; fail=1; fi

for axis in pitch yaw; do
  "$BIN" sim --scenario bifilar --out "$DIR/bf-$axis" --plant-set bench.bifilar.axis=$axis > /dev/null
  b=$(jq .bifilar "$DIR/bf-$axis/summary.json")
  "$BIN" inertia --input "$DIR/bf-$axis/bifilar.csv" --axis $axis --mass "$(jq .mass_kg <<< "$b")" \
    --length "$(jq .string_length_m <<< "$b")" --separation "$(jq .separation_m <<< "$b")" --json > "$DIR/i.json"
  echo "inertia $axis:"
  within "$(jq .inertia_kgm2.value "$DIR/i.json")" "$(jq .true_inertia_kgm2 <<< "$b")" 0.02 "$(jq -r .config_key "$DIR/i.json")"
done

# Bad input: exit code 2, message naming the problem.
expect_error() {  # expect_error PATTERN -- ARGS...
  local pattern=$1; shift
  set +e; out=$("$BIN" "$@" 2>&1 >/dev/null); rc=$?; set -e
  if [[ $rc -ne 2 ]] || ! grep -q -- "$pattern" <<< "$out"; then
    echo "  FAIL $*: exit $rc, message: $out (expected: $pattern)"; fail=1
  else
    echo "  ok   refused: $out"
  fi
}
echo "bad input:"
printf 't,duty,voltage\n0,0,12\n' > "$DIR/cols.csv"
expect_error "cols.csv:1: missing column(s) 'current', 'encoder'" motor-id --input "$DIR/cols.csv" --resistance 6
expect_error "--resistance: the coil resistance must be a finite number > 0, got -6" motor-id --input "$DIR/mt/motor_left.csv" --resistance -6
expect_error "too few samples" motor-id --input <(head -5 "$DIR/mt/motor_left.csv") --resistance 6
head -1000 "$DIR/mt/motor_left.csv" > "$DIR/short.csv"
expect_error "no steady segment" motor-id --input "$DIR/short.csv" --resistance 6
# The wheel held still from the first level on (row 1002, t = 1 s): the encoder stops.
awk -F, -v OFS=, 'NR > 1001 { $5 = 0 } { print }' "$DIR/mt/motor_left.csv" > "$DIR/stuck.csv"
expect_error "does not turn" motor-id --input "$DIR/stuck.csv" --resistance 6 --settle 0.5
sed '10s/,[^,]*$/,nan/' "$DIR/mt/motor_left.csv" > "$DIR/nan.csv"
expect_error "nan.csv:10: column 'encoder': not a finite number" motor-id --input "$DIR/nan.csv" --resistance 6
expect_error "give --input FILE" inertia --mass 1 --length 1 --separation 0.2
expect_error "found" inertia --input <(printf 't,gyro\n'; for i in $(seq 0 50); do echo "$i,0.001"; done) --mass 1 --length 1 --separation 0.2
expect_error "column(s) 'gyro'" inertia --input "$DIR/cols.csv" --mass 1 --length 1 --separation 0.2
exit $fail
