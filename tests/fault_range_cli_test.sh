#!/usr/bin/env bash
# `sim --fault` range checks (issue 14): every number of a fault outside its
# allowed range is refused with exit code 2 and a message naming the fault and
# the range, before anything runs; the ends of the ranges are accepted.
# Regression: a huge enc-left-jump count used to overflow a signed integer in
# the simulator (UBSan: -1 + -9223372036854775808). $1 = the balancebot binary.
set -uo pipefail
BIN=$1
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail=0
refuse() {  # description, expected text, fault
  local err rc
  err=$("$BIN" sim --scenario open-loop --duration 0.05 --out "$TMP/bad" --fault "$3" 2>&1 >/dev/null); rc=$?
  if [ $rc -ne 2 ]; then echo "FAIL: $1: exit $rc, expected 2"; fail=1; fi
  if ! grep -qF -- "$2" <<< "$err"; then echo "FAIL: $1: message '$err' lacks '$2'"; fail=1; fi
  if [ -e "$TMP/bad/telemetry.csv" ]; then echo "FAIL: $1: the run started"; fail=1; fi
}
refuse "huge encoder jump" "enc-left-jump value must be >= -2147483647 and <= 2147483647 counts, got 1e+300" "enc-left-jump@0.01:0:1e300"
refuse "jump of -2^63" "enc-right-jump value must be >= -2147483647 and <= 2147483647 counts" "enc-right-jump@0.01::-9223372036854775808"
refuse "fractional jump" "enc-left-jump value 0.5 is not a whole number of counts" "enc-left-jump@0.01::0.5"
refuse "huge push" "push value must be >= -10 and <= 10 N s, got 1e+12" "push@0.01::1e12"
refuse "huge sag" "battery-sag value must be >= 0 and <= 100 V" "battery-sag@0:0:1000"
refuse "weak motor above 1" "motor-right-weak value must be >= 0 and <= 1, got 2" "motor-right-weak@0:0:2"
refuse "huge duration" "imu-stuck duration must be >= 0 and <= 1000000 s" "imu-stuck@0:1e300"
refuse "value on a kind without one" "rc-loss takes no VALUE" "rc-loss@0:0:1"
refuse "duration on an instant" "push is instantaneous: DURATION must be 0 or left out" "push@0:1:0.1"

# The ends of the ranges run.
for ok in "enc-left-jump@0.02::2147483647" "enc-right-jump@0.02:0:-2147483647" "push@0.02::-10" "battery-sag@0:0:100"; do
  if ! "$BIN" sim --scenario open-loop --duration 0.05 --out "$TMP/ok" --fault "$ok" >/dev/null 2>"$TMP/err"; then
    echo "FAIL: $ok refused: $(cat "$TMP/err")"; fail=1
  fi
done
# The jump shows in the encoder column: 2147483647 counts more after the fault.
col=$(head -1 "$TMP/ok/telemetry.csv" | tr ',' '\n' | grep -n '^enc_left$' | cut -d: -f1)
"$BIN" sim --scenario open-loop --duration 0.05 --out "$TMP/jump" --fault "enc-left-jump@0.02::2147483647" >/dev/null 2>&1
last=$(tail -1 "$TMP/jump/telemetry.csv" | cut -d, -f"$col")
if ! [[ $last =~ ^[0-9]+$ ]] || (( last < 2147483600 )); then echo "FAIL: enc_left after the jump is '$last'"; fail=1; fi
exit $fail
