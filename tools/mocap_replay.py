#!/usr/bin/env python3
"""Replay a recorded motion-capture pose stream as the ROB 550 OptiTrack relay
sends it: 40-byte XBee frames (0x81 0xA1, the 36-byte xbee_packet_t payload,
Fletcher-16 checksum), paced by the recording's time stamps.

Input: a CSV with the header
    time_us,x,y,z,qx,qy,qz,qw,tracking_valid
(the relay's field order and axes: NED, metres, unit quaternion), or a raw
capture of concatenated frames (--raw).

Targets (one):
    --udp HOST:PORT   one frame per datagram
    --serial DEVICE   a serial device, raw 8N1 at --baud
    --pty             a new pseudo-terminal; its path is printed as "pty: PATH"

Python 3 standard library only. See docs/live.md, "Replaying a recording".
"""
import argparse
import csv
import os
import socket
import struct
import sys
import termios
import time
import tty

FIELDS = ["time_us", "x", "y", "z", "qx", "qy", "qz", "qw", "tracking_valid"]
BAUDS = {9600: termios.B9600, 19200: termios.B19200, 38400: termios.B38400, 57600: termios.B57600,
         115200: termios.B115200, 230400: termios.B230400}


def checksum(payload):
    ck0 = ck1 = 0
    for b in payload:
        ck0 = (ck0 + b) & 0xFF
        ck1 = (ck1 + ck0) & 0xFF
    return bytes([ck0, ck1])


def encode(time_us, x, y, z, qx, qy, qz, qw, valid):
    payload = struct.pack("<I7fI", time_us, x, y, z, qx, qy, qz, qw, valid)
    return b"\x81\xa1" + payload + checksum(payload)


def read_csv(path):
    frames = []
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = [k for k in FIELDS if k not in (reader.fieldnames or [])]
        if missing:
            sys.exit(f"{path}: missing column(s) {', '.join(missing)} (header must be {','.join(FIELDS)})")
        for line, row in enumerate(reader, start=2):
            try:
                t = int(row["time_us"])
                vals = [float(row[k]) for k in FIELDS[1:8]]
                valid = int(row["tracking_valid"])
            except (TypeError, ValueError) as e:
                sys.exit(f"{path}:{line}: {e}")
            if not 0 <= t < 2**32 or valid not in (0, 1):
                sys.exit(f"{path}:{line}: time_us must be in [0, 2^32) and tracking_valid 0 or 1")
            frames.append((t, encode(t, *vals, valid)))
    if not frames:
        sys.exit(f"{path}: no rows")
    return frames


def read_raw(path):
    data = open(path, "rb").read()
    if len(data) % 40:
        sys.exit(f"{path}: {len(data)} bytes is not a whole number of 40-byte frames")
    frames = []
    for i in range(0, len(data), 40):
        frame = data[i:i + 40]
        if frame[:2] != b"\x81\xa1" or checksum(frame[2:38]) != frame[38:]:
            sys.exit(f"{path}: frame {i // 40} is not a valid relay frame")
        frames.append((struct.unpack_from("<I", frame, 2)[0], frame))
    return frames


def open_serial(fd, baud):
    tty.setraw(fd)
    attrs = termios.tcgetattr(fd)
    attrs[4] = attrs[5] = BAUDS[baud]
    termios.tcsetattr(fd, termios.TCSANOW, attrs)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file")
    ap.add_argument("--raw", action="store_true", help="FILE is concatenated 40-byte frames, not CSV")
    target = ap.add_mutually_exclusive_group(required=True)
    target.add_argument("--udp", metavar="HOST:PORT")
    target.add_argument("--serial", metavar="DEVICE")
    target.add_argument("--pty", action="store_true")
    ap.add_argument("--baud", type=int, default=57600, choices=sorted(BAUDS))
    ap.add_argument("--speed", type=float, default=1.0, help="playback speed factor (default 1)")
    ap.add_argument("--start-delay", type=float, default=0.0, help="seconds to wait before the first frame")
    ap.add_argument("--loop", type=int, default=1, help="play the recording this many times")
    ap.add_argument("--corrupt-every", type=int, default=0, metavar="N", help="flip a checksum bit in every Nth frame")
    ap.add_argument("--stall-after", type=float, default=None, metavar="S",
                    help="stop sending after S seconds, then keep the link open for --hold seconds")
    ap.add_argument("--hold", type=float, default=0.0, help="seconds to keep the target open after the last frame")
    args = ap.parse_args()
    if args.speed <= 0:
        ap.error("--speed must be > 0")

    frames = read_raw(args.file) if args.raw else read_csv(args.file)
    sock = fd = None
    if args.udp:
        host, _, port = args.udp.rpartition(":")
        if not host or not port.isdigit():
            ap.error("--udp needs HOST:PORT")
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        dest = (host, int(port))
        send = lambda b: sock.sendto(b, dest)
    else:
        if args.pty:
            fd, slave = os.openpty()
            open_serial(slave, args.baud)
            print(f"pty: {os.ttyname(slave)}", flush=True)
        else:
            fd = os.open(args.serial, os.O_RDWR | os.O_NOCTTY)
            open_serial(fd, args.baud)
        send = lambda b: os.write(fd, b)

    time.sleep(args.start_delay)
    sent = 0
    start = time.monotonic()
    for lap in range(args.loop):
        t0 = frames[0][0]
        lap_start = time.monotonic()
        for t_us, frame in frames:
            due = lap_start + (t_us - t0) / 1e6 / args.speed
            if args.stall_after is not None and due - start > args.stall_after:
                break
            delay = due - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            sent += 1
            if args.corrupt_every and sent % args.corrupt_every == 0:
                frame = frame[:38] + bytes([frame[38] ^ 0x01]) + frame[39:]
            send(frame)
        else:
            continue
        break
    print(f"sent {sent} frames in {time.monotonic() - start:.2f} s", file=sys.stderr, flush=True)
    time.sleep(args.hold)


if __name__ == "__main__":
    main()
