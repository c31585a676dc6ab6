#!/usr/bin/env bash
# tools/recovery_bound.py, the independent planar model of docs/model.md,
# checked against facts that hold whatever the integrator does:
#  - the instant bound is the closed form of the mass matrix at rest,
#    tau (a - kappa J_R + c cos theta) = a m_b g L sin theta, and the static
#    bound asin(tau / (m_b g L));
#  - gear ratio 1, no current limit, no slip is the model before the rotor
#    was placed: static 0.854, instant 1.363, from rest 0.876 rad for the seed;
#    the same from a configuration that sets the keys instead of the options;
#  - with the rotor placed (G = 20.4, 1e6, inf) the bounds fall, to about
#    0.668 rad from rest and 1.046 rad instant in the large-ratio limit;
#  - the region of attraction shrinks as theta_dot0 grows towards the fall,
#    and its point at theta_dot0 = 0 is the from-rest bound;
#  - a current limit never raises a bound, nor does a smaller tyre friction
#    coefficient; a friction coefficient no force reaches is pure rolling;
#  - at the friction limit sliding and rolling give the same accelerations;
#  - no duty sequence the search finds beats full duty held from rest.
# The argument (the program, passed to every tests/*.sh) is not used.
set -uo pipefail
cd "$(dirname "$0")/.."
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail=0
tool() {  # tool NAME ARG...: run the tool on the seed, its JSON in $TMP/NAME.json
  local name=$1
  shift
  if ! python3 tools/recovery_bound.py config/seed.yaml "$@" --json "$TMP/$name.json" > "$TMP/$name.txt" 2>&1; then
    echo "FAIL: recovery_bound.py $* exited non-zero:"
    cat "$TMP/$name.txt"
    fail=1
  fi
}
OLD=(--gear-ratio 1 --no-current-limit --no-slip)
COARSE=(--rates -3:3:1)
tool old "${OLD[@]}" "${COARSE[@]}"
tool exact --gear-ratio 20.4 --no-current-limit --no-slip "${COARSE[@]}"
tool large --gear-ratio 1e6 --no-current-limit --no-slip --no-region
tool inf --gear-ratio inf --no-current-limit --no-slip --no-region
tool default
tool limit15 --current-limit 1.5 --no-slip "${COARSE[@]}"
tool v20 --battery 20 --no-slip "${COARSE[@]}"
tool v20free --battery 20 --no-current-limit --no-slip "${COARSE[@]}"
for mu in 0.8 0.5 0.4 100; do tool "mu$mu" --no-current-limit --mu "$mu" "${COARSE[@]}"; done
tool search --no-region --search
# The keys in a configuration do what the options do.
python3 - config/seed.yaml "$TMP/keys.yaml" <<'PY'
import sys, yaml
cfg = yaml.safe_load(open(sys.argv[1]))
cfg["robot"]["gear_ratio"] = 1.0
cfg["robot"]["wheel_inertia_kgm2"] = 0.5 * (cfg["robot"]["wheel_mass_kg"] / 2) * cfg["robot"]["wheel_radius_m"] ** 2
cfg["sim"].setdefault("drive", {})["current_limit_a"] = 0.0
cfg["sim"].setdefault("ground", {})["friction_coefficient"] = 0.0
yaml.safe_dump(cfg, open(sys.argv[2], "w"))
PY
python3 tools/recovery_bound.py "$TMP/keys.yaml" "${COARSE[@]}" --json "$TMP/keys.json" > "$TMP/keys.txt" 2>&1 || { echo "FAIL: keys.yaml"; fail=1; }
# A configuration without the new keys takes the tool's defaults (config/seed.yaml now sets them all,
# robot.wheel_inertia_kgm2 rounded to 8.911e-06, so the defaults are checked on the seed with them removed).
python3 - config/seed.yaml "$TMP/nokeys.yaml" <<'PY'
import sys, yaml
cfg = yaml.safe_load(open(sys.argv[1]))
for section, key in [("robot", "wheel_inertia_kgm2"), ("robot", "gear_ratio")]:
    del cfg[section][key]
del cfg["sim"]["drive"]["current_limit_a"]
del cfg["sim"]["ground"]["friction_coefficient"]
yaml.safe_dump(cfg, open(sys.argv[2], "w"))
PY
python3 tools/recovery_bound.py "$TMP/nokeys.yaml" --no-region --json "$TMP/nokeys.json" > "$TMP/nokeys.txt" 2>&1 || { echo "FAIL: nokeys.yaml"; fail=1; }
# Refusals.
if python3 tools/recovery_bound.py config/seed.yaml --gear-ratio 0.5 > "$TMP/bad.txt" 2>&1; then
  echo "FAIL: --gear-ratio 0.5 accepted"; fail=1
