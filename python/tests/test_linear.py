"""auvtrack.trim and auvtrack.linearize (docs/model.md §22) against an
independent evaluation of the equations: the 5-DOF model of
docs/model.md §3-§4 written out here in NumPy, and REMUS 100 through
`Remus100.derivatives`. Also the Reference's second derivatives against
finite differences of its first ones."""

from __future__ import annotations

import math

import numpy as np
import pytest

import auvtrack as at

FACTOR_KEYS = ["m11", "m22", "m33", "m55", "m66", "d11", "d22", "d33", "d55", "d66",
               "du2", "dv2", "dw2", "dq2", "dr2", "gm"]


def plant_params(scenario: at.Scenario) -> dict:
    """The simulated WL-II's coefficients: nominal x true factor (§5)."""
    return {k: scenario[f"model.nominal.{k}"] * scenario[f"model.true_factors.{k}"] for k in FACTOR_KEYS}


def five_dof(p: dict, x: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """docs/model.md §3 (kinematics) and §4 (dynamics), as written there."""
    _, _, _, th, ps, u, v, w, q, r = x
    tu, tq, tr = tau
    ct, st, cp, sp = math.cos(th), math.sin(th), math.cos(ps), math.sin(ps)
    return np.array([
        u * cp * ct - v * sp + w * cp * st,
        u * sp * ct + v * cp + w * sp * st,
        -u * st + w * ct,
        q,
        r / ct,
        (p["m22"] * v * r - p["m33"] * w * q - p["d11"] * u - p["du2"] * abs(u) * u + tu) / p["m11"],
        (-p["m11"] * u * r - p["d22"] * v - p["dv2"] * abs(v) * v) / p["m22"],
        (p["m11"] * u * q - p["d33"] * w - p["dw2"] * abs(w) * w) / p["m33"],
        ((p["m33"] - p["m11"]) * u * w - p["d55"] * q - p["dq2"] * abs(q) * q - p["gm"] * st + tq) / p["m55"],
        ((p["m11"] - p["m22"]) * u * v - p["d66"] * r - p["dr2"] * abs(r) * r + tr) / p["m66"],
    ])


def remus(x: np.ndarray, cmd: np.ndarray) -> np.ndarray:
    eta_dot, nu_dot, act_dot = at.Remus100().derivatives(x[:6], x[6:12], x[12:], cmd)
    return np.concatenate([eta_dot, nu_dot, act_dot])


def central(f, x, u, h=1e-7):
    """Central differences of f(x, u) in x and u (step h max(1, |v|))."""
    def jac(g, z):
        cols = []
        for j in range(len(z)):
            s = h * max(1.0, abs(z[j]))
            zp, zm = z.copy(), z.copy()
            zp[j] += s
            zm[j] -= s
            cols.append((g(zp) - g(zm)) / (2 * s))
        return np.array(cols).T
    return jac(lambda z: f(z, u), x), jac(lambda z: f(x, z), u)


def steady(dx: np.ndarray, names, turn_rate=0.0, depth_rate=None):
    for name, d in zip(names, dx):
        if name == "psi":
            assert abs(d - turn_rate) <= 1e-10, (name, d)
        elif name == "z" and depth_rate is not None:
            assert abs(d - depth_rate) <= 1e-10, (name, d)
        elif name not in ("x", "y", "z"):
            assert abs(d) <= 1e-10, (name, d)


def test_paper_cruise_trim_has_zero_derivatives_and_hand_thrust():
    sc = at.Scenario.builtin("paper")
    p = plant_params(sc)
    t = at.trim(sc, speed=1.0)
    assert isinstance(t, at.Trim)
    assert t.state_names == ("x", "y", "z", "theta", "psi", "u", "v", "w", "q", "r")
    assert t.input_names == ("tau_u", "tau_q", "tau_r")
    steady(five_dof(p, t.state, t.inputs), t.state_names, depth_rate=0.0)
    assert t.inputs[0] == pytest.approx(p["d11"] + p["du2"], rel=1e-12)
    # The helix itself: a steady descending turn.
    h = at.trim(sc, speed=1.0, depth_rate=0.2, turn_rate=0.05)
    steady(five_dof(p, h.state, h.inputs), h.state_names, turn_rate=0.05, depth_rate=0.2)
    # The nominal model's trim uses the nominal coefficients.
    n = at.trim(sc, speed=1.0, model="nominal")
    assert n.inputs[0] == pytest.approx(sc["model.nominal.d11"] + sc["model.nominal.du2"], rel=1e-12)


def test_remus100_trim_at_1_5_m_s_has_zero_derivatives():
    for vehicle in ("remus100-helix", at.Remus100()):
        t = at.trim(vehicle, speed=1.5)
        assert len(t.state) == 15 and t.input_names == ("delta_r", "delta_s", "n")
        steady(remus(t.state, t.inputs), t.state_names, depth_rate=0.0)
        turn = at.trim(vehicle, speed=1.5, turn_rate=0.05)
        steady(remus(turn.state, turn.inputs), turn.state_names, turn_rate=0.05, depth_rate=0.0)


def test_trim_that_cannot_converge_says_the_residual():
    with pytest.raises(ValueError, match=r"did not converge: residual \S+ in the `\w+` equation"):
        at.trim(at.Remus100(), speed=4.0)
    with pytest.raises(ValueError, match="not both"):
        at.trim("paper", speed=1.0, pitch=0.1, depth_rate=0.1)
    with pytest.raises(ValueError, match="speed = -1"):
        at.trim("paper", speed=-1.0)
    with pytest.raises(ValueError, match="model"):
        at.trim("paper", speed=1.0, model="exact")


def relative_close(got, want, rtol=1e-6, atol=1e-9):
    assert got.shape == want.shape
    assert np.all(np.abs(got - want) <= rtol * np.abs(want) + atol), np.max(np.abs(got - want))


def test_wl2_linearisation_equals_central_differences_and_hand_entries():
    sc = at.Scenario.builtin("paper")
    p = plant_params(sc)
    t = at.trim(sc, speed=1.0)
    lin = at.linearize(sc, t.state, t.inputs)
    assert isinstance(lin, at.Linearization)
    a, b = central(lambda x, u: five_dof(p, x, u), t.state, t.inputs)
    relative_close(lin.A, a)
    relative_close(lin.B, b)
    assert np.array_equal(lin.C, np.eye(10)) and np.array_equal(lin.D, np.zeros((10, 3)))
    assert lin.output_names == lin.state_names
    i = {n: k for k, n in enumerate(lin.state_names)}
    assert lin.B[i["u"], 0] == pytest.approx(1 / p["m11"], rel=1e-14)
    assert lin.B[i["q"], 1] == pytest.approx(1 / p["m55"], rel=1e-14)
    assert lin.A[i["u"], i["u"]] == pytest.approx(-(p["d11"] + 2 * p["du2"]) / p["m11"], rel=1e-14)
    assert lin.A[i["v"], i["v"]] == pytest.approx(-p["d22"] / p["m22"], rel=1e-14)
    assert lin.A[i["q"], i["theta"]] == pytest.approx(-p["gm"] / p["m55"], rel=1e-14)
    assert lin.A[i["r"], i["r"]] == pytest.approx(-p["d66"] / p["m66"], rel=1e-14)


def test_remus100_linearisation_equals_central_differences():
    t = at.trim("remus100-helix", speed=1.5, turn_rate=0.05)
    lin = at.linearize("remus100-helix", t.state, t.inputs)
    assert lin.A.shape == (15, 15) and lin.B.shape == (15, 3) and lin.C.shape == (12, 15)
    assert lin.output_names == lin.state_names[:12]
    # In the turn every cross-flow strip is away from its |v| v kink, so a
    # plain central difference of step 1e-5 is an independent reference.
    a, b = central(remus, t.state, t.inputs, h=1e-5)
    relative_close(lin.A, a, atol=1e-8)
    relative_close(lin.B, b, atol=1e-8)
    # τ level: the nominal 5-DOF model with (tau_u, tau_q, tau_r).
    n = at.trim("remus100-helix", speed=1.5, model="nominal")
    nl = at.linearize("remus100-helix", n.state, n.inputs, model="nominal")
    assert nl.input_names == ("tau_u", "tau_q", "tau_r") and nl.A.shape == (10, 10)


def test_linearize_refuses_wrong_lengths():
    with pytest.raises(ValueError, match="10 states"):
        at.linearize("paper", [0.0] * 9, [0.0] * 3)


def test_linearize_refuses_a_non_finite_point_and_the_pitch_singularity():
    with pytest.raises(ValueError, match=r"state\[0\] \(x\) = NaN: must be a finite number"):
        at.linearize("paper", [math.nan] * 10, [0.0] * 3)
    with pytest.raises(ValueError, match=r"inputs\[2\] \(tau_r\) = inf"):
        at.linearize("paper", [0.0, 0, 0, 0, 0, 1, 0, 0, 0, 0], [0.0, 0.0, math.inf])
    # θ at the Euler kinematics' singularity, the pitch trim refuses too.
    for theta in (math.pi / 2, -math.pi / 2, 2.0):
        with pytest.raises(ValueError, match=r"state\[3\] \(theta\) = .*below π/2"):
            at.linearize("paper", [0, 0, 0, theta, 0, 1, 0, 0, 0, 0], [0.0] * 3)
        x = [0.0] * 15
        x[4], x[6] = theta, 1.5
        with pytest.raises(ValueError, match=r"state\[4\] \(theta\) = .*below π/2"):
            at.linearize(at.Remus100(), x, [0.0, 0.0, 1000.0])


def test_reference_second_derivatives_match_finite_differences():
    sim = at.Simulation("waypoints", "adrc")
    refs = []
    while not sim.done and len(refs) < 3000:
        r = sim.reference
        refs.append((r.t, r.dtheta_d, r.dpsi_d, r.ddtheta_d, r.ddpsi_d))
        sim.step()
    t, dth, dps, ddth, ddps = map(np.array, zip(*refs))
    h = t[1] - t[0]
    fd_th = (dth[2:] - dth[:-2]) / (2 * h)
    fd_ps = (dps[2:] - dps[:-2]) / (2 * h)
    # Away from the waypoint knots, where the third derivative jumps.
    smooth = np.abs(np.diff(ddth)[1:]) + np.abs(np.diff(ddth)[:-1]) < 1e-3
    assert smooth.sum() > 1000
    assert np.max(np.abs(fd_th - ddth[1:-1])[smooth]) < 1e-5
    assert np.max(np.abs(fd_ps - ddps[1:-1])[smooth]) < 1e-5
    assert np.max(np.abs(ddps)) > 1e-3  # a case that can fail
