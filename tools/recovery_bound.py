#!/usr/bin/env python3
"""How far from upright the robot can still be brought back: the recovery bounds.

An independent check of the recovery limits in docs/robustness.md: the planar
model of docs/model.md written out again here (not the C++ code), integrated
with RK4 at 1 ms, for the robot and motors of a configuration file.

The model: body pitch theta (+ leaning forward), wheel angle phi in the world
frame (+ rolling forward), axle position x. Each motor's rotor (armature and
gears, reflected to the wheel shaft, J_r = motors.<side>.inertia_kgm2 -
robot.wheel_inertia_kgm2) turns at theta_dot + G (phi_dot - theta_dot), so its
kinetic energy is 1/2 J_r (phi_dot - kappa theta_dot)^2 with kappa = 1 - 1/G
(G = robot.gear_ratio; G = 1 puts all of the inertia on the absolute wheel
angle, the model before the rotor was placed). Each motor's electrical torque
(tau_s/V_nom) u V - (tau_s/omega_NL - b) w, w = phi_dot - theta_dot, is
clipped to +-K I_lim (sim.drive.current_limit_a; 0 = off), then the viscous
b w and the Coulomb friction (sim.drive.coulomb_friction_nm) are taken off.
The tyres roll while the ground's forward force F stays within mu N
(sim.ground.friction_coefficient; 0 = pure rolling); beyond, they slide with
F = -mu N sign(slip speed) until the slip speed returns to 0 and rolling
needs no more than mu N again.

Prints:
  static      the tilt at which the stall torque of both motors equals the
              gravity torque m_b g L sin(theta) (no help from accelerating);
  instant     the tilt at which full duty at rest still gives a righting
              pitch acceleration (the wheels' acceleration helps; back-EMF
              plays no part at rest);
  from-rest   the largest tilt from which full duty, held, brings the body
              through upright (back-EMF included: as the wheels speed up the
              torque falls);
  region      the same for a body released turning at theta_dot0 (positive:
              falling further forward), over a grid of theta_dot0, and the
              boundary's linear fit theta0_max ~ A - B theta_dot0 near 0.
With --search, for a tilt just past the bound (from rest, and at a few points
of the region), a search over duty sequences (piecewise constant, 20 ms
pieces, coordinate descent from full duty and from random starts): the
smallest |theta| any sequence found reaches. If it stays far from 0, no duty
sequence recovers from there either: full duty from the start is the best one
can do, as the righting acceleration falls with every unit of torque not given
now (see docs/robustness.md).

The keys robot.wheel_inertia_kgm2 (default 0.5 (m_w/2) r^2, a uniform disc),
robot.gear_ratio (20.4), sim.drive.current_limit_a (3.2 A) and
sim.ground.friction_coefficient (0.8) take these defaults where a
configuration has none.
"""
import argparse
import json
import math
import random
import sys

import yaml

GROUND = 1.45       # rad: the body lies on the ground (sim.ground_contact_angle_rad)
STEP_S = 0.001      # RK4 step
HORIZON_S = 1.0     # a body neither through upright nor on the ground by then is not recovered
COULOMB_SMOOTH = 0.05  # rad/s: tanh smoothing of the Coulomb friction (as the 3-D plant)

DEFAULT_GEAR_RATIO = 20.4
DEFAULT_CURRENT_LIMIT_A = 3.2
DEFAULT_FRICTION_COEFFICIENT = 0.8


def _get(cfg, dotted, default):
    node = cfg
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node or node[part] is None:
            return default
        node = node[part]
    return float(node)