fi
grep -q "gear ratio 0.5" "$TMP/bad.txt" || { echo "FAIL: --gear-ratio 0.5 not named:"; cat "$TMP/bad.txt"; fail=1; }
python3 tools/recovery_bound.py -h > "$TMP/help.txt" || { echo "FAIL: -h"; fail=1; }
for opt in --gear-ratio --battery --no-current-limit --no-slip --rates --search --json; do
  grep -q -- "$opt" "$TMP/help.txt" || { echo "FAIL: -h lacks $opt"; fail=1; }
done

python3 - "$TMP" <<'PY' || fail=1
import json, math, os, random, sys
import yaml
sys.path.insert(0, "tools")
import recovery_bound as rb

tmp = sys.argv[1]
fails = []
def load(name):
    with open(os.path.join(tmp, name + ".json")) as f:
        return json.load(f)
def check(name, ok, detail=""):
    if not ok:
        fails.append(f"{name}: {detail}")

TOL = 1e-3  # the bisections' resolution
R = {n: load(n) for n in ["old", "exact", "large", "inf", "default", "limit15", "v20", "v20free",
                          "mu0.8", "mu0.5", "mu0.4", "mu100", "search", "keys", "nokeys"]}

# Closed forms at rest (pure rolling): static and instant.
for n in ["old", "exact", "large", "inf", "limit15", "v20", "v20free", "keys"]:
    d, m = R[n], R[n]["model"]
    tau = m["stall_torque_nm"]
    static = math.asin(min(1.0, tau / m["mgl_nm"]))
    check(f"{n} static", abs(d["static"] - static) < 1e-9, (d["static"], static))
    # tau (a - kappa J_R + c cos) = a mgl sin  <=>  A sin - B cos = C
    A, B, C = m["a_kgm2"] * m["mgl_nm"], tau * m["c_kgm2"], tau * (m["a_kgm2"] - m["kappa"] * m["J_R_kgm2"])
    instant = math.atan2(B, A) + math.asin(C / math.hypot(A, B))
    check(f"{n} instant", abs(d["instant"] - instant) < 2e-4, (d["instant"], instant))

# The model before the rotor: the numbers of docs/robustness.md.
o = R["old"]
check("old numbers", (round(o["static"], 3), round(o["instant"], 3), round(o["from_rest"], 3)) == (0.854, 1.363, 0.876),
      (o["static"], o["instant"], o["from_rest"]))
check("old kappa", o["model"]["kappa"] == 0.0, o["model"]["kappa"])
check("keys = options", all(abs(R["keys"][q] - o[q]) < 1e-12 for q in ["static", "instant", "from_rest"])
      and [p["theta0_max"] for p in R["keys"]["region"]] == [p["theta0_max"] for p in o["region"]],
      (R["keys"]["from_rest"], o["from_rest"]))

# The rotor placed.
for n, kappa in [("exact", 1 - 1 / 20.4), ("large", 1 - 1e-6), ("inf", 1.0)]:
    check(f"{n} kappa", abs(R[n]["model"]["kappa"] - kappa) < 1e-12, R[n]["model"]["kappa"])
check("large-ratio limit from rest ~0.668", abs(R["large"]["from_rest"] - 0.668) < 2e-3, R["large"]["from_rest"])
check("large-ratio limit instant ~1.046", abs(R["large"]["instant"] - 1.046) < 1e-3, R["large"]["instant"])
check("G 1e6 = G inf", all(abs(R["large"][q] - R["inf"][q]) <= TOL for q in ["instant", "from_rest"]),
      (R["large"]["from_rest"], R["inf"]["from_rest"]))
for q in ["instant", "from_rest"]:
    check(f"{q} falls as kappa rises", R["inf"][q] <= R["exact"][q] + TOL and R["exact"][q] < o[q],
          (o[q], R["exact"][q], R["inf"][q]))
seed = yaml.safe_load(open("config/seed.yaml"))
# config/seed.yaml sets robot.wheel_inertia_kgm2 (8.911e-06, the uniform disc 0.5 (m_w/2) r^2 = 8.9103e-06
# rounded): the tool reads the key; a configuration without it gets the disc exactly.
J_disc = 0.5 * (seed["robot"]["wheel_mass_kg"] / 2) * seed["robot"]["wheel_radius_m"] ** 2
J_w = seed["robot"]["wheel_inertia_kgm2"]
check("wheel inertia of the seed", R["exact"]["model"]["wheel_inertia_kgm2"] == J_w and abs(J_w - J_disc) < 1e-9
      and abs(J_w - 8.911e-6) < 1e-9, (R["exact"]["model"]["wheel_inertia_kgm2"], J_w, J_disc))
