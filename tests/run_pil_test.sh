#!/usr/bin/env bash
# `balancebot run --board pil`: the robot's code path (drivers, runtime,
# control step, supervisor) on simulated devices. Its metrics agree with
# `balancebot sim` of the same mission within 10 % (a waypoint list's path is
# measured against its waypoints); a SIGKILL of the control
# process leaves every PWM `enable` at 0 within 50 ms, and a debugger holding
# it within 100 ms (no tick for 3 periods); signals stop it cleanly;
# --plant-set changes the simulated robot alone;
# bad input is refused with exit code 2. $1 = path to the balancebot binary.
set -euo pipefail
BIN=${1:-build/balancebot}
T=$(mktemp -d)
# Cleanup never fails: under set -e a failing trap command would turn a passing run into exit 1
# (a background job already killed but not yet reaped makes kill fail).
cleanup() { local p; for p in $(jobs -p); do kill -9 "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; rm -rf "$T" || true; }
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# within A B FRACTION: |A - B| <= FRACTION * max(|A|, |B|)
within() {
  python3 -c "import sys; a, b, f = map(float, sys.argv[1:]); sys.exit(0 if abs(a - b) <= f * max(abs(a), abs(b)) else 1)" "$@"
}
compare() {  # compare KEY PIL_SUMMARY SIM_SUMMARY
  local a b
  a=$(jq -r "$1" "$2"); b=$(jq -r "$1" "$3")
  within "$a" "$b" 0.10 || fail "$1: run --board pil gives $a, sim gives $b (more than 10 % apart)"
  echo "$1: pil $a, sim $b"
}

# --- Balance 62 s (the sim scenario's length) through the driver stack, as fast as it goes.
"$BIN" run --board pil --mission balance --fast --out "$T/pil-bal" > "$T/pil-bal.txt" 2> "$T/pil-bal.err" ||
  { cat "$T/pil-bal.err"; fail "run --board pil --mission balance"; }
"$BIN" sim --scenario balance --out "$T/sim-bal" > /dev/null
P=$T/pil-bal/summary.json S=$T/sim-bal/summary.json
jq -e '.backend == "pil" and .board == "bbblue-5x" and .fell == false and .duration_s >= 60 and .safety.armed_at_end == true' "$P" > /dev/null ||
  fail "pil balance summary: $(jq -c '{backend, board, fell, duration_s, safety}' "$P")"
jq -e '.supervisor.supervised == true and .supervisor.exit_status == 0 and .supervisor.watchdog_s == 0' "$P" > /dev/null ||
  fail "pil balance supervisor (no heartbeat watch with --fast): $(jq -c .supervisor "$P")"
for k in .max_abs_theta_rad .rms_displacement_m .max_displacement_m; do compare "$k" "$P" "$S"; done
[[ -f $T/pil-bal/report.html ]] || fail "no report.html"
[[ ! -e $T/pil-bal/run.pid ]] || fail "run.pid left behind after the run"
# The default controller (control.controller) is the LQR.
grep -q "^run balance on bbblue-5x (pil), controller lqr$" "$T/pil-bal.txt" || { cat "$T/pil-bal.txt"; fail "text output"; }
# The same telemetry columns as sim, from the same code.
[[ $(head -1 "$T/pil-bal/telemetry.csv") == "$(head -1 "$T/sim-bal/telemetry.csv")" ]] || fail "telemetry header differs from sim's"

# --- The 1 m square, both controllers, on the legacy-kernel board too (eQEP files).
for c in pid lqr; do
  board=pil
  [[ $c == lqr ]] && board=pil:bbblue-4x-ti
  "$BIN" run --board "$board" --mission square --controller "$c" --fast --out "$T/pil-sq-$c" > /dev/null 2> "$T/pil-sq-$c.err" ||
    { cat "$T/pil-sq-$c.err"; fail "run --board $board --mission square --controller $c"; }
  "$BIN" sim --scenario square --controller "$c" --out "$T/sim-sq-$c" > /dev/null
  P=$T/pil-sq-$c/summary.json S=$T/sim-sq-$c/summary.json
  jq -e '.square.completed == true and .fell == false' "$P" > /dev/null || fail "pil square $c not completed: $(jq -c '{square, fell, safety}' "$P")"
  for k in .square.follow_time_s .path.rms_cross_track_m .path.max_cross_track_m; do compare "$k" "$P" "$S"; done
done

# --- A waypoint list: the summary measures the path against the waypoints the
# robot was given, as sim's does (not against the square).
"$BIN" run --board pil --mission waypoints --waypoints "$(dirname "$0")/../examples/slalom.yaml" --fast --out "$T/pil-slalom" > /dev/null ||
  fail "run --board pil --mission waypoints"
jq -e '.waypoints.completed == true and .waypoints.count == 5 and (has("square") | not) and .end_error.distance_m < 0.05 and
       .path.max_cross_track_m < 0.1 and .path.samples > 1000' "$T/pil-slalom/summary.json" > /dev/null ||
  fail "run --mission waypoints: $(jq -c '{waypoints: (.waypoints | del(.points)), end_error, path}' "$T/pil-slalom/summary.json")"

# --- Real time: SIGKILL the control process; the supervisor turns every PWM off.
"$BIN" run --board pil --mission balance --duration 30 --out "$T/kill" > "$T/kill.out" 2> "$T/kill.err" &
parent=$!
for _ in $(seq 200); do [[ -s $T/kill/run.pid ]] && break; sleep 0.05; done
[[ -s $T/kill/run.pid ]] || { cat "$T/kill.err"; fail "no run.pid while running"; }
child=$(cat "$T/kill/run.pid")
[[ $child != "$parent" ]] || fail "run.pid holds the supervisor's pid, not the control process's"
mapfile -t enables < <(find "$T/kill/devices/sys/devices" -path '*/pwmchip*/pwm*/enable' | sort)
[[ ${#enables[@]} -eq 2 ]] || fail "expected 2 PWM enable files, found ${#enables[@]}"
python3 - "$child" "${enables[@]}" <<'EOF' || fail "PWM enable not 0 within 50 ms of SIGKILL"
import os, signal, sys, time
pid, files = int(sys.argv[1]), sys.argv[2:]
def values(): return [open(f).read().strip() for f in files]
deadline = time.monotonic() + 15.0
while values() != ["1", "1"]:  # wait until the robot is armed and driving
    if time.monotonic() > deadline: sys.exit("the motors were never enabled: %s" % values())
    time.sleep(0.005)
time.sleep(0.3)
t0 = time.monotonic()
os.kill(pid, signal.SIGKILL)
while values() != ["0", "0"]:
    if time.monotonic() - t0 > 1.0: sys.exit("still %s after 1 s" % values())
    time.sleep(0.0005)
ms = (time.monotonic() - t0) * 1e3
print("PWM enable 0 %.1f ms after SIGKILL" % ms)
sys.exit(0 if ms < 50.0 else "took %.1f ms" % ms)
EOF
set +e
wait "$parent"; rc=$?
set -e
[[ $rc -eq 1 ]] || fail "run after SIGKILL of the control process: exit $rc, expected 1"
grep -q "control process was ended by signal 9 (Killed); motors cut off" "$T/kill.err" || { cat "$T/kill.err"; fail "SIGKILL message"; }
jq -e '.supervisor.signal == 9 and .supervisor.cutoff_failed_actions == 0' "$T/kill/summary.json" > /dev/null || fail "summary after SIGKILL"
[[ ! -e $T/kill/run.pid ]] || fail "run.pid left behind after SIGKILL"

# --- SIGTERM to the supervisor: forwarded, the control process halts itself and writes its summary.
"$BIN" run --board pil --mission balance --duration 30 --out "$T/term" > /dev/null 2> "$T/term.err" &
parent=$!
for _ in $(seq 200); do [[ -s $T/term/run.pid ]] && break; sleep 0.05; done
sleep 1
kill -TERM "$parent"
wait "$parent" || { cat "$T/term.err"; fail "run stopped by SIGTERM did not exit 0"; }
jq -e '.stopped_by_signal == true and .supervisor.exit_status == 0 and .duration_s < 29' "$T/term/summary.json" > /dev/null ||
  fail "SIGTERM summary: $(jq -c '{stopped_by_signal, duration_s, supervisor}' "$T/term/summary.json")"
for f in $(find "$T/term/devices/sys/devices" -path '*/pwmchip*/pwm*/enable'); do [[ $(cat "$f") == 0 ]] || fail "$f not 0 after SIGTERM"; done

# --- Driving by radio: DSM frames over a pseudo-terminal from an RC script (real time).
printf 't,throttle,turn\n0,0,0\n2.0,0.6,0\n4.0,0,0\n' > "$T/rc.txt"
"$BIN" run --board pil --mission rc --rc-script "$T/rc.txt" --duration 5 --pil-watchdog --out "$T/rc" > /dev/null 2> "$T/rc.err" ||
  { cat "$T/rc.err"; fail "run --mission rc"; }
jq -e '.devices.dsm_frames_sent > 300 and .distance_m > 0.1 and .fell == false' "$T/rc/summary.json" > /dev/null ||
  fail "rc run: $(jq -c '{devices, distance_m, fell, safety}' "$T/rc/summary.json")"
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "rc_valid") c = i } NR > 300 && $c == 1 { n++ } END { exit !(n > 100) }' "$T/rc/telemetry.csv" ||
  fail "rc_valid not 1 in telemetry"
# Helper threads below the loop: the DSM reader and the telemetry writer keep
# SCHED_OTHER while the loop runs SCHED_FIFO (they would inherit it if created after).
jq -e '.realtime.helper_threads >= 2 and .realtime.helper_threads_realtime == 0' "$T/rc/summary.json" > /dev/null ||
  fail "helper threads inherit the loop's real-time policy: $(jq -c .realtime "$T/rc/summary.json")"
jq -r '"realtime: loop fifo \(.realtime.fifo), \(.realtime.helper_threads) helper threads, \(.realtime.helper_threads_realtime) of them real-time"' "$T/rc/summary.json"
jq -e '.supervisor.watchdog_s > 0.0299 and .supervisor.watchdog_s < 0.0301 and .supervisor.hung == false' "$T/rc/summary.json" > /dev/null ||
  fail "rc run supervisor: $(jq -c .supervisor "$T/rc/summary.json")"

# --- Real time: a debugger seizes and interrupts the control process (its
# parent never sees a ptrace stop); the heartbeat watch cuts the motors.
"$BIN" run --board pil --mission balance --duration 30 --pil-watchdog --out "$T/hang" > /dev/null 2> "$T/hang.err" &
parent=$!
for _ in $(seq 200); do [[ -s $T/hang/run.pid ]] && break; sleep 0.05; done
[[ -s $T/hang/run.pid ]] || { cat "$T/hang.err"; fail "no run.pid while running"; }
mapfile -t enables < <(find "$T/hang/devices/sys/devices" -path '*/pwmchip*/pwm*/enable' | sort)
set +e
python3 - "$(cat "$T/hang/run.pid")" "${enables[@]}" <<'EOF'
import ctypes, os, sys, time
libc = ctypes.CDLL(None, use_errno=True)
PTRACE_SEIZE, PTRACE_INTERRUPT, WALL = 0x4206, 0x4207, 0x40000000
pid, files = int(sys.argv[1]), sys.argv[2:]
def values(): return [open(f).read().strip() for f in files]
deadline = time.monotonic() + 15.0
while values() != ["1", "1"]:
    if time.monotonic() > deadline: sys.exit("the motors were never enabled: %s" % values())
    time.sleep(0.005)
time.sleep(0.3)
if libc.ptrace(PTRACE_SEIZE, pid, None, None) != 0:
    print("ptrace refused: %s" % os.strerror(ctypes.get_errno())); sys.exit(77)
t0 = time.monotonic()
libc.ptrace(PTRACE_INTERRUPT, pid, None, None)
while values() != ["0", "0"]:
    if time.monotonic() - t0 > 1.0: sys.exit("still %s 1 s after the debugger stopped the control process" % values())
    time.sleep(0.0005)
ms = (time.monotonic() - t0) * 1e3
while True:  # the tracer reaps first; then the supervisor hears of the death
    _, st = os.waitpid(pid, WALL)
    if os.WIFEXITED(st) or os.WIFSIGNALED(st): break
print("PWM enable 0 %.1f ms after the debugger stopped the control process" % ms)
sys.exit(0 if ms < 100.0 else "took %.1f ms" % ms)
EOF
rc=$?
wait "$parent"; prc=$?
set -e
if [[ $rc -eq 77 ]]; then
  echo "skipped: ptrace refused here"
else
  [[ $rc -eq 0 ]] || fail "hung control process: motors not cut"
  [[ $prc -eq 1 ]] || fail "run with a hung control process: exit $prc, expected 1"
  grep -q "control process stopped ticking (no tick for 30 ms, runtime.watchdog_periods 3" "$T/hang.err" || { cat "$T/hang.err"; fail "hang message"; }
  jq -e '.supervisor.hung == true and .supervisor.signal == 9 and .supervisor.last_tick_to_cutoff_ms < 50' "$T/hang/summary.json" > /dev/null ||
    fail "summary after a hang: $(jq -c .supervisor "$T/hang/summary.json")"
  jq -r '"last tick -> cut-off \(.supervisor.last_tick_to_cutoff_ms) ms"' "$T/hang/summary.json"
fi

# --- --plant-set: a rehearsal on a simulated robot unlike the configuration
# the controller has. The battery the robot reads, through its ADC driver, is
# the plant's 11.1 V; the nominal run above read the configuration's 12 V.
"$BIN" run --board pil --mission balance --fast --duration 3 --plant-set sim.battery.voltage_v=11.1 --out "$T/pil-plant" \
  > /dev/null 2> "$T/pil-plant.err" || { cat "$T/pil-plant.err"; fail "run --board pil --plant-set"; }
mean_battery() {
  python3 -c "import csv, sys; v = [float(r['battery_v']) for r in csv.DictReader(open(sys.argv[1]))]; print(sum(v) / len(v))" "$1"
}
b_plant=$(mean_battery "$T/pil-plant/telemetry.csv"); b_nominal=$(mean_battery "$T/pil-bal/telemetry.csv")
within "$b_plant" 11.1 0.005 || fail "--plant-set sim.battery.voltage_v=11.1: the robot read $b_plant V on average"
within "$b_nominal" 12.0 0.005 || fail "the nominal pil run read $b_nominal V on average, not the configuration's 12 V"
echo "battery read: $b_plant V with --plant-set sim.battery.voltage_v=11.1, $b_nominal V without"

# --- Bad input: exit code 2 and a message naming the problem; motors never enabled.
expect2() {  # expect2 PATTERN ARGS...
  local pat=$1; shift
  set +e
  "$BIN" run "$@" > /dev/null 2> "$T/err"; local rc=$?
  set -e
  [[ $rc -eq 2 ]] || { cat "$T/err"; fail "run $*: exit $rc, expected 2"; }
  grep -q -- "$pat" "$T/err" || { cat "$T/err"; fail "run $*: message lacks '$pat'"; }
}
expect2 "no built-in board named 'nosuch'\|nosuch" --board nosuch --out "$T/x"
expect2 "--fast needs --board pil" --board bbblue-5x --fast --out "$T/x"
expect2 "--mission must be one of balance, square, waypoints, rc; got 'dance'" --board pil --mission dance --out "$T/x"
expect2 "mission rc with --board pil needs --rc-script FILE" --board pil --mission rc --out "$T/x"
expect2 "mission waypoints needs --waypoints FILE" --board pil --mission waypoints --out "$T/x"
expect2 "--duration must be > 0" --board pil --duration -1 --out "$T/x"
expect2 "runtime.watchdog_periods 2 (20 ms) is too short for the board's imu.data_ready.timeout_s (20 ms)" \
  --board pil --pil-watchdog --set runtime.watchdog_periods=2 --duration 1 --out "$T/x"
expect2 "--pil-watchdog needs real time" --board pil --pil-watchdog --fast --out "$T/x"
expect2 "--plant-set robot.body_mass_kg=-2: robot.body_mass_kg: must be > 0" --board pil --plant-set robot.body_mass_kg=-2 --out "$T/x"
expect2 "--plant-set needs --board pil (it sets the simulated robot's keys)" --board bbblue-5x --plant-set robot.body_mass_kg=1.2 --out "$T/x"
expect2 "--plant-set is not for --service" --service "$T/none.yaml" --plant-set robot.body_mass_kg=1.2
# A real board over an empty root: the first device that is missing is named, with its path and errno text.
mkdir -p "$T/empty"
set +e
"$BIN" run --board bbblue-5x --root "$T/empty" --out "$T/x" > /dev/null 2> "$T/err"; rc=$?
set -e
[[ $rc -ne 0 ]] || fail "run over an empty root succeeded"
grep -q "left motor.*$T/empty/sys/class/pwm.*No such file or directory" "$T/err" || { cat "$T/err"; fail "missing PWM message"; }
echo "run_pil_test: ok"
