#!/usr/bin/env bash
# `balancebot board` and `balancebot hw-check` against fake device trees: the
# worked example of docs/robot.md, the shipped board files, and the reference
# table in docs/robot.md. $1 = path to the balancebot binary.
set -euo pipefail
BIN=${1:-build/balancebot}
T=$(mktemp -d)
# Cleanup never fails: under set -e a failing trap command would turn a passing run into exit 1
# (a background job already killed but not yet reaped makes kill fail).
cleanup() { local p; for p in $(jobs -p); do kill -9 "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; rm -rf "$T" || true; }
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# The shipped board files are the built-in boards, and docs/robot.md carries the current reference.
for b in bbblue-4x-ti bbblue-5x; do
  diff -u "config/boards/$b.yaml" <("$BIN" board --show "$b") || fail "config/boards/$b.yaml differs from board --show $b"
  "$BIN" board --check "config/boards/$b.yaml" | grep -q "^ok: $b$" || fail "config/boards/$b.yaml does not load"
done
"$BIN" board --reference > "$T/ref.md"
grep -qxF -f <(head -3 "$T/ref.md") docs/robot.md || fail "docs/robot.md lacks the board reference"
python3 - "$T/ref.md" docs/robot.md <<'EOF' || fail "docs/robot.md's board reference is stale: paste balancebot board --reference"
import sys
ref, doc = open(sys.argv[1]).read(), open(sys.argv[2]).read()
sys.exit(0 if ref in doc else 1)
EOF

# A bad board file: file:line:col, key and reason; exit code 2.
sed 's/^  rotation: .*/  rotation: [[1, 0, 0], [0, 1, 0], [0, 1, 1]]/' config/boards/bbblue-5x.yaml > "$T/bad.yaml"
line=$(grep -n '^  rotation:' "$T/bad.yaml" | cut -d: -f1)
set +e
"$BIN" board --check "$T/bad.yaml" 2> "$T/bad.err"; rc=$?
set -e
[[ $rc -eq 2 ]] || fail "bad board file: exit $rc, expected 2"
grep -q "$T/bad.yaml:$line:[0-9]*: imu.rotation: must be orthonormal" "$T/bad.err" || { cat "$T/bad.err"; fail "bad board message"; }

# Worked example (docs/robot.md): a fake 5.x tree, detect, hw-check.
"$BIN" board --fake-tree "$T/tree" --board bbblue-5x | grep -q "wrote a fake bbblue-5x device tree" || fail "fake tree"
"$BIN" board --detect --root "$T/tree" > "$T/detect.txt" || fail "detect found no board"
grep -q "^board: bbblue-5x$" "$T/detect.txt" || fail "detect did not pick bbblue-5x"
grep -q "^bbblue-4x-ti: does not match$" "$T/detect.txt" || fail "detect matched 4x-ti on a 5.x tree"
grep -q "\[no\] kernel 5.10.168-ti-r73 is outside major versions 4..4" "$T/detect.txt" || fail "detect reason"
"$BIN" board --detect --root "$T/tree" --json | jq -e '.match == "bbblue-5x"' > /dev/null || fail "detect --json"

"$BIN" hw-check --root "$T/tree" --fake-devices > "$T/hw.txt" || { cat "$T/hw.txt"; fail "hw-check on the fake tree"; }
grep -q "^ok      imu: MPU-9250 on fake MPU-9250: accel \[0.00, 0.00, 9.81\] m/s^2" "$T/hw.txt" || { cat "$T/hw.txt"; fail "imu line"; }
grep -q "^ok      battery: 7.40 V" "$T/hw.txt" || fail "battery line"
grep -q "^ok      encoder_left: count 0 at $T/tree/sys/bus/counter/devices/counter0" "$T/hw.txt" || fail "encoder line"
grep -q "^all devices ok$" "$T/hw.txt" || fail "summary line"
"$BIN" hw-check --root "$T/tree" --fake-devices --json | jq -e '.ok == true and (.devices | length) >= 12' > /dev/null || fail "hw-check --json"

grep -q "^ok      pinmux: 14 pads in their modes ($T/tree/sys/kernel/debug/pinctrl/44e10800.pinmux-pinctrl-single/pins)$" "$T/hw.txt" \
  || { cat "$T/hw.txt"; fail "pinmux line"; }

# hw-check --orient (docs/robot.md, "IMU orientation"): the poses confirmed through a pipe, a scripted
# user tilting the fake MPU of a robot built as the board says; the measured board written whole.
printf '\n\n\n' | "$BIN" hw-check --root "$T/tree" --board bbblue-5x --fake-devices --orient --write "$T/b.yaml" > "$T/orient.txt" 2> "$T/orient.err" \
  || { cat "$T/orient.txt" "$T/orient.err"; fail "hw-check --orient"; }
grep -q '^imu.rotation: \[\[0, -1, 0\], \[1, 0, 0\], \[0, 0, 1\]\] (forward tilt 25.0 deg, right-wheel tilt 25.0 deg, axes 90 deg apart, 0.0 deg from the chip axes at most; gyro turned 2[456] and 2[456] deg)$' "$T/orient.txt" \
  || { cat "$T/orient.txt"; fail "orient result line"; }
grep -q "^the board bbblue-5x has this rotation$" "$T/orient.txt" || fail "orient comparison line"
grep -q "^wrote $T/b.yaml (board bbblue-5x with the measured imu.rotation)$" "$T/orient.txt" || fail "orient wrote line"
grep -q "^Pose 2 of 3: tilt the robot forward (top toward its front, nose down) by 20-30 degrees" "$T/orient.err" || { cat "$T/orient.err"; fail "orient prompts"; }
# The 180-degree twin is measured as such and written; an existing file is kept unless --force.
sed 's/^  rotation: .*/  rotation: [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]/' config/boards/bbblue-5x.yaml > "$T/twin.yaml"
set +e
printf '\n\n\n' | "$BIN" hw-check --board "$T/twin.yaml" --fake-devices --orient --write "$T/b.yaml" > "$T/again.txt" 2> "$T/again.err"; rc=$?
set -e
[[ $rc -eq 1 ]] && grep -q "$T/b.yaml: exists; give --force to replace it" "$T/again.err" || { cat "$T/again.err"; fail "orient overwrote without --force"; }
grep -q '^  rotation: \[\[0, -1, 0\], \[1, 0, 0\], \[0, 0, 1\]\]$' "$T/b.yaml" || fail "the refused write changed the file"
printf '\n\n\n' | "$BIN" hw-check --board "$T/twin.yaml" --fake-devices --orient --write "$T/b.yaml" --force > "$T/again.txt" 2> /dev/null || fail "orient --force"
grep -q '^  rotation: \[\[0, 1, 0\], \[-1, 0, 0\], \[0, 0, 1\]\]$' "$T/b.yaml" || { cat "$T/b.yaml"; fail "twin not written"; }
"$BIN" board --check "$T/b.yaml" | grep -q "^ok: bbblue-5x$" || fail "the written board does not load"
ls "$T" | grep -q '^b.yaml.' && fail "a temporary file was left beside b.yaml"
# Input that ends before the last pose: refused, nothing written.
set +e
printf '\n' | "$BIN" hw-check --board bbblue-5x --fake-devices --orient --write "$T/none.yaml" > /dev/null 2> "$T/ended.err"; rc=$?
set -e
[[ $rc -eq 1 ]] && grep -q "the input ended before pose 2 was confirmed with Enter" "$T/ended.err" || { cat "$T/ended.err"; fail "ended input"; }
[[ ! -e "$T/none.yaml" ]] || fail "a board was written from two poses"
set +e
"$BIN" hw-check --board bbblue-5x --write "$T/none.yaml" > /dev/null 2> "$T/usage.err"; rc=$?
set -e
[[ $rc -eq 2 ]] && grep -q "\-\-write goes with \-\-orient" "$T/usage.err" || fail "--write without --orient"

# Without the in-process fakes the plain files are no character devices: named, with errno text, exit 1.
set +e
"$BIN" hw-check --root "$T/tree" --board bbblue-5x > "$T/real.txt" 2>&1; rc=$?
set -e
[[ $rc -eq 1 ]] || fail "hw-check on plain files: exit $rc"
grep -q "^PROBLEM imu: IMU (I2C 0x68): $T/tree/dev/i2c-2: Inappropriate ioctl for device" "$T/real.txt" || { cat "$T/real.txt"; fail "imu problem line"; }
grep -q "^PROBLEM motors: GPIO 44e07000.gpio line 20" "$T/real.txt" || fail "gpio problem line"
grep -q "^ok      battery:" "$T/real.txt" || fail "sysfs devices still ok"

# The kernel's IMU driver holding the chip is named, with the unbind command.
"$BIN" board --fake-tree "$T/held" --board bbblue-5x --kernel-imu-driver > /dev/null
set +e
"$BIN" hw-check --root "$T/held" --board bbblue-5x > "$T/held.txt"; set -e
grep -q "inv-mpu6050-i2c holds the IMU; release it with: echo 2-0068 | sudo tee /sys/bus/i2c/drivers/inv-mpu6050-i2c/unbind" "$T/held.txt" \
  || { cat "$T/held.txt"; fail "kernel driver line"; }

# A missing encoder: named with what to try; the other devices still report.
rm -rf "$T/tree/sys/bus/counter/devices/counter1"
set +e
"$BIN" hw-check --root "$T/tree" --board bbblue-5x --fake-devices > "$T/miss.txt"; rc=$?; set -e
[[ $rc -eq 1 ]] || fail "missing encoder: exit $rc"
grep -q "^PROBLEM encoder_right: right encoder (E2): .*48302180.*No such file or directory (no counter device for it" "$T/miss.txt" \
  || { cat "$T/miss.txt"; fail "missing encoder line"; }
grep -q "^ok      encoder_left" "$T/miss.txt" || fail "left encoder"

# Motor test on a 4.x-ti tree: a helper turns the left wheel while its PWM has a duty;
# the right wheel never moves. Refused without the typed confirmation.
"$BIN" board --fake-tree "$T/t4" --board bbblue-4x-ti > /dev/null
"$BIN" board --detect --root "$T/t4" | grep -q "^board: bbblue-4x-ti$" || fail "detect 4x-ti"
set +e
echo no | "$BIN" hw-check --root "$T/t4" --fake-devices --motors > /dev/null 2> "$T/confirm.err"; rc=$?; set -e
[[ $rc -eq 2 ]] && grep -q "motor test not confirmed" "$T/confirm.err" || fail "motor test ran without confirmation"
# A 4.19-ti kernel names the exported channel pwm-N:M.
DUTY="$T/t4/sys/class/pwm/pwmchip0/pwm-0:0/duty_cycle"
POS="$T/t4/sys/devices/platform/ocp/48300000.epwmss/48300180.eqep/position"
( n=0; while :; do d=$(cat "$DUTY" 2>/dev/null || echo 0); if [[ -n "$d" && "$d" != 0 ]]; then n=$((n + 7)); printf '%010d\n' "$n" 1<> "$POS"; fi; sleep 0.01; done ) &
set +e
echo yes | "$BIN" hw-check --root "$T/t4" --fake-devices --motors --spin-s 0.4 > "$T/motors.txt" 2>/dev/null; rc=$?; set -e
kill %1 2>/dev/null || true; wait %1 2>/dev/null || true
[[ $rc -eq 1 ]] || fail "motor test: exit $rc, expected 1 (the right wheel does not move)"
grep -q "^ok      motor_test_left: moved forward: [0-9]* counts forward, right encoder 0" "$T/motors.txt" || { cat "$T/motors.txt"; fail "left wheel"; }
grep -q "^PROBLEM motor_test_right: did not move: 0 counts forward, left encoder [0-9]*. Check motor M2, encoder E2" "$T/motors.txt" \
  || { cat "$T/motors.txt"; fail "right wheel"; }
[[ $(cat "$T/t4/sys/class/pwm/pwmchip0/pwm-0:0/enable") == 0 ]] || fail "left PWM left enabled after the test"
echo "board and hw-check command line: ok"
