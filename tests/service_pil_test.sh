#!/usr/bin/env bash
# `balancebot run --service FILE` rehearsed with processor in the loop
# (docs/service.md): the start-up line; MODE while disarmed selects the next
# mission, MODE while armed does nothing; PAUSE arms and disarms; each armed
# session becomes one run folder under runs_dir with its outputs, the newest
# keep_runs kept; the green LED blinks the mission's number while disarmed;
# without PAUSE it never arms; SIGTERM ends it cleanly (the armed run kept);
# a control process killed mid-run is kept, said, and the service waits;
# a bad service file, robot configuration or button script is refused with
# file:line and key, the first two blinking the red LED until SIGTERM (exit 1).
# $1 = path to the balancebot binary.
set -euo pipefail
BIN=$(realpath "${1:-build/balancebot}")
T=$(mktemp -d)
cleanup() { local p; for p in $(jobs -p); do kill -9 "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; rm -rf "$T" || true; }
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
cd "$T"
"$BIN" config > robot.yaml
cat > service.yaml <<'YAML'
config: robot.yaml
missions: [balance, square]
runs_dir: runs
keep_runs: 2
square: {side_m: 0.5}
YAML

# samples FILE N: N readings of FILE 50 ms apart, on one line.
samples() { local i out=""; for ((i = 0; i < $2; i++)); do out+=$(cat "$1" 2>/dev/null || echo -); sleep 0.05; done; echo "$out"; }

# --- MODE (disarmed: balance -> square), three armed sessions of square (MODE
# while armed does nothing), two of them kept.
cat > buttons.csv <<'CSV'
t_s,button,level
1.0,mode,1
1.3,mode,0
2.8,pause,1
3.1,pause,0
3.6,mode,1
3.9,mode,0
4.5,pause,1
4.8,pause,0
6.5,pause,1
6.8,pause,0
7.5,pause,1
7.8,pause,0
9.5,pause,1
9.8,pause,0
10.5,pause,1
10.8,pause,0
CSV
t0=$(date +%s.%N)
"$BIN" run --board pil --service service.yaml --pil-buttons buttons.csv --out pil > out.txt 2> err.txt ||
  { cat err.txt; fail "the service exited with $?"; }
echo "service rehearsal: $(python3 -c "import sys,time; print(round(time.time() - float(sys.argv[1]), 1))" "$t0") s"
cat err.txt
grep -q "^service: ready, disarmed; missions balance, square (MODE selects, PAUSE arms and disarms); mission 1 of 2 selected: balance;" err.txt ||
  fail "no start-up line"
[[ $(grep -c "^service: MODE: " err.txt) == 1 ]] || fail "MODE switched other than once (MODE while armed must do nothing)"
grep -q "^service: MODE: mission 2 of 2 selected: square$" err.txt || fail "MODE did not select square"
[[ $(grep -c "^service: run [0-9]\{8\}-[0-9]\{6\}\(-[0-9]*\)\? (square): armed .* s: disarmed: disarm_command; outputs in runs/" err.txt) == 3 ]] ||
  fail "not three square runs ended by PAUSE"
grep -q "removed 1 old run" err.txt || fail "the rotation said nothing"
grep -q "^service: the button script has ended" err.txt || fail "no end line"
mapfile -t runs < <(ls runs)
[[ ${#runs[@]} == 2 ]] || fail "runs_dir holds ${#runs[@]} entries, not the newest 2: ${runs[*]}"
for r in "${runs[@]}"; do
  [[ $r =~ ^[0-9]{8}-[0-9]{6}(-[0-9]+)?$ ]] || fail "run folder name $r"
  for f in telemetry.csv config.yaml summary.json report.html; do [[ -s runs/$r/$f ]] || fail "runs/$r/$f missing"; done
  jq -e --arg d "runs/$r" '.mission == "square" and .service.armed == true and .service.mission_index == 1 and
        .service.end_reason == "disarmed: disarm_command" and .pause_presses == 2 and .outputs.summary_json == ($d + "/summary.json")' \
    "runs/$r/summary.json" > /dev/null || fail "runs/$r/summary.json: $(jq -c '{mission, service, pause_presses, outputs}' "runs/$r/summary.json")"
done
[[ -z $(ls -A runs | grep -v '^[0-9]') ]] || fail "something half-written left in runs: $(ls -A runs)"
[[ ! -s out.txt ]] || fail "the service wrote on stdout: $(cat out.txt)"

# --- Without PAUSE it never arms: no run folder. Meanwhile, disarmed, the red
# LED is on and the green one blinks once (mission 1) every 1.5 s: sampled for 2 s.
printf 't_s,button,level\n3.5,mode,0\n' > idle.csv
rm -rf runs pil
"$BIN" run --board pil --service service.yaml --pil-buttons idle.csv --out pil 2> idle.err &
pid=$!
for ((i = 0; i < 100; i++)); do [[ -s pil/devices/sys/class/leds/green/brightness ]] && break; sleep 0.05; done
green=$(samples pil/devices/sys/class/leds/green/brightness 40)
red=$(samples pil/devices/sys/class/leds/red/brightness 3)
wait $pid || { cat idle.err; fail "idle service"; }
[[ -z $(ls runs) ]] || fail "the service armed by itself: $(ls runs)"
[[ $green == *1* && $green == *0* ]] || fail "the green LED does not blink while disarmed: $green"
[[ $red == *1* && $red != *0* ]] || fail "the red LED is not on while disarmed: $red"

# --- SIGTERM while waiting disarmed: exit 0, nothing kept.
rm -rf runs
"$BIN" run --board pil --service service.yaml --out pil 2> wait.err &
pid=$!
sleep 2.5
kill -TERM $pid
wait $pid || fail "SIGTERM while disarmed: exit status $? ($(cat wait.err))"
grep -q "^service: stopped by a signal$" wait.err || fail "SIGTERM while disarmed: $(cat wait.err)"
[[ -z $(ls -A runs) ]] || fail "SIGTERM while disarmed left $(ls -A runs)"

# --- SIGTERM while armed: motors off, the run kept, exit 0.
printf 't_s,button,level\n1.5,pause,1\n1.8,pause,0\n60,pause,0\n' > arm.csv
"$BIN" run --board pil --service service.yaml --pil-buttons arm.csv --out pil 2> term.err &
pid=$!
sleep 3
kill -TERM $pid
wait $pid || fail "SIGTERM: exit status $? ($(cat term.err))"
grep -q "^service: run .* (balance): armed .*: signal; outputs in" term.err || { cat term.err; fail "the run stopped by SIGTERM"; }
grep -q "^service: stopped by a signal$" term.err || fail "no stop line"
r=$(ls runs | head -1)
jq -e '.service.end_reason == "signal" and .stopped_by_signal == true' "runs/$r/summary.json" > /dev/null || fail "SIGTERM run summary"
grep -q '"cutoff_failed_actions": 0' "runs/$r/summary.json" || fail "motor cut-off"

# --- The control process killed mid-run: the supervisor cuts the motors, the
# run's files are kept, the service says so, blinks red until SIGTERM, exit 1
# (it never re-arms by itself; systemd's restart is for the service's own crash).
rm -rf runs
"$BIN" run --board pil --service service.yaml --pil-buttons arm.csv --out pil 2> kill.err &
pid=$!
sleep 3
kill -9 "$(cat runs/.incoming-*/run.pid)"
sleep 1.5
kill -0 $pid 2>/dev/null || fail "the service exited after its control process was killed: $(cat kill.err)"
kill -TERM $pid
code=0
wait $pid || code=$?
[[ $code == 1 ]] || fail "killed control process: exit status $code"
grep -q "^service: not arming: the run failed: run: the control process was ended by signal 9 (Killed); motors cut off; its files are in runs/[0-9]\{8\}-[0-9]\{6\}$" kill.err ||
  { cat kill.err; fail "killed control process: the line"; }
grep -q "^service: stopped by a signal; exit status 1 (a run failed)$" kill.err || fail "killed control process: the stop line"
r=$(ls runs)
jq -e '.supervisor.signal == 9 and .supervisor.cutoff_failed_actions == 0' "runs/$r/summary.json" > /dev/null || fail "killed run's summary"

# refused NAME SERVICE_FILE PATTERN: not armed, the red LED blinking until SIGTERM, then exit 1.
refused() {
  "$BIN" run --board pil --service "$2" --out "pil-$1" 2> "$1.err" &
  local pid=$! code=0
  sleep 1.5
  kill -0 $pid 2>/dev/null || fail "$1: exited at once ($(cat "$1.err"))"
  local blink
  blink=$(samples "pil-$1/devices/sys/class/leds/red/brightness" 8)
  kill -TERM $pid
  wait $pid || code=$?
  [[ $code == 1 ]] || fail "$1: exit status $code, not 1"
  [[ $blink == *1* && $blink == *0* ]] || fail "$1: the red LED does not blink: $blink"
  grep -q "$3" "$1.err" || { cat "$1.err"; fail "$1: no '$3'"; }
  grep -q "^service: stopped by a signal; exit status 1 (the configuration is bad)$" "$1.err" || fail "$1: no stop line"
  [[ ! -e runs-$1 ]] || fail "$1: something written"
}
printf 'config: robot.yaml\nruns_dir: runs-bad\nkeep_run: 3\n' > bad.yaml
refused bad bad.yaml "^  bad.yaml:3:1: keep_run: unknown key; did you mean 'keep_runs'?$"
grep -q "^service: not arming: invalid service file:$" bad.err || fail "bad: heading"
sed 's/^\(  *\)tip_angle_rad:.*/\1tip_angle_rad: 7/' robot.yaml > badrobot.yaml
printf 'config: badrobot.yaml\nruns_dir: runs-badrobot\n' > badrobot-service.yaml
refused badrobot badrobot-service.yaml "badrobot.yaml:[0-9]*:[0-9]*: control.limits.tip_angle_rad: must be"
refused missing nothing.yaml "^service: not arming: invalid service file:$"
grep -q "nothing.yaml: the service file cannot be opened" missing.err || fail "missing: $(cat missing.err)"

# --- A bad button script: exit 2 at once, with file and line.
printf 't_s,button,level\n1,start,1\n' > badbuttons.csv
code=0
"$BIN" run --board pil --service service.yaml --pil-buttons badbuttons.csv --out pil 2> bb.err || code=$?
[[ $code == 2 ]] || fail "bad button script: exit $code"
grep -q "badbuttons.csv:2: button must be pause or mode, got 'start'" bb.err || fail "bad button script: $(cat bb.err)"
# --- Options the service file says, and --pil-buttons without --service: exit 2.
code=0
"$BIN" run --board pil --service service.yaml --mission square 2> opt.err || code=$?
[[ $code == 2 ]] && grep -q "^balancebot: --mission is not for --service" opt.err || fail "--service --mission: exit $code, $(cat opt.err)"
code=0
"$BIN" run --board pil --pil-buttons buttons.csv 2> opt.err || code=$?
[[ $code == 2 ]] && grep -q "^balancebot: --pil-buttons needs --service" opt.err || fail "--pil-buttons alone: exit $code, $(cat opt.err)"
echo "service_pil_test: OK"
