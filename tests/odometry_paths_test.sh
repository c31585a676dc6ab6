#!/usr/bin/env bash
# `balancebot odometry` replayed over synthetic telemetry logs whose paths are
# derived by hand (issue 16): each log is 1 s standing still (disarmed, the yaw
# gyro reading only its bias) then a motion of constant wheel speeds, and the
# final pose of every model (arc, icr, gyro) must be the closed-form one:
#  - straight: both wheels n counts a tick: x = T r 2 pi n / N, y = psi = 0;
#  - spin in place: -n / +n: x = y = 0, psi = T 2 r (2 pi n / N) / b (counter-clockwise);
#  - circle: n_L < n_R: radius R = ds / dpsi, heading Psi = T dpsi,
#    x = R sin Psi, y = R (1 - cos Psi) (left turn);
#  - clockwise circle: n_L > n_R mirrors it (y < 0, Psi < 0);
#  - lean without rolling: the body pitches forward by 2 pi / N a tick while the
#    encoders (wheel relative to body) count -1 a tick: the wheel stands still on
#    the ground, x = 0 (without the pitch correction it would be -T r 2 pi / N).
# The gyro reads bias + the true yaw rate; the replay must estimate the bias
# from the still second and remove it.
set -uo pipefail
BIN=${1:?usage: odometry_paths_test.sh path/to/balancebot}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
python3 - "$BIN" "$TMP" config/seed.yaml <<'PY'
import json, math, re, subprocess, sys

binary, tmp, seed = sys.argv[1], sys.argv[2], open(sys.argv[3]).read()

def seed_value(key):
    m = re.search(r"^  " + key + r":\s*([-0-9.eE+]+)", seed, re.M)
    return float(m.group(1))

r = seed_value("wheel_radius_m")
b = seed_value("baseline_m")
N = seed_value("encoder_counts_per_rev")
dt = 0.01
bias = 0.013
fails = []

def run(name, nl, nr, ticks, pitch_counts=0):
    """Writes the log, replays it, returns (json, expected pose)."""
    sl = r * 2 * math.pi * nl / N
    sr = r * 2 * math.pi * nr / N
    dpsi = (sr - sl) / b
    rows = []
    t = 0.0
    for k in range(101):  # 0 .. 1 s still
        rows.append((t, 0, 0, 0.0, bias, 0.0, 0))
        t += dt
    el = er = 0
    theta = 0.0
    for k in range(ticks):
        el += nl
        er += nr
        theta += pitch_counts * 2 * math.pi / N
        rows.append((t, el, er, 0.0, bias + dpsi / dt, theta, 1))
        t += dt
    path = f"{tmp}/{name}.csv"
    with open(path, "w") as f:
        f.write("t,enc_left,enc_right,gyro_x,gyro_z,theta,armed\n")
        for row in rows:
            f.write(",".join(repr(v) for v in row) + "\n")
    out = subprocess.run([binary, "odometry", "--input", path, "--json"], capture_output=True, text=True)
    if out.returncode != 0:
        fails.append(f"{name}: exit {out.returncode}: {out.stderr}")
        return None, None
    # Hand-derived final pose.
    ds = 0.5 * (sl + sr) + r * pitch_counts * 2 * math.pi / N  # pitch correction: r dtheta on both wheels
    psi = ticks * dpsi
    if abs(dpsi) < 1e-12:
        want = (ticks * ds, 0.0, 0.0)
    else:
        R = ds / dpsi
        want = (R * math.sin(psi), R * (1 - math.cos(psi)), psi)
    return json.loads(out.stdout), want

cases = [
    ("straight", 8, 8, 200, 0),
    ("spin", -5, 5, 300, 0),
    ("circle_ccw", 6, 10, 400, 0),
    ("circle_cw", 10, 6, 400, 0),
    ("lean", -1, -1, 20, 1),
]
for name, nl, nr, ticks, pitch in cases:
    j, want = run(name, nl, nr, ticks, pitch)
    if j is None:
        continue
    if abs(j["gyro_bias_radps"] - bias) > 1e-12:
        fails.append(f"{name}: gyro bias {j['gyro_bias_radps']} (the still second reads {bias})")
    for model in ["arc", "icr", "gyro"]:
        got = j["models"][model]["final"]
        g = (got["x_m"], got["y_m"], got["psi_rad"])
        # Every model is exact for a constant curvature; round-off only (the gyro
        # model integrates the logged rate, written with 17 significant digits).
        tol = (1e-9, 1e-9, 1e-9)
        for axis, gv, wv, tl in zip(("x", "y", "psi"), g, want, tol):
            if abs(gv - wv) > tl + 1e-9 * abs(wv):
                fails.append(f"{name} {model} {axis}: {gv!r}, hand-derived {wv!r}")
    if name == "lean":
        naive = -ticks * r * 2 * math.pi / N
        if abs(want[0]) > 1e-12 or abs(naive) < 1e-3:
            fails.append("lean case is not discriminating")
if fails:
    print("FAIL: odometry replay against hand-derived paths:")
    for f in fails:
        print("  " + f)
    sys.exit(1)
print("odometry replay matches the hand-derived paths (%d cases x 3 models)" % len(cases))
PY
