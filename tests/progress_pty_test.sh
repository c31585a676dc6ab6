#!/usr/bin/env bash
# The progress line (docs/commands.md, "Common options"): on a terminal, `sim`
# rewrites one stderr line with '\r' (simulated time, share, speed, ETA) and
# erases it at the end; `sim --realtime` and `run` show a status line; with --quiet, or
# when stderr is a pipe or a file, nothing of it appears. The terminal is a
# pseudo-terminal from Python's pty module. $1 = path to the balancebot binary.
set -euo pipefail
BIN=$(realpath "${1:-build/balancebot}")
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

# on_pty OUT ARGS...: runs balancebot ARGS with stderr on a pseudo-terminal
# (stdout to OUT.stdout); what it wrote to the terminal goes to OUT (raw bytes).
on_pty() {
  local out=$1; shift
  python3 - "$out" "$BIN" "$@" <<'PY'
import os, subprocess, sys
out, cmd = sys.argv[1], sys.argv[2:]
master, slave = os.openpty()
with open(out + ".stdout", "wb") as so:
    p = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=so, stderr=slave)
os.close(slave)
data = b""
while True:
    try:
        chunk = os.read(master, 65536)
    except OSError:  # EIO: the child closed the terminal
        break
    if not chunk:
        break
    data += chunk
rc = p.wait()
open(out, "wb").write(data)
sys.exit(rc)
PY
}

# sim on a terminal: at least one progress line, and the line erased at the end.
on_pty "$T/tty" sim --scenario balance --duration 20 --out "$T/a" || fail "sim on a pty exited non-zero"
grep -aq $'\rsim balance: t = [0-9.]* s of 20 s ([0-9]* %)' "$T/tty" || { cat -v "$T/tty"; fail "no progress line on the terminal"; }
python3 - "$T/tty" <<'PY' || fail "the progress line is not erased at the end"
import sys
d = open(sys.argv[1], "rb").read()
sys.exit(0 if d.endswith(b"\r\x1b[K") else 1)
PY
grep -q "^wrote " "$T/tty.stdout" || fail "stdout lost its text output"
! grep -aq "sim balance: t =" "$T/tty.stdout" || fail "progress went to stdout"
# the same run with stderr on a pipe or a file: no progress at all (and the same results)
"$BIN" sim --scenario balance --duration 20 --out "$T/b" 2>&1 >/dev/null | cat > "$T/pipe"
[[ ! -s $T/pipe ]] || { cat -v "$T/pipe"; fail "progress written to a pipe"; }
"$BIN" sim --scenario balance --duration 20 --out "$T/c" > /dev/null 2> "$T/file"
[[ ! -s $T/file ]] || { cat -v "$T/file"; fail "progress written to a file"; }
cmp -s "$T/a/telemetry.csv" "$T/b/telemetry.csv" || fail "the progress line changed the run"
# --quiet on a terminal: nothing
on_pty "$T/quiet" sim --scenario balance --duration 5 --quiet --out "$T/d" || fail "sim --quiet exited non-zero"
[[ ! -s $T/quiet ]] || { cat -v "$T/quiet"; fail "--quiet still printed to the terminal"; }
# --realtime: the status line names the safety state
on_pty "$T/rt" sim --scenario balance --realtime --duration 1.5 --out "$T/e" || fail "sim --realtime on a pty exited non-zero"
grep -aqE $'\rsim balance: t = [0-9.]+ s, (disarmed|soft_start|armed) \\([a-z_]+\\), theta = [-0-9.e]+ rad, x = [-0-9.]+ m' "$T/rt" ||
  { cat -v "$T/rt"; fail "no status line for --realtime"; }
# run (processor in the loop, paced): the status line comes from the control
# process (under the supervisor), names the safety state and the odometry pose,
# and is erased when the run ends; on a pipe, or with --quiet, nothing.
on_pty "$T/run" run --board pil --mission balance --duration 1.5 --out "$T/f" || fail "run on a pty exited non-zero"
grep -aqE $'\rrun balance: t = [0-9.]+ s, (disarmed|soft_start|armed) \\([a-z_]+\\), theta = [-0-9.e]+ rad, x = [-0-9.]+ m, y = [-0-9.]+ m \\([0-9]+ % of 1.5 s\\)' "$T/run" ||
  { cat -v "$T/run"; fail "no status line for run"; }
python3 - "$T/run" <<'PY' || fail "run's status line is not erased at the end"
import sys
sys.exit(0 if open(sys.argv[1], "rb").read().endswith(b"\r\x1b[K") else 1)
PY
grep -q "^wrote " "$T/run.stdout" || fail "run's stdout lost its text output"
"$BIN" run --board pil --mission balance --duration 1.5 --fast --out "$T/g" 2>&1 >/dev/null | cat > "$T/run-pipe"
! grep -aq "run balance: t =" "$T/run-pipe" || { cat -v "$T/run-pipe"; fail "run's status line written to a pipe"; }
on_pty "$T/run-quiet" run --board pil --mission balance --duration 1.5 --fast --quiet --out "$T/h" || fail "run --quiet exited non-zero"
! grep -aq "run balance: t =" "$T/run-quiet" || { cat -v "$T/run-quiet"; fail "run --quiet still showed the status line"; }
echo "progress_pty_test: ok"
