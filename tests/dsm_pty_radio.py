#!/usr/bin/env python3
"""A simulated DSM satellite receiver on a pseudo-terminal, for rehearsing
`balancebot rc-calibrate` without a radio (docs/robot-radio.md).

    python3 tests/dsm_pty_radio.py [--resolution 1024|2048] -- balancebot rc-calibrate --device {pty} --out cal.yaml --script

Creates a pty, runs the command with {pty} replaced by the pty's path, and
sends DSM frames every 11 ms (22 ms at 1024) from a stick state that follows
the command's prompts the way a person would: sticks centred until step 1 is
confirmed, then every stick swept end to end (channel 5, a switch, is left
alone), then centred again and step 2 confirmed. The command's stdout is
passed through; its exit code is this script's.
"""
import argparse, os, pty, subprocess, sys, threading, time

# Positions in 11-bit counts: channel id -> value. Throttle (0) and the gear
# switch (4) rest at one end; the sprung sticks (1, 2, 3) near the middle.
CENTRE = {0: 342, 1: 1030, 2: 1018, 3: 1024, 4: 342, 5: 342}
SWEEP_ENDS = {0: (342, 1706), 1: (400, 1650), 2: (352, 1700), 3: (380, 1660), 4: (342, 1706)}


def frame(values, resolution):
    out = bytearray([0x00, 0xB2 if resolution == 2048 else 0x01])
    for cid in range(7):
        if cid in values:
            v = values[cid]
            w = (cid << 11) | v if resolution == 2048 else (cid << 10) | (v >> 1)
            out += bytes([w >> 8, w & 0xFF])
        else:
            out += b"\xff\xff"
    return bytes(out)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--resolution", type=int, choices=(1024, 2048), default=2048)
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("command", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    cmd = [c for c in a.command if c != "--"]
    master, slave = pty.openpty()
    path = os.ttyname(slave)
    cmd = [c.replace("{pty}", path) for c in cmd]
    state = dict(CENTRE)
    lock = threading.Lock()
    stop = threading.Event()
    period = 0.011 if a.resolution == 2048 else 0.022

    def send():
        while not stop.is_set():
            with lock:
                f = frame(state, a.resolution)
            try:
                os.write(master, f)
            except OSError:
                return
            time.sleep(period)

    sender = threading.Thread(target=send, daemon=True)
    sender.start()
    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + a.timeout

    def confirm():
        time.sleep(0.3)  # a few frames at the current position first
        proc.stdin.write("\n")
        proc.stdin.flush()

    for line in proc.stderr:
        sys.stderr.write(line)
        if time.time() > deadline:
            proc.kill()
            break
        if "step 1/2" in line:
            confirm()
        elif "step 2/2" in line:
            steps = 40
            for i in range(steps + 1):  # end to end and back, about 1.6 s
                x = i / steps
                with lock:
                    for cid, (lo, hi) in SWEEP_ENDS.items():
                        t = 2 * x if x <= 0.5 else 2 - 2 * x
                        state[cid] = round(lo + (hi - lo) * t) if cid != 4 else (hi if 0.25 < x < 0.75 else lo)
                # Each end held for a fifth of a second: a 25 ms step may see
                # no frame sent when the machine is loaded (the sender thread
                # then missed the top of the sweep: max 1588 for 1650).
                time.sleep(0.2 if i in (0, steps // 2, steps) else 0.025)
            with lock:
                state.update(CENTRE)
            confirm()
    code = proc.wait()
    stop.set()
    os.close(master)
    return code


if __name__ == "__main__":
    sys.exit(main())