check("wheel inertia default", abs(R["nokeys"]["model"]["wheel_inertia_kgm2"] - J_disc) < 1e-15,
      (R["nokeys"]["model"]["wheel_inertia_kgm2"], J_disc))
check("rotor inertia", abs(R["exact"]["model"]["J_R_kgm2"] - (seed["motors"]["left"]["inertia_kgm2"]
                                                            + seed["motors"]["right"]["inertia_kgm2"] - 2 * J_w)) < 1e-15,
      R["exact"]["model"]["J_R_kgm2"])
check("rotor inertia default", abs(R["nokeys"]["model"]["J_R_kgm2"] - (seed["motors"]["left"]["inertia_kgm2"]
                                                                     + seed["motors"]["right"]["inertia_kgm2"] - 2 * J_disc)) < 1e-15,
      R["nokeys"]["model"]["J_R_kgm2"])

# The defaults of a configuration without the new keys; the seed sets the same values.
for n in ["nokeys", "default"]:
    m = R[n]["model"]
    check(f"{n} defaults", (m["gear_ratio"], m["current_limit_a"], m["friction_coefficient"], m["battery_v"]) == (20.4, 3.2, 0.8, 12.0),
          (m["gear_ratio"], m["current_limit_a"], m["friction_coefficient"], m["battery_v"]))
check("default grid", [p["theta_dot0"] for p in R["default"]["region"]] == [-3 + 0.5 * i for i in range(13)])

# The region: its theta_dot0 = 0 point is from rest, and it shrinks towards the fall.
for n in ["old", "exact", "default", "limit15", "v20", "mu0.8", "mu0.5", "mu0.4", "keys"]:
    reg = R[n]["region"]
    zero = [p for p in reg if p["theta_dot0"] == 0.0]
    check(f"{n} region at 0", len(zero) == 1 and abs(zero[0]["theta0_max"] - R[n]["from_rest"]) < 1e-12, zero)
    th = [p["theta0_max"] for p in reg]
    check(f"{n} region shrinks", all(b < a for a, b in zip(th, th[1:])), th)
    check(f"{n} region inside the ground", all(0 < t <= rb.GROUND for t in th), th)
    fit = R[n]["fit"]
    check(f"{n} fit", fit and fit["B_s"] > 0 and abs(fit["A_rad"] - R[n]["from_rest"]) < 0.01, fit)

def no_higher(lo, hi, what):
    for q in ["static", "instant", "from_rest"]:
        check(f"{what}: {q}", R[lo][q] <= R[hi][q] + TOL, (R[lo][q], R[hi][q]))
    for a, b in zip(R[lo].get("region", []), R[hi].get("region", [])):
        check(f"{what}: region at {a['theta_dot0']}", a["theta0_max"] <= b["theta0_max"] + TOL, (a["theta0_max"], b["theta0_max"]))

# A current limit never raises a bound; where it binds (1.5 A; 3.2 A at 20 V) it lowers them.
no_higher("limit15", "exact", "1.5 A limit")
no_higher("v20", "v20free", "3.2 A limit at 20 V")
check("1.5 A binds", R["limit15"]["from_rest"] < R["exact"]["from_rest"] - 0.01 and R["limit15"]["static"] < R["exact"]["static"])
check("3.2 A binds at 20 V", R["v20"]["instant"] < R["v20free"]["instant"] - 0.005, (R["v20"]["instant"], R["v20free"]["instant"]))
# A smaller friction coefficient never raises a bound; one no force reaches is pure rolling.
no_higher("mu0.8", "exact", "mu 0.8 vs rolling")
no_higher("mu0.5", "mu0.8", "mu 0.5 vs 0.8")
no_higher("mu0.4", "mu0.5", "mu 0.4 vs 0.5")
check("mu 0.4 binds", R["mu0.4"]["from_rest"] < R["exact"]["from_rest"] - 0.05, R["mu0.4"]["from_rest"])
for q in ["static", "instant", "from_rest"]:
    check(f"mu 100 = rolling: {q}", R["mu100"][q] == R["exact"][q], (R["mu100"][q], R["exact"][q]))
check("mu 100 = rolling: region", [p["theta0_max"] for p in R["mu100"]["region"]] == [p["theta0_max"] for p in R["exact"]["region"]])
check("no lift-off on the recoveries", all(R[n]["min_normal_force_n"] > 0 for n in ["default", "mu0.8", "mu0.5", "mu0.4"]))

