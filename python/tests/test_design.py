"""design, linear_model, dlqr, margins and stepinfo: against `balancebot design --json`,
the discrete Riccati equation and NumPy's eigenvalues, and analytic cases."""
import math

import numpy as np
import pytest

LQR_SET = "control.lqr.q=[100,10,1000,1]"


def test_linear_model_equals_design_json(bb, cli_json):
    for sets in ([], [LQR_SET, "control.dt_s=0.005"]):
        want = cli_json("design", *[a for s in sets for a in ("--set", s)])
        m = bb.linear_model(sets=sets)
        assert m["dt"] == want["dt"]
        for key in ("A", "B", "Ad", "Bd"):
            assert m[key].shape == np.array(want[key]).shape, key
            # The program prints shortest round-trip decimals: equal to the last bit.
            np.testing.assert_array_equal(m[key], np.array(want[key]), err_msg=key)
        np.testing.assert_array_equal(m["C"], np.eye(4))
        np.testing.assert_array_equal(m["D"], np.zeros((4, 1)))
        assert m["states"] == ["theta", "theta_dot", "phi", "phi_dot"]
    # Another dt changes the discrete model only.
    a, b = bb.linear_model(), bb.linear_model(sets=["control.dt_s=0.005"])
    np.testing.assert_array_equal(a["A"], b["A"])
    assert not np.allclose(a["Ad"], b["Ad"])


def test_design_equals_design_json(bb, cli_json):
    want = cli_json("design", "--set", LQR_SET)
    d = bb.design(sets=[LQR_SET])
    np.testing.assert_array_equal(d["lqr"]["K"].ravel(), want["lqr"]["K"])
    assert d["lqr"]["Nbar"] == want["lqr"]["Nbar"]
    poles = np.array([complex(re, im) for re, im in want["lqr"]["closed_loop_poles"]])
    np.testing.assert_array_equal(d["lqr"]["closed_loop_poles"], poles)
    np.testing.assert_array_equal(d["open_loop_poles"], [complex(re, im) for re, im in want["open_loop_poles"]])
    for name in ("G1", "G2"):
        np.testing.assert_array_equal(d[name]["num"], want[name]["num"])
        np.testing.assert_array_equal(d[name]["den"], want[name]["den"])
    for name in ("D1", "D2", "D3"):
        np.testing.assert_array_equal(d["pid"][name]["num"], want["pid"][name]["num"])
    assert d["pid"]["stable"] == want["pid"]["stable"]
    assert d["pid"]["gains"] == want["pid"]["gains"]
    assert d["pid"]["inner_loop_margins"] == want["pid"]["inner_loop_margins"]
    assert d["pid"]["outer_loop_margins"] == want["pid"]["outer_loop_margins"]
    assert d["lqr"]["loop_margins"] == want["lqr"]["loop_margins"]
    # The weights are the overridden ones.
    np.testing.assert_array_equal(d["lqr"]["Q"], np.diag([100.0, 10.0, 1000.0, 1.0]))


def riccati_residual(A, B, Q, R, S):
    """S - (A'SA - A'SB (R + B'SB)^-1 B'SA + Q), relative to ||S||."""
    G = R + B.T @ S @ B
    rhs = A.T @ S @ A - A.T @ S @ B @ np.linalg.solve(G, B.T @ S @ A) + Q
    return np.linalg.norm(S - rhs) / np.linalg.norm(S)


