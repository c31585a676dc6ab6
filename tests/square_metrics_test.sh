#!/usr/bin/env bash
# The square's metrics recomputed from its own telemetry (issue 16): for a
# counter-clockwise and a clockwise run, every number of summary.json's `path`
# and `odometry.<model>` blocks (eq. 46-47 offsets, RMS and max cross-track
# distance, sample count, final pose, drift, end error) is recomputed here from
# telemetry.csv with an independent closest-point search against the square
# derived by hand: (0,0) (s,0) (s,+-s) (0,+-s) (0,0). The path samples are the rows
# that carry a travelled-distance reference (ref_d), i.e. from the start of the path on.
# Both controllers: the default (control.controller, the LQR) and the PID cascade.
set -uo pipefail
BIN=${1:?usage: square_metrics_test.sh path/to/balancebot}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail=0
for ctl in default pid; do
for dir in ccw cw; do
  opt=()
  [ "$ctl" = default ] || opt=(--controller "$ctl")
  "$BIN" sim --scenario square --side 0.4 --direction "$dir" "${opt[@]}" --out "$TMP/$ctl-$dir" > /dev/null || { echo "FAIL: square $ctl $dir"; exit 1; }
  python3 - "$TMP/$ctl-$dir" "$dir" <<'PY' || fail=1
import csv, json, math, sys

run, direction = sys.argv[1], sys.argv[2]
s = json.load(open(run + "/summary.json"))
rows = list(csv.DictReader(open(run + "/telemetry.csv")))
side = s["square"]["side_m"]
sign = 1.0 if direction == "ccw" else -1.0
corners = [(0.0, 0.0), (side, 0.0), (side, sign * side), (0.0, sign * side), (0.0, 0.0)]
fails = []

def num(r, k):
    v = r[k]
    return float(v) if v != "" else float("nan")

def closest(p):
    best = None
    for (ax, ay), (bx, by) in zip(corners, corners[1:]):
        ux, uy = bx - ax, by - ay
        t = max(0.0, min(1.0, ((p[0] - ax) * ux + (p[1] - ay) * uy) / (ux * ux + uy * uy)))
        q = (ax + t * ux, ay + t * uy)
        d = math.hypot(p[0] - q[0], p[1] - q[1])
        if best is None or d < best[0]:
            best = (d, q)
    return best

def path_metrics(points):
    sx = sy = s2 = mx = 0.0
    for p in points:
        d, q = closest(p)
        sx += p[0] - q[0]
        sy += p[1] - q[1]
        s2 += d * d
        mx = max(mx, d)
    n = len(points)
    return {"samples": n, "eq47_dx_m": sx / n, "eq47_dy_m": sy / n, "eq46_error_m": math.hypot(sx / n, sy / n),
            "rms_cross_track_m": math.sqrt(s2 / n), "max_cross_track_m": mx}

def wrap(a):
    a = math.fmod(a + math.pi, 2 * math.pi)
    if a <= 0:
        a += 2 * math.pi
    return a - math.pi

def close(name, got, want, tol=1e-9):
    if not (abs(got - want) <= tol * max(1.0, abs(want)) + 1e-12):
        fails.append(f"{name}: summary {got!r}, recomputed {want!r}")

def compare(name, got, want):
    for k, v in want.items():
        if k == "samples":
            if got[k] != v:
                fails.append(f"{name}.samples: summary {got[k]}, recomputed {v}")
        else:
            close(f"{name}.{k}", got[k], v)

path_rows = [r for r in rows if r["ref_d"] != ""]
if not path_rows or not s["square"]["completed"]:
    fails.append("no path rows or the square was not completed")
else:
    # The path rows are one contiguous block at the end of the run.
    first = rows.index(path_rows[0])
    if len(path_rows) != len(rows) - first:
        fails.append("rows with a path reference are not contiguous to the end")
    compare("path", s["path"], path_metrics([(num(r, "true_x"), num(r, "true_y")) for r in path_rows]))
    ft = s["final_truth"]
    truth = (ft["x"], ft["y"], ft["psi"])
    last = rows[-1]
    # The final truth is the plant after the last tick: within one tick's travel of the last row's.
    if math.hypot(truth[0] - num(last, "true_x"), truth[1] - num(last, "true_y")) > 0.01:
        fails.append(f"final truth {truth} far from the last row's")
    ee = s["end_error"]
    close("end_error.x_m", ee["x_m"], 0.0 - truth[0])
    close("end_error.y_m", ee["y_m"], 0.0 - truth[1])
    close("end_error.distance_m", ee["distance_m"], math.hypot(truth[0], truth[1]))
    close("end_error.heading_rad", ee["heading_rad"], wrap(0.0 - truth[2]))
    for model in ["arc", "icr", "gyro"]:
        m = s["odometry"][model]
        compare(f"odometry.{model}.path", m["path"],
                path_metrics([(num(r, f"odo_{model}_x"), num(r, f"odo_{model}_y")) for r in path_rows]))
        pose = (num(last, f"odo_{model}_x"), num(last, f"odo_{model}_y"), num(last, f"odo_{model}_psi"))
        fp = m["final_pose"]
        for k, v in zip(("x_m", "y_m", "psi_rad"), pose):
            close(f"odometry.{model}.final_pose.{k}", fp[k], v, 0.0)
        dr = m["drift"]
        close(f"odometry.{model}.drift.x_m", dr["x_m"], pose[0] - truth[0])
        close(f"odometry.{model}.drift.y_m", dr["y_m"], pose[1] - truth[1])
        close(f"odometry.{model}.drift.distance_m", dr["distance_m"], math.hypot(pose[0] - truth[0], pose[1] - truth[1]))
        close(f"odometry.{model}.drift.heading_rad", dr["heading_rad"], wrap(pose[2] - truth[2]))
        en = m["end_error"]
        close(f"odometry.{model}.end_error.x_m", en["x_m"], -pose[0])
        close(f"odometry.{model}.end_error.heading_rad", en["heading_rad"], wrap(-pose[2]))
    # The metrics are not trivially zero: the robot really went round the square. The PID cascade's
    # rms cross-track is 9 mm; the LQR (the default since the controllers were redesigned on the
    # corrected model) tracks the 0.4 m square at 1.0 mm rms (0.97 mm ccw, 1.01 mm cw) and 4 mm at most,
    # so for it the same (1 mm, 5 cm) band holds the largest cross-track distance instead.
    which = "max_cross_track_m" if s["controller"] == "lqr" else "rms_cross_track_m"
    if not (0.001 < s["path"][which] < 0.05):
        fails.append(f"{s['controller']}: {which} {s['path'][which]} outside (1 mm, 5 cm)")
    far = max(abs(num(r, "true_y")) for r in path_rows)
    if abs(far - side) > 0.1:
        fails.append(f"the run reached |y| = {far}, the square's side is {side}")
    ys = [num(r, "true_y") for r in path_rows]
    if sign * sum(ys) / len(ys) < 0.2 * side:
        fails.append(f"{direction}: the path lies on the wrong side of the x axis (mean y {sum(ys) / len(ys)})")
if fails:
    print(f"FAIL: square {direction} ({s['controller']}): metrics differ from their recomputation:")
    for f in fails:
        print("  " + f)
    sys.exit(1)
print(f"square {direction} ({s['controller']}): {len(path_rows)} path samples, every metric recomputed")
PY
done
done
exit $fail