class Model:
    """The planar model of one configuration, with its switches."""

    def __init__(self, cfg, gear_ratio=None, battery_v=None, current_limit=None, mu=None):
        rb = cfg["robot"]
        self.r = float(rb["wheel_radius_m"])
        self.m_b = float(rb["body_mass_kg"])
        self.m_w = float(rb["wheel_mass_kg"])
        self.L = float(rb["com_height_m"])
        self.I_b = float(rb["body_pitch_inertia_kgm2"])
        self.g = float(rb["gravity_mps2"])
        self.J_w = _get(cfg, "robot.wheel_inertia_kgm2", 0.5 * (self.m_w / 2.0) * self.r ** 2)
        if self.J_w < 0.0:
            raise ValueError(f"robot.wheel_inertia_kgm2 {self.J_w}: must be >= 0")
        self.G = float(gear_ratio) if gear_ratio is not None else _get(cfg, "robot.gear_ratio", DEFAULT_GEAR_RATIO)
        if not self.G >= 1.0:
            raise ValueError(f"gear ratio {self.G}: must be at least 1")
        self.kappa = 1.0 - 1.0 / self.G
        self.motors = []
        for side in ("left", "right"):
            m = cfg["motors"][side]
            J_r = float(m["inertia_kgm2"]) - self.J_w
            if J_r < 0.0:
                raise ValueError(f"motors.{side}.inertia_kgm2 {m['inertia_kgm2']} is less than "
                                 f"robot.wheel_inertia_kgm2 {self.J_w}: no inertia left for the rotor")
            tau_s, w_nl, b = float(m["stall_torque_nm"]), float(m["no_load_speed_radps"]), float(m["friction_nms_per_rad"])
            self.motors.append({
                "side": side,
                "gain": tau_s / float(m["nominal_voltage_v"]),   # N m per (duty x volt)
                "damp_e": tau_s / w_nl - b,                        # back-EMF part of tau_s/omega_NL
                "b": b,
                "K": float(m["torque_constant_nm_per_a"]),
                "v_nom": float(m["nominal_voltage_v"]),
                "J_r": J_r,
            })
        self.v_nom = 0.5 * sum(m["v_nom"] for m in self.motors)
        self.V = float(battery_v) if battery_v is not None else self.v_nom
        self.i_lim = float(current_limit) if current_limit is not None else _get(cfg, "sim.drive.current_limit_a", DEFAULT_CURRENT_LIMIT_A)
        self.mu = float(mu) if mu is not None else _get(cfg, "sim.ground.friction_coefficient", DEFAULT_FRICTION_COEFFICIENT)
        self.tau_c = _get(cfg, "sim.drive.coulomb_friction_nm", 0.0)
        if self.i_lim < 0 or self.mu < 0 or self.tau_c < 0:
            raise ValueError("current limit, friction coefficient and Coulomb friction must be >= 0")
        # Lumped coefficients.
        self.J_W = 2.0 * self.J_w
        self.J_R = sum(m["J_r"] for m in self.motors)
        self.m = self.m_w + self.m_b
        self.a = self.J_W + self.J_R + self.m * self.r ** 2
        self.c = self.m_b * self.r * self.L
        self.d = self.I_b + self.m_b * self.L ** 2
        self.kJ = self.kappa * self.J_R                  # off-diagonal rotor term
        self.d_eff = self.d + self.kappa ** 2 * self.J_R  # pitch inertia with the rotor
        self.mgl = self.m_b * self.g * self.L
        self.mbL = self.m_b * self.L
        self.J = self.J_W + self.J_R                      # about the axle, sliding
        self.slip = self.mu > 0.0
        self.min_normal = math.inf            # along the current run
        self.min_normal_recovering = math.inf  # along the runs of full duty held that recover
        for m in self.motors:
            m["tau0_per_u"] = m["gain"] * self.V
            m["clip"] = m["K"] * self.i_lim if self.i_lim > 0 else math.inf

    # --- motors -----------------------------------------------------------
    def torque(self, u, w):
        """Both motors' torque on the wheels (N m) at duty u, wheel speed relative to the body w."""
        t = 0.0
        for m in self.motors:
            te = m["tau0_per_u"] * u - m["damp_e"] * w
            if te > m["clip"]:
                te = m["clip"]
            elif te < -m["clip"]:
                te = -m["clip"]
            t += te - m["b"] * w
        if self.tau_c > 0.0:
            t -= 2.0 * self.tau_c * math.tanh(w / COULOMB_SMOOTH)
        return t

    def stall_torque(self):
        """Both motors' torque at rest and full duty (current limit applied)."""
        return sum(min(m["tau0_per_u"], m["clip"]) for m in self.motors)

    # --- dynamics ---------------------------------------------------------
    def rolling(self, th, thd, phd, u):
        """Rolling: (theta_dd, phi_dd, F needed, N)."""
        tau = self.torque(u, phd - thd)
        ct, st = math.cos(th), math.sin(th)
        m12 = self.c * ct - self.kJ
        det = self.a * self.d_eff - m12 * m12
        r1 = tau + self.c * st * thd * thd
        r2 = -tau + self.mgl * st
        phdd = (self.d_eff * r1 - m12 * r2) / det
        thdd = (self.a * r2 - m12 * r1) / det
        F = self.m * self.r * phdd + self.mbL * (ct * thdd - st * thd * thd)
        N = self.m * self.g - self.mbL * (thdd * st + thd * thd * ct)
        return thdd, phdd, F, N

    def sliding(self, th, thd, phd, u, sigma):
        """Sliding with the ground's force F = sigma mu N: (theta_dd, phi_dd, x_dd, N)."""
        tau = self.torque(u, phd - thd)
        ct, st = math.cos(th), math.sin(th)
        smu = sigma * self.mu
        # F = F0 - f1 theta_dd, from N = m g - m_b L (theta_dd sin + theta_d^2 cos).
        F0 = smu * (self.m * self.g - self.mbL * thd * thd * ct)
        f1 = smu * self.mbL * st
        # Rows x, phi, theta on [x_dd, phi_dd, theta_dd].
        A = [[self.m, 0.0, self.mbL * ct + f1],
             [0.0, self.J, -self.kJ - self.r * f1],
             [self.mbL * ct, -self.kJ, self.d_eff]]
        rhs = [F0 + self.mbL * st * thd * thd, tau - self.r * F0, -tau + self.mgl * st]
        xdd, phdd, thdd = solve3(A, rhs)
        N = self.m * self.g - self.mbL * (thdd * st + thd * thd * ct)
        return thdd, phdd, xdd, N

    def deriv(self, s, u, mode):
        th, thd, _, phd, _, xd = s
        if mode == 0:
            thdd, phdd, _, N = self.rolling(th, thd, phd, u)
            out = (thd, thdd, phd, phdd, self.r * phd, self.r * phdd)
        else:
            thdd, phdd, xdd, N = self.sliding(th, thd, phd, u, mode)
            out = (thd, thdd, phd, phdd, xd, xdd)
        if N < self.min_normal:
            self.min_normal = N
        return out

    def rk4(self, s, u, h, mode):
        k1 = self.deriv(s, u, mode)
        k2 = self.deriv(tuple(s[i] + 0.5 * h * k1[i] for i in range(6)), u, mode)
        k3 = self.deriv(tuple(s[i] + 0.5 * h * k2[i] for i in range(6)), u, mode)
        k4 = self.deriv(tuple(s[i] + h * k3[i] for i in range(6)), u, mode)
        return tuple(s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) for i in range(6))

    def excess(self, s, u):
        """How far rolling's force is past the friction limit (> 0: the tyres slide), and its sign."""
        _, _, F, N = self.rolling(s[0], s[1], s[3], u)
        return abs(F) - self.mu * max(N, 0.0), (1 if F > 0 else -1)

    def slip_speed(self, s):
        return s[5] - self.r * s[3]

    def stick(self, s):
        """The ground's impulse that makes the slip speed 0 (plastic contact)."""
        ct = math.cos(s[0])
        A = [[self.m, 0.0, self.mbL * ct], [0.0, self.J, -self.kJ], [self.mbL * ct, -self.kJ, self.d_eff]]
        q = solve3(A, [1.0, -self.r, 0.0])            # M^-1 w, w = (1, -r, 0) on (x, phi, theta)
        P = -self.slip_speed(s) / (q[0] - self.r * q[1])
        return (s[0], s[1] + P * q[2], s[2], s[3] + P * q[1], s[4], s[5] + P * q[0])

    def step(self, s, mode, u, h, depth=0):
        """One step of length h of the hybrid (rolling 0 / sliding +-1) system; the mode switches inside
        a step are located by bisection."""
        if not self.slip:
            return self.rk4(s, u, h, 0), 0
        if mode == 0:
            e, sign = self.excess(s, u)
            if e > 0.0:
                mode = sign
        new = self.rk4(s, u, h, mode)
        if mode == 0:
            e, _ = self.excess(new, u)
            if e <= 0.0:
                return new, 0
            if depth >= 3:
                return new, self.excess(new, u)[1]
            f = self._bisect_fraction(lambda f: self.excess(self.rk4(s, u, f * h, 0), u)[0] > 0.0)
            mid = self.rk4(s, u, f * h, 0)
            return self.step(mid, self.excess(mid, u)[1], u, (1.0 - f) * h, depth + 1)
        # Sliding with F = mode mu N: the slip speed has the sign of -mode while it lasts.
        if mode * self.slip_speed(new) < 0.0:
            return new, mode
        if depth >= 3:
            return self.stick(new), 0
        f = self._bisect_fraction(lambda f: mode * self.slip_speed(self.rk4(s, u, f * h, mode)) >= 0.0)
        mid = self.stick(self.rk4(s, u, f * h, mode))
        return self.step(mid, 0, u, (1.0 - f) * h, depth + 1)

    @staticmethod
    def _bisect_fraction(crossed, iters=14):
        lo, hi = 0.0, 1.0
        for _ in range(iters):
            mid = 0.5 * (lo + hi)
            if crossed(mid):
                hi = mid
            else:
                lo = mid
        return hi

    # --- derived numbers --------------------------------------------------
    def linear(self):
        """Linearisation about upright, rolling, state [theta, theta_dot, phi, phi_dot], input duty u."""
        m12 = self.c - self.kJ
        det = self.a * self.d_eff - m12 * m12
        gain = sum(m["tau0_per_u"] for m in self.motors)
        beta = sum(m["damp_e"] + m["b"] for m in self.motors)
        A = [[0.0, 1.0, 0.0, 0.0],
             [self.a * self.mgl / det, -(self.a + m12) * beta / det, 0.0, (self.a + m12) * beta / det],
             [0.0, 0.0, 0.0, 1.0],
             [-m12 * self.mgl / det, (self.d_eff + m12) * beta / det, 0.0, -(self.d_eff + m12) * beta / det]]
        B = [0.0, -(self.a + m12) * gain / det, 0.0, (self.d_eff + m12) * gain / det]
        return A, B

    def describe(self):
        A, B = self.linear()
        return {
            "gear_ratio": self.G if math.isfinite(self.G) else "inf",
            "kappa": self.kappa,
            "wheel_inertia_kgm2": self.J_w,
            "rotor_inertia_kgm2": {m["side"]: m["J_r"] for m in self.motors},
            "J_W_kgm2": self.J_W,
            "J_R_kgm2": self.J_R,
            "a_kgm2": self.a,
            "c_kgm2": self.c,
            "d_kgm2": self.d,
            "m12_upright_kgm2": self.c - self.kJ,
            "m22_kgm2": self.d_eff,
            "mgl_nm": self.mgl,
            "battery_v": self.V,
            "stall_torque_nm": self.stall_torque(),
            "damping_nms_per_rad": sum(m["damp_e"] + m["b"] for m in self.motors),
            "current_limit_a": self.i_lim,
            "current_limit": self.i_lim > 0.0,
            "friction_coefficient": self.mu,
            "slip": self.slip,
            "coulomb_friction_nm": self.tau_c,
            "step_s": STEP_S,
            "horizon_s": HORIZON_S,
            "ground_angle_rad": GROUND,
            "linear": {"A": A, "B": B},
        }