def test_dlqr_satisfies_the_riccati_equation(bb):
    m = bb.design()
    A, B, Q, R = m["Ad"], m["Bd"], m["lqr"]["Q"], m["lqr"]["R"]
    r = bb.dlqr(A, B, Q, R)
    K, S = r["K"], r["S"]
    assert K.shape == (1, 4) and S.shape == (4, 4)
    assert riccati_residual(A, B, Q, R, S) < 1e-9
    np.testing.assert_allclose(S, S.T, rtol=0, atol=1e-9 * np.abs(S).max())
    assert np.all(np.linalg.eigvalsh((S + S.T) / 2) > -1e-9 * np.abs(S).max())
    # K = (R + B'SB)^-1 B'SA, computed here.
    np.testing.assert_allclose(K, np.linalg.solve(R + B.T @ S @ B, B.T @ S @ A), rtol=1e-9)
    # The closed-loop eigenvalues are those of A - B K (NumPy), all inside the unit circle.
    eig = np.linalg.eigvals(A - B @ K)
    got = r["closed_loop_eigenvalues"]
    assert np.all(np.abs(got) < 1)
    assert np.all(np.diff(np.abs(got)) <= 1e-12), "sorted by modulus, descending"
    np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(eig), rtol=1e-9, atol=1e-12)
    # And the gain the robot runs (design) is this one.
    np.testing.assert_allclose(m["lqr"]["K"], K, rtol=1e-12)


def test_dlqr_double_integrator_analytic(bb):
    # x[k+1] = x[k] + u[k], Q = R = 1: S = S - S^2/(1 + S) + 1 -> S^2 - S - 1 = 0, S = golden ratio;
    # K = S / (1 + S) = 1/phi.
    r = bb.dlqr(np.array([[1.0]]), np.array([1.0]), np.array([[1.0]]), 1.0)
    phi = (1 + math.sqrt(5)) / 2
    assert r["S"][0, 0] == pytest.approx(phi, rel=1e-12)
    assert r["K"][0, 0] == pytest.approx(1 / phi, rel=1e-12)
    assert r["closed_loop_eigenvalues"][0] == pytest.approx(1 - 1 / phi, rel=1e-12)


def test_dlqr_refuses_with_the_reason(bb):
    # An unstable mode (2) that B does not reach.
    with pytest.raises(bb.DesignError, match="stabilis") as e:
        bb.dlqr(np.diag([2.0, 0.5]), np.array([[0.0], [1.0]]), np.eye(2), np.eye(1))
    assert e.value.failure == "not_stabilisable"
    assert isinstance(e.value, ValueError) and isinstance(e.value, bb.Error)
    with pytest.raises(bb.DesignError, match="positive definite"):
        bb.dlqr(np.eye(2), np.ones((2, 1)), np.eye(2), -1.0)
    with pytest.raises(ValueError, match="A: expected a 2-D array"):
        bb.dlqr(np.zeros((2, 2, 2)), np.ones((2, 1)), np.eye(2), 1.0)


def test_margins_of_a_first_order_loop_analytic(bb):
    # L(z) = k / (z - a). At w = pi/dt, z = -1: L = -k/(1 + a), gain margin (1 + a)/k.
    # |L| = 1 where |e^{jw dt} - a| = k: cos(w dt) = (1 + a^2 - k^2) / (2a);
    # phase margin 180 - arg(e^{jw dt} - a) in degrees.
    k, a, dt = 0.6, 0.5, 0.01
    m = bb.margins([k], [1.0, -a], dt)
    assert m["gain_margin_abs"] == pytest.approx((1 + a) / k, rel=1e-9)
    assert m["gain_margin_db"] == pytest.approx(20 * math.log10((1 + a) / k), rel=1e-9)
    assert m["phase_crossover_radps"] == pytest.approx(math.pi / dt, rel=1e-9)
    wc = math.acos((1 + a * a - k * k) / (2 * a)) / dt
    assert m["gain_crossover_radps"] == pytest.approx(wc, rel=1e-8)
    pm = 180 - math.degrees(np.angle(np.exp(1j * wc * dt) - a))
    assert m["phase_margin_deg"] == pytest.approx(pm, rel=1e-8)
    # A loop that never reaches |L| = 1 has no phase margin.
    assert bb.margins([0.1], [1.0, -a], dt)["phase_margin_deg"] is None
    with pytest.raises(ValueError, match="dt"):
        bb.margins([k], [1.0, -a], 0.0)
    with pytest.raises(ValueError, match="proper"):
        bb.margins([1.0, 2.0, 3.0], [1.0, -a], dt)


