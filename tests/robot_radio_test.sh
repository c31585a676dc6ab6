#!/usr/bin/env bash
# docs/robot-radio.md's worked example: `balancebot rc-calibrate` reads DSM
# frames from a (simulated) satellite receiver on a pseudo-terminal, follows
# the two prompts and writes the calibration file; plus its error cases.
set -euo pipefail
BB="${1:-build/balancebot}"
DIR="$(mktemp -d)"
trap 'rm -rf "$DIR"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

for res in 2048 1024; do
  python3 tests/dsm_pty_radio.py --resolution $res -- \
    "$BB" rc-calibrate --device {pty} --out "$DIR/cal$res.yaml" --script --json >"$DIR/out$res.json" 2>"$DIR/err$res.txt" ||
    { cat "$DIR/err$res.txt" >&2; fail "rc-calibrate ($res) exited non-zero"; }
  j="$DIR/out$res.json"
  [[ $(jq -r .resolution "$j") == "$res" ]] || fail "resolution $(jq -r .resolution "$j") != $res"
  # 1024 mode carries 10 bits: positions come back rounded down to even counts.
  ch() { jq -r ".channels[] | select(.id == $1) | .$2" "$j"; }
  even() { if [[ $res == 1024 ]]; then echo $(( $1 / 2 * 2 )); else echo "$1"; fi; }
  # Sprung sticks: min and max from the sweep, centre from step 1.
  [[ $(ch 1 min) == $(even 400) && $(ch 1 max) == $(even 1650) && $(ch 1 center) == $(even 1030) ]] ||
    fail "channel 1: $(ch 1 min) $(ch 1 center) $(ch 1 max)"
  [[ $(ch 2 min) == $(even 352) && $(ch 2 max) == $(even 1700) && $(ch 2 center) == $(even 1018) ]] ||
    fail "channel 2: $(ch 2 min) $(ch 2 center) $(ch 2 max)"
  # Throttle rests at an end: linear, centre = (342 + 1706) / 2 = 1024.
  [[ $(ch 0 center) == 1024 ]] || fail "channel 0 centre $(ch 0 center) != 1024"
  # Channel 5 never moved: defaults kept and reported.
  [[ $(ch 5 moved) == false && $(ch 5 min) == 338 && $(ch 5 max) == 1710 ]] || fail "channel 5: $(ch 5 moved) $(ch 5 min) $(ch 5 max)"
  grep -q "^  1: {min: $(even 400), center: $(even 1030), max: $(even 1650)}" "$DIR/cal$res.yaml" ||
    { cat "$DIR/cal$res.yaml" >&2; fail "calibration file lacks channel 1"; }
  grep -q "^map: {throttle: 2, turn: 1, arm: 4, mode: 5, aux1: 0, aux2: 3}" "$DIR/cal$res.yaml" || fail "map missing"
done

# --from keeps the map and reverse flags of an earlier file.
cat > "$DIR/mine.yaml" <<'YAML'
channels:
  2: {min: 300, center: 1000, max: 1800, reverse: true}
map: {throttle: 0, turn: 3}
YAML
python3 tests/dsm_pty_radio.py -- "$BB" rc-calibrate --device {pty} --from "$DIR/mine.yaml" --out "$DIR/mine2.yaml" --script \
  >/dev/null 2>&1 || fail "rc-calibrate --from exited non-zero"
grep -q "^  2: {min: 352, center: 1018, max: 1700, reverse: true}" "$DIR/mine2.yaml" || { cat "$DIR/mine2.yaml" >&2; fail "reverse lost"; }
grep -q "^map: {throttle: 0, turn: 3, arm: 4" "$DIR/mine2.yaml" || fail "map from --from lost"

# Errors: a missing device (exit 2, path and errno text); a port with no frames (exit 1).
set +e
"$BB" rc-calibrate --device /nonexistent/ttyS4 --out "$DIR/x.yaml" 2>"$DIR/e1.txt"; c1=$?
python3 - "$BB" "$DIR" <<'PY' 2>"$DIR/e2.txt"; c2=$?
import os, pty, subprocess, sys
m, s = pty.openpty()
sys.exit(subprocess.run([sys.argv[1], "rc-calibrate", "--device", os.ttyname(s), "--out", sys.argv[2] + "/y.yaml",
                         "--wait", "0.5", "--script"], stdin=subprocess.DEVNULL).returncode)
PY
"$BB" rc-calibrate --device /dev/null --out "$DIR/x.yaml" --from "$DIR/nonexistent.yaml" 2>"$DIR/e3.txt"; c3=$?
set -e
[[ $c1 == 2 ]] && grep -q "/nonexistent/ttyS4: open: No such file or directory" "$DIR/e1.txt" || { cat "$DIR/e1.txt"; fail "missing device: exit $c1"; }
[[ $c2 == 1 ]] && grep -q "no valid DSM frames on /dev/pts/.* within 0.5 s" "$DIR/e2.txt" || { cat "$DIR/e2.txt"; fail "silent port: exit $c2"; }
[[ $c3 == 2 ]] && grep -q "nonexistent.yaml: the RC calibration file cannot be opened (No such file or directory)" "$DIR/e3.txt" || { cat "$DIR/e3.txt"; fail "bad --from: exit $c3"; }
[[ ! -e "$DIR/x.yaml" && ! -e "$DIR/y.yaml" ]] || fail "a failed run wrote a file"
echo "robot_radio_test: ok"
