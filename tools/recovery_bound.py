#!/usr/bin/env python3
"""The largest tilt from which the robot can be brought back upright, from rest.

An independent check of the recovery limits in docs/robustness.md: the planar
model of docs/model.md written out again here (not the C++ code), integrated
with RK4 at 1 ms, for the robot and motors of a configuration file.

Prints three angles:
  static      the tilt at which the stall torque of both motors equals the
              gravity torque m_b g L sin(theta) (no help from accelerating);
  instant     the tilt at which full duty at rest still gives a righting
              pitch acceleration (the wheels' acceleration helps; back-EMF ignored);
  from-rest   the largest tilt from which full duty, held, brings the body
              through upright (back-EMF included: as the wheels speed up the
              torque falls, tau = tau_s (u V/V_nom - (phi_dot - theta_dot)/omega_NL)).
Then, for a tilt just above from-rest, a search over duty sequences
(piecewise constant, 20 ms pieces, coordinate descent from full duty and
from random starts): the smallest |theta| any sequence found reaches. If it
stays far from 0, no duty sequence recovers from there either: full duty
from the start is the best one can do, as the righting acceleration falls
with every unit of torque not given now (see docs/robustness.md).

usage: tools/recovery_bound.py [config/seed.yaml] [--search]
"""
import math
import random
import sys

import yaml


def coefficients(cfg):
    r = cfg["robot"]
    m = cfg["motors"]
    rad = r["wheel_radius_m"]
    k = {}
    k["a"] = m["left"]["inertia_kgm2"] + m["right"]["inertia_kgm2"] + (r["wheel_mass_kg"] + r["body_mass_kg"]) * rad * rad
    k["c"] = r["body_mass_kg"] * rad * r["com_height_m"]
    k["d"] = r["body_pitch_inertia_kgm2"] + r["body_mass_kg"] * r["com_height_m"] ** 2
    k["mgl"] = r["body_mass_kg"] * r["gravity_mps2"] * r["com_height_m"]
    k["stall"] = m["left"]["stall_torque_nm"] + m["right"]["stall_torque_nm"]
    k["damp"] = m["left"]["stall_torque_nm"] / m["left"]["no_load_speed_radps"] + m["right"]["stall_torque_nm"] / m["right"]["no_load_speed_radps"]
    return k


def deriv(k, x, u):
    th, thd, _, phd = x
    tau = k["stall"] * u - k["damp"] * (phd - thd)
    ct, st = math.cos(th), math.sin(th)
    m12 = k["c"] * ct
    det = k["a"] * k["d"] - m12 * m12
    r1 = tau + k["c"] * st * thd * thd
    r2 = -tau + k["mgl"] * st
    return (thd, (-m12 * r1 + k["a"] * r2) / det, phd, (k["d"] * r1 - m12 * r2) / det)


def rk4(k, x, u, h):
    k1 = deriv(k, x, u)
    k2 = deriv(k, [x[i] + h / 2 * k1[i] for i in range(4)], u)
    k3 = deriv(k, [x[i] + h / 2 * k2[i] for i in range(4)], u)
    k4 = deriv(k, [x[i] + h * k3[i] for i in range(4)], u)
    return [x[i] + h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]) for i in range(4)]


GROUND = 1.45


def smallest_theta(k, th0, duties, piece_s=0.02, h=0.001, horizon_s=1.0):
    """Smallest theta reached (0 if it passes upright) under the duty pieces (the last held)."""
    x = [th0, 0.0, 0.0, 0.0]
    lo = th0
    steps = int(round(horizon_s / h))
    per = int(round(piece_s / h))
    for i in range(steps):
        u = duties[min(i // per, len(duties) - 1)]
        x = rk4(k, x, u, h)
        lo = min(lo, x[0])
        if x[0] <= 0.0:
            return 0.0
        if x[0] >= GROUND:
            break
    return lo


def bisect(pred, lo, hi, tol=1e-4):
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if pred(mid):
            lo = mid
        else:
            hi = mid
    return lo


def main(argv):
    path = next((a for a in argv if not a.startswith("--")), "config/seed.yaml")
    with open(path) as f:
        cfg = yaml.safe_load(f)
    k = coefficients(cfg)
    static = math.asin(min(1.0, k["stall"] / k["mgl"]))
    # Instantaneous: theta_dd < 0 at rest under stall torque <=> stall (a + c cos) > a mgl sin.
    instant = bisect(lambda th: k["stall"] * (k["a"] + k["c"] * math.cos(th)) > k["a"] * k["mgl"] * math.sin(th), 0.0, math.pi / 2)
    from_rest = bisect(lambda th: smallest_theta(k, th, [1.0]) == 0.0, 0.0, GROUND, 1e-3)
    print(f"static {static:.3f} rad")
    print(f"instant {instant:.3f} rad")
    print(f"from-rest {from_rest:.3f} rad")
    if "--search" in argv:
        th0 = round(from_rest + 0.05, 2)
        n = 30
        rng = random.Random(1)
        best = GROUND
        levels = [-1.0, -0.5, 0.0, 0.5, 1.0]
        for start in range(4):
            u = [1.0] * n if start == 0 else [rng.choice(levels) for _ in range(n)]
            cur = smallest_theta(k, th0, u)
            for _ in range(3):
                for i in range(n):
                    for v in levels:
                        if v == u[i]:
                            continue
                        trial = u[:i] + [v] + u[i + 1:]
                        val = smallest_theta(k, th0, trial)
                        if val < cur:
                            u, cur = trial, val
            best = min(best, cur)
        print(f"search at {th0:.2f} rad: smallest theta reached {best:.3f} rad (full duty held: {smallest_theta(k, th0, [1.0]):.3f} rad)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