# No duty sequence found beats full duty held.
s = R["search"]["search"]
check("search ran", len(s) == 1 and s[0]["theta_dot0"] == 0.0, s)
for p in s:
    check("search finds nothing better", p["smallest_theta"] >= p["full_duty_held"] - 1e-9 and p["smallest_theta"] > 0.3, p)

# At the friction limit, sliding and rolling agree (the contact law is continuous).
rng = random.Random(7)
worst = 0.0
for G in (1.0, 20.4, math.inf):
    k = rb.Model(seed, gear_ratio=G, mu=1.0)
    for _ in range(200):
        th, thd, phd, u = rng.uniform(-1.3, 1.3), rng.uniform(-5, 5), rng.uniform(-40, 40), rng.uniform(-1, 1)
        thdd, phdd, F, N = k.rolling(th, thd, phd, u)
        k.mu = abs(F) / N
        t2, p2, x2, N2 = k.sliding(th, thd, phd, u, 1 if F > 0 else -1)
        worst = max(worst, abs(t2 - thdd) / (1 + abs(thdd)), abs(p2 - phdd) / (1 + abs(phdd)),
                    abs(x2 - k.r * phdd) / (1 + abs(phdd)), abs(N2 - N) / abs(N))
check("sliding = rolling at the limit", worst < 1e-10, worst)

# Sticking: the ground's impulse leaves the slip speed 0 and does no work on theta, so theta's generalised
# momentum dT/dtheta_dot is what it was.
k = rb.Model(seed, mu=0.5)
s0 = (0.4, -1.0, 0.0, 20.0, 0.0, 0.5)
s1 = k.stick(s0)
check("stick: slip 0", abs(k.slip_speed(s1)) < 1e-12, k.slip_speed(s1))
def theta_momentum(s):
    th, thd, _, phd, _, xd = s
    return k.mbL * math.cos(th) * xd - k.kJ * phd + k.d_eff * thd
check("stick: theta momentum kept", abs(theta_momentum(s1) - theta_momentum(s0)) < 1e-12)

# Work and energy: along a recovery the kinetic plus potential energy, with the rotor's kinetic energy
# 1/2 J_R (phi_dot - kappa theta_dot)^2 written out here, changes by the motors' work tau w plus the ground's
# F (x_dot - r phi_dot) while the tyres slide (trapezoid rule over steps of 0.25 ms).
def energy(k, s):
    th, thd, _, phd, _, xd = s
    T = (0.5 * k.m * xd ** 2 + k.mbL * math.cos(th) * xd * thd + 0.5 * k.d * thd ** 2
         + 0.5 * k.J_W * phd ** 2 + 0.5 * k.J_R * (phd - k.kappa * thd) ** 2)
    return T + k.mgl * math.cos(th)
def power(k, s, mode):
    th, thd, _, phd, _, xd = s
    p = k.torque(1.0, phd - thd) * (phd - thd)
    if mode:
        p += mode * k.mu * k.sliding(th, thd, phd, 1.0, mode)[3] * (xd - k.r * phd)
    return p
for G, mu, th0, thd0 in [(20.4, 0.0, 0.6, 0.0), (1.0, 0.0, 0.75, 1.0), (math.inf, 0.0, 0.85, -2.0), (20.4, 0.4, 0.5, 0.0),
                         (20.4, 0.8, 0.95, -3.0)]:
    k = rb.Model(seed, gear_ratio=G, mu=mu)
    s, mode, work, slid = (th0, thd0, 0.0, 0.0, 0.0, 0.0), 0, 0.0, 0
    e0 = energy(k, s)
    worst = 0.0
    h = 0.00025
    for _ in range(1600):
        if mode == 0 and k.slip and k.excess(s, 1.0)[0] > 0.0:
            mode = k.excess(s, 1.0)[1]  # the step starts sliding
        p0 = power(k, s, mode)
        s1, mode1 = k.step(s, mode, 1.0, h)
        if mode1 == mode:  # steps without a switch inside: the trapezoid holds
            work += 0.5 * h * (p0 + power(k, s1, mode1))
        else:
            work += h * p0
        slid += mode1 != 0
        s, mode = s1, mode1
        worst = max(worst, abs(energy(k, s) - e0 - work))
        if s[0] <= 0.0:
            break
    check(f"work = energy change (G {G}, mu {mu})", worst < 2e-5 * k.mgl and s[0] <= 0.0, (worst, s[0]))
    if mu:
        check(f"the tyres slid (G {G}, mu {mu})", slid > 40, slid)

for f in fails:
    print("FAIL:", f)
print(f"recovery_bound_test: {len(fails)} failed")
sys.exit(1 if fails else 0)
PY
exit $fail