def solve3(A, b):
    """3 x 3 linear solve (Cramer's rule)."""
    (a11, a12, a13), (a21, a22, a23), (a31, a32, a33) = A
    c11 = a22 * a33 - a23 * a32
    c12 = a23 * a31 - a21 * a33
    c13 = a21 * a32 - a22 * a31
    det = a11 * c11 + a12 * c12 + a13 * c13
    b1, b2, b3 = b
    x1 = (b1 * c11 + a12 * (a23 * b3 - b2 * a33) + a13 * (b2 * a32 - a22 * b3)) / det
    x2 = (a11 * (b2 * a33 - a23 * b3) + b1 * c12 + a13 * (a21 * b3 - b2 * a31)) / det
    x3 = (a11 * (a22 * b3 - b2 * a32) + a12 * (b2 * a31 - a21 * b3) + b1 * c13) / det
    return x1, x2, x3


def smallest_theta(k, th0, duties, thd0=0.0, piece_s=0.02, h=STEP_S, horizon_s=HORIZON_S):
    """Smallest theta reached (0 if it passes upright) under the duty pieces (the last held),
    released at theta0 turning at theta_dot0, the wheels at rest on the ground."""
    s = (th0, thd0, 0.0, 0.0, 0.0, 0.0)
    mode = 0
    k.min_normal = math.inf
    lo = th0
    steps = int(round(horizon_s / h))
    per = int(round(piece_s / h))
    for i in range(steps):
        u = duties[min(i // per, len(duties) - 1)]
        s, mode = k.step(s, mode, u, h)
        lo = min(lo, s[0])
        if s[0] <= 0.0:
            return 0.0
        if s[0] >= GROUND:
            break
    return lo


def recovers(k, th0, thd0=0.0):
    ok = smallest_theta(k, th0, [1.0], thd0) == 0.0
    if ok:
        k.min_normal_recovering = min(k.min_normal_recovering, k.min_normal)
    return ok


def bisect(pred, lo, hi, tol=1e-4):
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if pred(mid):
            lo = mid
        else:
            hi = mid
    return lo


def theta0_max(k, thd0):
    """Largest theta0 in [0, GROUND] from which full duty held recovers (GROUND: capped)."""
    if recovers(k, GROUND, thd0):
        return GROUND, True
    return bisect(lambda th: recovers(k, th, thd0), 0.0, GROUND, 1e-3), False


def pitch_accel_at_rest(k, th):
    """theta_dd at rest under full duty, from the hybrid's contact law."""
    thdd, _, F, N = k.rolling(th, 0.0, 0.0, 1.0)
    if k.slip and abs(F) > k.mu * max(N, 0.0):
        thdd = k.sliding(th, 0.0, 0.0, 1.0, 1 if F > 0 else -1)[0]
    return thdd


def search(k, th0, thd0, rng):
    n = 30
    best = GROUND
    levels = [-1.0, -0.5, 0.0, 0.5, 1.0]
    for start in range(4):
        u = [1.0] * n if start == 0 else [rng.choice(levels) for _ in range(n)]
        cur = smallest_theta(k, th0, u, thd0)
        for _ in range(3):
            for i in range(n):
                for v in levels:
                    if v == u[i]:
                        continue
                    trial = u[:i] + [v] + u[i + 1:]
                    val = smallest_theta(k, th0, trial, thd0)
                    if val < cur:
                        u, cur = trial, val
        best = min(best, cur)
    return best, smallest_theta(k, th0, [1.0], thd0)


def grid(spec):
    try:
        lo, hi, step = (float(v) for v in spec.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{spec}: expected LO:HI:STEP")
    if step <= 0 or hi < lo:
        raise argparse.ArgumentTypeError(f"{spec}: expected LO <= HI and STEP > 0")
    n = int(math.floor((hi - lo) / step + 1e-9))
    return [round(lo + i * step, 10) for i in range(n + 1)]


def linear_fit(points, half_width):
    pts = [(p["theta_dot0"], p["theta0_max"]) for p in points if abs(p["theta_dot0"]) <= half_width + 1e-9 and not p["capped"]]
    if len(pts) < 2:
        return None
    n = len(pts)
    mx = sum(x for x, _ in pts) / n
    my = sum(y for _, y in pts) / n
    sxx = sum((x - mx) ** 2 for x, _ in pts)
    if sxx == 0.0:
        return None
    slope = sum((x - mx) * (y - my) for x, y in pts) / sxx
    A = my - slope * mx
    resid = max(abs(y - (A + slope * x)) for x, y in pts)
    return {"A_rad": A, "B_s": -slope, "half_width_radps": half_width, "points": n, "max_residual_rad": resid}


def main(argv):
    p = argparse.ArgumentParser(
        prog="tools/recovery_bound.py",
        description="The recovery bounds of the planar model (docs/model.md) for a configuration: "
                    "static, instant and from-rest tilt, and the region of attraction in (theta0, theta_dot0) "
                    "under full righting duty held.",
        epilog="Keys a configuration lacks take the defaults robot.wheel_inertia_kgm2 = 0.5 (m_w/2) r^2, "
               f"robot.gear_ratio = {DEFAULT_GEAR_RATIO}, sim.drive.current_limit_a = {DEFAULT_CURRENT_LIMIT_A}, "
               f"sim.ground.friction_coefficient = {DEFAULT_FRICTION_COEFFICIENT}. "
               "--gear-ratio 1 --no-current-limit --no-slip is the model before the rotor, the current limit "
               "and tyre slip were added.")
    p.add_argument("config", nargs="?", default="config/seed.yaml", help="robot configuration (default config/seed.yaml)")
    p.add_argument("--gear-ratio", type=float, metavar="G",
                   help="gear ratio G >= 1 (kappa = 1 - 1/G; 1: all inertia on the wheel angle; inf: the large-ratio limit)")
    p.add_argument("--battery", type=float, metavar="V", help="battery voltage (default: the motors' nominal voltage)")
    p.add_argument("--no-current-limit", action="store_true", help="no current limit (sim.drive.current_limit_a = 0)")
    p.add_argument("--current-limit", type=float, metavar="A", help="current limit per motor [A] (0 = off)")
    p.add_argument("--no-slip", action="store_true", help="pure rolling (sim.ground.friction_coefficient = 0)")
    p.add_argument("--mu", type=float, metavar="MU", help="tyre friction coefficient (0 = pure rolling)")
    p.add_argument("--rates", type=grid, default=grid("-3:3:0.5"), metavar="LO:HI:STEP",
                   help="theta_dot0 grid of the region [rad/s] (default -3:3:0.5)")
    p.add_argument("--no-region", action="store_true", help="static, instant and from-rest only")
    p.add_argument("--fit-width", type=float, default=1.0, metavar="W",
                   help="the linear fit uses the grid points with |theta_dot0| <= W [rad/s] (default 1)")
    p.add_argument("--search", action="store_true",
                   help="search duty sequences just past the bound: from rest and at theta_dot0 = -2, 0, 2 of the grid")
    p.add_argument("--json", metavar="FILE", help="write the numbers and the model used as JSON")
    # "--rates -3:3:1": a grid starting below 0 is the option's value, not an option.
    joined, i = [], 0
    while i < len(argv):
        if argv[i] == "--rates" and i + 1 < len(argv):
            joined.append("--rates=" + argv[i + 1])
            i += 2
        else:
            joined.append(argv[i])
            i += 1
    args = p.parse_args(joined)

    with open(args.config) as f:
        cfg = yaml.safe_load(f)
    i_lim = 0.0 if args.no_current_limit else args.current_limit
    mu = 0.0 if args.no_slip else args.mu
    try:
        k = Model(cfg, gear_ratio=args.gear_ratio, battery_v=args.battery, current_limit=i_lim, mu=mu)
    except (KeyError, ValueError) as e:
        print(f"recovery_bound: {args.config}: {e}", file=sys.stderr)
        return 2

    static = math.asin(min(1.0, k.stall_torque() / k.mgl))
    instant = bisect(lambda th: pitch_accel_at_rest(k, th) < 0.0, 0.0, math.pi / 2)
    from_rest = bisect(lambda th: recovers(k, th), 0.0, GROUND, 1e-3)
    g_text = f"{k.G:g}" if math.isfinite(k.G) else "inf"
    print(f"model: gear ratio {g_text} (kappa {k.kappa:.4f}, rotors {k.J_R:.4g} kg m^2), battery {k.V:g} V, "
          f"current limit {f'{k.i_lim:g} A' if k.i_lim > 0 else 'off'}, "
          f"tyre slip {f'mu {k.mu:g}' if k.slip else 'off'}")
    print(f"static {static:.3f} rad")
    print(f"instant {instant:.3f} rad")
    print(f"from-rest {from_rest:.3f} rad")
    out = {"static": static, "instant": instant, "from_rest": from_rest}

    region = []
    if not args.no_region:
        print("region (full righting duty held):")
        print("| theta_dot0 [rad/s] | theta0_max [rad] |")
        print("|---|---|")
        for thd0 in args.rates:
            th, capped = theta0_max(k, thd0)
            region.append({"theta_dot0": thd0, "theta0_max": th, "capped": capped})
            print(f"| {thd0:g} | {'>= ' if capped else ''}{th:.3f} |")
        out["region"] = region
        fit = linear_fit(region, args.fit_width)
        out["fit"] = fit
        if fit:
            print(f"fit over |theta_dot0| <= {args.fit_width:g} rad/s: theta0_max ~ {fit['A_rad']:.3f} rad "
                  f"- {fit['B_s']:.4f} s x theta_dot0 (largest residual {fit['max_residual_rad']:.3f} rad)")

    if args.search:
        rng = random.Random(1)
        results = []
        points = [(0.0, from_rest)] + [(q["theta_dot0"], q["theta0_max"]) for q in region
                                       if q["theta_dot0"] in (-2.0, 2.0) and not q["capped"]]
        for thd0, bound in points:
            th0 = round(bound + 0.05, 2)
            if th0 >= GROUND:
                continue
            best, held = search(k, th0, thd0, rng)
            results.append({"theta_dot0": thd0, "theta0": th0, "smallest_theta": best, "full_duty_held": held})
            at = f" turning at {thd0:g} rad/s" if thd0 else ""
            print(f"search at {th0:.2f} rad{at}: smallest theta reached {best:.3f} rad (full duty held: {held:.3f} rad)")
        out["search"] = results

    out["min_normal_force_n"] = k.min_normal_recovering
    if k.min_normal_recovering < 0.0:
        print(f"note: on a recovery the normal force fell to {k.min_normal_recovering:.3f} N "
              "(the wheels would leave the ground, which the model does not follow)")
    out["model"] = k.describe()
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)
            f.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
