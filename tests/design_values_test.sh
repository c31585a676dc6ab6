#!/usr/bin/env bash
# `balancebot design --json` checked by value (issue 16), against an independent
# source for every number:
#  - A, B, Ad, Bd, K and the closed-loop spectral radius: the scipy fixture
#    src/balancebot/control/testdata/design_fixtures.json (tools/fixtures/make_design_fixtures.py);
#  - Nbar: recomputed here from the fixture's Ad, Bd, K as the gain that makes
#    phi settle at its reference, 1 / (C (I - Ad + Bd K)^-1 Bd) with C = [0 0 1 0];
#  - the poles: each one a root of det(M - p I) (M = A open loop, Ad - Bd K closed loop),
#    their sum the trace and their product the determinant;
#  - G1 = theta/u and G2 = phi/theta: evaluated at test points against
#    C (sI - A)^-1 B from the fixture's A, B;
#  - D1, D2, D3: evaluated at test points against MATLAB's forward-Euler
#    pid(Kp, Ki, Kd, Tf, Ts) = Kp + Ki Ts/(z - 1) + Kd / (Tf + Ts/(z - 1)), with the
#    gains of config/seed.yaml.
# Plain python3 (no numpy): small complex Gaussian elimination below.
set -uo pipefail
BIN=${1:?usage: design_values_test.sh path/to/balancebot}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
"$BIN" design --json > "$TMP/design.json" || { echo "FAIL: design --json"; exit 1; }
python3 - "$TMP/design.json" src/balancebot/control/testdata/design_fixtures.json config/seed.yaml <<'PY'
import json, sys

d = json.load(open(sys.argv[1]))
fx = next(s for s in json.load(open(sys.argv[2]))["systems"] if s["name"] == "seed_robot")
seed = open(sys.argv[3]).read()
fails = []

def check(name, ok, detail=""):
    if not ok:
        fails.append(f"{name}: {detail}")

def rel_diff(a, b):
    fa = [x for row in a for x in (row if isinstance(row, list) else [row])]
    fb = [x for row in b for x in (row if isinstance(row, list) else [row])]
    assert len(fa) == len(fb), (len(fa), len(fb))
    scale = max(abs(x) for x in fb) or 1.0
    return max(abs(x - y) for x, y in zip(fa, fb)) / scale

def solve(M, b):
    """Gaussian elimination with partial pivoting, complex-safe."""
    n = len(M)
    A = [list(M[i]) + [b[i]] for i in range(n)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(A[r][c]))
        A[c], A[p] = A[p], A[c]
        for r in range(c + 1, n):
            f = A[r][c] / A[c][c]
            for k in range(c, n + 1):
                A[r][k] -= f * A[c][k]
    x = [0] * n
    for r in reversed(range(n)):
        x[r] = (A[r][n] - sum(A[r][k] * x[k] for k in range(r + 1, n))) / A[r][r]
    return x

def det(M):
    n = len(M)
    A = [list(r) for r in M]
    s = 1
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(A[r][c]))
        if p != c:
            A[c], A[p] = A[p], A[c]
            s = -s
        if A[c][c] == 0:
            return 0
        for r in range(c + 1, n):
            f = A[r][c] / A[c][c]
            for k in range(c, n):
                A[r][k] -= f * A[c][k]
    out = s
    for i in range(n):
        out *= A[i][i]
    return out

def matmul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(len(B))) for j in range(len(B[0]))] for i in range(len(A))]

def resolvent_b(A, B, s):
    """(sI - A)^-1 B for a single-input B."""
    n = len(A)
    M = [[(s if i == j else 0) - A[i][j] for j in range(n)] for i in range(n)]
    return solve(M, [B[i][0] for i in range(n)])

def polyval(p, z):
    v = 0
    for c in p:
        v = v * z + c
    return v

# 1. Matrices and gain against scipy.
for key in ["A", "B", "Ad", "Bd"]:
    e = rel_diff(d[key], fx[key])
    check(key, e < 1e-9, f"differs from the scipy fixture by {e:.3g} (relative)")
e = rel_diff(d["lqr"]["K"], fx["K"][0])
check("lqr.K", e < 1e-7, f"differs from scipy's dlqr by {e:.3g} (relative)")
check("dt", d["dt"] == fx["dt"], d["dt"])