def test_margins_of_the_design_inner_loop(bb):
    # margins() of L(z) = -D1(z) G1d(z), made here from the design's D1 and the model's
    # theta/u of the ZOH model, gives the design's inner-loop margins.
    d = bb.design()
    Ad, Bd = d["Ad"], d["Bd"]
    # G1d(z) = e_theta' (zI - Ad)^-1 Bd without the wheel angle (phi is unobservable from theta).
    keep = [0, 1, 3]
    A3, B3 = Ad[np.ix_(keep, keep)], Bd[keep]
    C3 = np.array([[1.0, 0.0, 0.0]])
    den = np.poly(A3)  # det(zI - A)
    num = np.poly(A3 - B3 @ C3) - den  # C adj(zI - A) B = det(zI - A + BC) - det(zI - A)
    num = np.trim_zeros(num, "f")
    D1 = d["pid"]["D1"]
    loop_num = -np.polymul(D1["num"], num)
    loop_den = np.polymul(D1["den"], den)
    m = bb.margins(loop_num, loop_den, d["dt"])
    want = d["pid"]["inner_loop_margins"]
    for key, value in want.items():
        if value is None:
            assert m[key] is None, key
        else:
            assert m[key] == pytest.approx(value, rel=1e-6), key


def test_stepinfo_first_order_analytic(bb):
    # y = 1 - exp(-t/tau): 10 -> 90 % takes tau ln 9, the 2 % band is entered at tau ln 50.
    tau = 0.2
    t = np.linspace(0, 12 * tau, 24001)
    y = 1 - np.exp(-t / tau)
    s = bb.stepinfo(t, y, y_final=1.0)
    assert s["rise_time_s"] == pytest.approx(tau * math.log(9), rel=1e-6)
    assert s["settling_time_s"] == pytest.approx(tau * math.log(50), rel=1e-6)
    assert s["overshoot_pct"] == 0.0 and s["undershoot_pct"] == 0.0
    assert s["peak"] == pytest.approx(y[-1])
    assert s["steady_state"] == 1.0 and s["initial"] == 0.0
    # The transfer-function form, 1/(tau s + 1), exactly.
    f = bb.stepinfo_tf([1.0], [tau, 1.0])
    assert f["rise_time_s"] == pytest.approx(tau * math.log(9), rel=1e-6)
    assert f["settling_time_s"] == pytest.approx(tau * math.log(50), rel=1e-6)
    # Other limits: 5 % band at tau ln 20.
    assert bb.stepinfo(t, y, y_final=1.0, settling_threshold=0.05)["settling_time_s"] == pytest.approx(tau * math.log(20), rel=1e-6)


def test_stepinfo_second_order_overshoot(bb):
    # Underdamped: overshoot exp(-pi zeta / sqrt(1 - zeta^2)), peak at pi / (wn sqrt(1 - zeta^2)).
    zeta, wn = 0.3, 5.0
    s = bb.stepinfo_tf([wn * wn], [1.0, 2 * zeta * wn, wn * wn])
    wd = wn * math.sqrt(1 - zeta * zeta)
    assert s["overshoot_pct"] == pytest.approx(100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta * zeta)), rel=1e-6)
    assert s["peak_time_s"] == pytest.approx(math.pi / wd, rel=1e-6)


def test_stepinfo_bad_input(bb):
    with pytest.raises(ValueError):
        bb.stepinfo([0.0, 1.0, 0.5], [0.0, 1.0, 1.0])
    with pytest.raises(ValueError):
        bb.stepinfo([0.0, 1.0], [0.0, 1.0, 2.0])
    with pytest.raises(ValueError, match="1-D"):
        bb.stepinfo(np.zeros((2, 2)), np.zeros((2, 2)))
    with pytest.raises(ValueError):
        bb.stepinfo_tf([1.0], [1.0, -1.0])  # unstable
