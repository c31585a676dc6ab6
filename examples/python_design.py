"""The balancebot Python module, notebook style (docs/python.md).

Run from the repository after `bash scripts/build.sh`:

    PYTHONPATH=build/python /usr/bin/python3 examples/python_design.py [PLOT.png]

It designs the LQR of the built-in seed robot, checks the gain against the
discrete Riccati equation in NumPy, runs the balance scenario and a position
step, and computes the step's characteristics from the telemetry. With
matplotlib installed it also plots the step (to PLOT.png, default
python_design.png); without it the plot is skipped.
"""
import sys

import numpy as np

import balancebot as bb

# %% The linear model about upright and the LQR the robot runs.
model = bb.linear_model()
print("state:", ", ".join(model["states"]), "| dt =", model["dt"], "s")
print("open-loop eigenvalues of A:", np.round(np.sort(np.linalg.eigvals(model["A"]).real), 3))

design = bb.design()
K = design["lqr"]["K"]
print("LQR gain K = [" + ", ".join(f"{k:.6g}" for k in K.ravel()) + "]")

# The same gain from dlqr on the discrete model and the configured weights,
# and the Riccati equation S = A'SA - A'SB (R + B'SB)^-1 B'SA + Q checked in NumPy.
A, B, Q, R = model["Ad"], model["Bd"], design["lqr"]["Q"], design["lqr"]["R"]
lqr = bb.dlqr(A, B, Q, R)
S = lqr["S"]
residual = S - (A.T @ S @ A - A.T @ S @ B @ np.linalg.solve(R + B.T @ S @ B, B.T @ S @ A) + Q)
relative = np.linalg.norm(residual) / np.linalg.norm(S)
ok = relative < 1e-9 and np.allclose(lqr["K"], K, rtol=1e-12)
print(f"Riccati residual (NumPy): {relative:.1e} ({'ok' if ok else 'FAILED'})")
print("closed-loop |z|:", np.round(np.sort(np.abs(np.linalg.eigvals(A - B @ lqr["K"]))), 4))

m = design["pid"]["inner_loop_margins"]
print(f"PID inner loop: gain margin {m['gain_margin_db']:.2f} dB, phase margin {m['phase_margin_deg']:.1f} deg "
      f"at {m['gain_crossover_radps']:.1f} rad/s")

# %% Balance for 10 s with the LQR: telemetry columns are NumPy arrays.
run = bb.sim("balance", controller="lqr", seed=1, duration=10.0)
tel, summary = run["telemetry"], run["summary"]
print(f"balance (lqr, seed 1): {summary['duration_s']:g} s simulated, fell: {summary['fell']}")
after = tel["t"] >= summary["release_time_s"]
print(f"max |theta| after release = {np.max(np.abs(tel['true_theta'][after])):.4g} rad")
print(f"max displacement = {summary['max_displacement_m']:.4g} m")

# %% A 0.3 m position step: stepinfo of the true x, as summary.json computes it.
step = bb.sim("step-position", controller="lqr", seed=1)
tel, summary = step["telemetry"], step["summary"]
t0 = summary["event_time_s"]
before, after = tel["t"] < t0 - 1e-9, tel["t"] >= t0 - 1e-9
t, x = tel["t"][after] - t0, tel["true_x"][after]
x_final = np.mean(x[t >= t[-1] - 0.5])  # the mean of the last 0.5 s
info = bb.stepinfo(t, x, y_final=x_final, y_init=tel["true_x"][before][-1])
print(f"step-position: rise time {info['rise_time_s']:.4f} s, settling time {info['settling_time_s']:.4f} s, "
      f"overshoot {info['overshoot_pct']:.2f} %")
print(f"summary.json:  rise time {summary['stepinfo']['rise_time_s']:.4f} s, "
      f"settling time {summary['stepinfo']['settling_time_s']:.4f} s, overshoot {summary['stepinfo']['overshoot_pct']:.2f} %")

# %% A plot, if matplotlib is there.
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib not installed: no plot")
else:
    path = sys.argv[1] if len(sys.argv) > 1 else "python_design.png"
    fig, ax = plt.subplots()
    ax.plot(tel["t"], tel["true_x"])
    ax.axvline(t0, linestyle="--")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("true x [m]")
    fig.savefig(path)
    print("plot:", path)