# 2. Nbar from the fixture.
Ad, Bd, K = fx["Ad"], fx["Bd"], fx["K"][0]
n = 4
M = [[(1.0 if i == j else 0.0) - Ad[i][j] + Bd[i][0] * K[j] for j in range(n)] for i in range(n)]
x = solve(M, [Bd[i][0] for i in range(n)])
nbar = 1.0 / x[2]
check("lqr.Nbar", abs(d["lqr"]["Nbar"] - nbar) < 1e-7 * abs(nbar), f"{d['lqr']['Nbar']} vs {nbar} from the fixture")

# 3. Poles.
def check_poles(name, poles, Mx, tol):
    ps = [complex(re, im) for re, im in poles]
    check(name + " count", len(ps) == len(Mx), len(ps))
    scale = max(abs(v) for row in Mx for v in row)
    for p in ps:
        D = det([[(p if i == j else 0) - Mx[i][j] for j in range(len(Mx))] for i in range(len(Mx))])
        # |det(pI - M)| against the product of the distances to the other poles (the derivative there).
        others = 1.0
        for q in ps:
            if q != p:
                others *= max(abs(p - q), 1e-12)
        check(name + f" root {p:.6g}", abs(D) < tol * others * max(1.0, scale), f"|det| = {abs(D):.3g}")
    tr = sum(Mx[i][i] for i in range(len(Mx)))
    check(name + " sum = trace", abs(sum(ps) - tr) < 1e-9 * max(1.0, scale), f"{sum(ps)} vs {tr}")
    prod = 1
    for p in ps:
        prod *= p
    dm = det(Mx)
    check(name + " product = det", abs(prod - dm) < 1e-9 * max(1.0, abs(dm)), f"{prod} vs {dm}")
    return ps

check_poles("open_loop_poles", d["open_loop_poles"], fx["A"], 1e-8)
Acl = [[Ad[i][j] - Bd[i][0] * K[j] for j in range(n)] for i in range(n)]
cl = check_poles("lqr.closed_loop_poles", d["lqr"]["closed_loop_poles"], Acl, 1e-7)
rho = max(abs(p) for p in cl)
check("lqr spectral radius", abs(rho - fx["closed_loop_spectral_radius"]) < 1e-7, f"{rho} vs {fx['closed_loop_spectral_radius']}")

# 4. G1 = theta/u, G2 = phi/theta against the fixture's A, B.
for s in [0.7 + 2.0j, -3.0 + 0.5j, 5.0, 0.1j + 12.0]:
    r = resolvent_b(fx["A"], fx["B"], s)
    g1 = polyval(d["G1"]["num"], s) / polyval(d["G1"]["den"], s)
    g2 = polyval(d["G2"]["num"], s) / polyval(d["G2"]["den"], s)
    check(f"G1({s})", abs(g1 - r[0]) < 1e-8 * abs(r[0]), f"{g1} vs {r[0]}")
    check(f"G2({s})", abs(g2 - r[2] / r[0]) < 1e-8 * abs(r[2] / r[0]), f"{g2} vs {r[2] / r[0]}")

# 5. D1, D2, D3 against MATLAB's forward-Euler PID with the seed's gains.
def seed_gains(section):
    """kp, ki, kd, tf_s of control.pid.<section> in config/seed.yaml (plain text scan)."""
    lines = seed.splitlines()
    i = next(k for k, l in enumerate(lines) if l.strip() == "pid:")
    j = next(k for k in range(i + 1, len(lines)) if lines[k].strip() == section + ":")
    g = {}
    for l in lines[j + 1:]:
        t = l.split("#")[0].strip()
        if not t:
            continue
        key, _, val = t.partition(":")
        if key not in ("kp", "ki", "kd", "tf_s"):
            break
        g[key] = float(val)
    return g

ts = d["dt"]
for name, section in [("D1", "theta"), ("D2", "phi"), ("D3", "heading")]:
    g = seed_gains(section)
    check(name + " gains", d["pid"]["gains"][section] == g, f"{d['pid']['gains'][section]} vs seed.yaml {g}")
    check(name + " dt", d["pid"][name]["dt"] == ts)
    for z in [0.3 + 0.4j, 1.5, -0.7 + 0.1j, 2.0 - 1.0j]:
        want = g["kp"] + g["ki"] * ts / (z - 1) + g["kd"] / (g["tf_s"] + ts / (z - 1))
        got = polyval(d["pid"][name]["num"], z) / polyval(d["pid"][name]["den"], z)
        check(f"{name}({z})", abs(got - want) < 1e-9 * abs(want), f"{got} vs {want}")

if fails:
    print("FAIL: design --json values:")
    for f in fails:
        print("  " + f)
    sys.exit(1)
print("design --json values match the fixtures and the hand formulas")
PY
