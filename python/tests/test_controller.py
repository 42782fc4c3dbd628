"""Your own controller: a Python object's step / observe / telemetry on
the Rust loop."""

from __future__ import annotations

import math

import numpy as np
import pytest

import auvtrack as at

STATES = ["x", "y", "z", "theta", "psi", "u", "v", "w", "q", "r"]
TAUS = ["tau_u", "tau_q", "tau_r"]


class Replay:
    """Returns, sample by sample, the applied commands of a recorded run."""

    def __init__(self, run: at.RunResult):
        self.t = run.t
        self.tau = np.stack([run[c] for c in TAUS], axis=1)
        self.k = 0
        self.times = []
        self.observed = []

    def step(self, t, measured, reference):
        assert t == self.t[self.k], (t, self.k)
        self.times.append(t)
        cmd = tuple(float(v) for v in self.tau[self.k])
        self.k += 1
        return cmd

    def observe(self, applied):
        self.observed.append(applied)


def test_replay_of_an_adrc_run_reproduces_its_states_bit_for_bit():
    sc = at.Scenario.builtin("paper")
    adrc = at.run(sc, controller="adrc", decimation=1)
    assert adrc.end == "finished" and "tau_u_cmd" not in adrc.columns, "ideal actuators"
    replay = Replay(adrc)
    r = at.run(sc, controller=replay, decimation=1)
    # Without a `name` attribute, the run is labelled by the class name.
    assert r.end == "finished" and r.controller == "Replay"
    assert len(r) == len(adrc) == replay.k
    for name in ["t", *STATES, "xd", "yd", "zd", "theta_d", "psi_d", *TAUS, "xe", "ye", "ze", "kb"]:
        assert np.array_equal(r[name], adrc[name]), name
    # Called once per period in order at t_k = k h; observe gets the applied input.
    h = sc["simulation.step"]
    assert replay.times == [k * h for k in range(len(replay.times))] or np.allclose(
        replay.times, np.arange(len(replay.times)) * h, rtol=0, atol=1e-12
    )
    assert len(replay.observed) == replay.k
    assert replay.observed[5] == tuple(float(v) for v in replay.tau[5])
    # The loop's metrics for the same states: the tracking ones agree.
    for m in ["rmse_x", "rmse_y", "rmse_z", "rmse_norm"]:
        if m in adrc.metrics:
            assert r.metrics[m] == adrc.metrics[m], m


class Constant:
    def __init__(self, tau=(100.0, 0.0, 0.0)):
        self.tau = tau

    def step(self, t, measured, reference):
        return self.tau


def short(name="paper", seconds=2.0):
    return at.Scenario.builtin(name).with_values(
        {"simulation.duration": seconds, "metrics.steady_after": 0.0, "metrics.observer_after": 0.0}
    )


def test_measured_and_reference_are_the_documented_values():
    seen = {}

    class Look:
        def step(self, t, measured, reference):
            if t == 0.0:
                seen["m"] = measured.copy()
                seen["dtype"] = measured.dtype
                seen["ref"] = {k: getattr(reference, k) for k in (
                    "t", "xd", "yd", "zd", "dxd", "dyd", "dzd", "ddxd", "ddyd", "ddzd",
                    "theta_d", "psi_d", "ud", "dtheta_d", "dpsi_d", "dud", "rho_d", "kb", "dkb")}
            seen.setdefault("ids", set()).add(id(measured))
            return (0.0, 0.0, 0.0)

    sc = short()
    r = at.run(sc, controller=Look(), decimation=1)
    assert seen["dtype"] == np.float64 and seen["m"].shape == (10,)
    assert list(seen["m"]) == [r[s][0] for s in STATES], "ideal sensors: the true initial state"
    assert len(seen["ids"]) == 1, "one array, reused"
    ref = seen["ref"]
    assert (ref["xd"], ref["yd"], ref["zd"]) == (r["xd"][0], r["yd"][0], r["zd"][0])
    assert ref["theta_d"] == r["theta_d"][0]
    assert math.isclose(ref["ud"], math.sqrt(ref["dxd"] ** 2 + ref["dyd"] ** 2 + ref["dzd"] ** 2), rel_tol=1e-14)
    assert math.isclose(ref["rho_d"], math.hypot(ref["dxd"], ref["dyd"]), rel_tol=1e-14)
    assert math.isclose(ref["psi_d"], math.atan2(ref["dyd"], ref["dxd"]), abs_tol=1e-15)
    assert ref["kb"] == r["kb"][0] and ref["t"] == 0.0


def test_sensor_model_acts_on_measured():
    diffs = []

    class Look:
        def __init__(self):
            self.rows = []

        def step(self, t, measured, reference):
            self.rows.append(measured.copy())
            return (0.0, 0.0, 0.0)

    look = Look()
    r = at.run(short("sensor-noise"), controller=look, decimation=1)
    true = np.stack([r[s] for s in STATES], axis=1)
    got = np.array(look.rows[: len(true)])
    assert got.shape == true.shape and not np.array_equal(got, true)


def test_exception_in_step_is_reraised_with_the_time():
    class Boom:
        def step(self, t, measured, reference):
            if t >= 0.5:
                raise ZeroDivisionError("my law broke")
            return (0.0, 0.0, 0.0)

    with pytest.raises(ZeroDivisionError, match="my law broke") as info:
        at.run(short(), controller=Boom())
    notes = " ".join(getattr(info.value, "__notes__", [getattr(info.value, "auvtrack_note", "")]))
    assert "step() at t = 0.5 s" in notes and "k = 50" in notes, notes


def test_bad_return_is_a_type_error_with_the_time():
    with pytest.raises(TypeError, match="tau_u, tau_q, tau_r"):
        at.run(short(), controller=Constant(tau="abc"))
    with pytest.raises(TypeError):
        at.run(short(), controller=Constant(tau=(1.0, 2.0)))
    # A list or an array of three numbers is fine.
    assert at.run(short(), controller=Constant(tau=[1.0, 0.0, 0.0])).end == "finished"
    assert at.run(short(), controller=Constant(tau=np.array([1.0, 0.0, 0.0]))).end == "finished"
    with pytest.raises(TypeError, match="step"):
        at.run(short(), controller=object())


def test_non_finite_command_ends_the_run_like_the_builtins():
    class Nan:
        def step(self, t, measured, reference):
            return (float("nan") if t >= 1.0 else 0.0, 0.0, 0.0)

    r = at.run(short(), controller=Nan(), decimation=1)
    assert r.end == "non_finite" and "t = 1.00 s" in r.detail
    assert r.end_time == pytest.approx(0.99, abs=1e-12), "the non-finite sample is not recorded"


def test_telemetry_columns_appear():
    class Tel:
        def __init__(self):
            self.k = 0

        def step(self, t, measured, reference):
            self.k += 1
            self.e = reference.zd - measured[2]
            return (0.0, 0.0, 0.0)

        def telemetry(self):
            return {"k_seen": float(self.k), "depth_error": getattr(self, "e", 0.0)}

    r = at.run(short(), controller=Tel(), decimation=1)
    assert r.columns[-2:] == ["k_seen", "depth_error"]
    assert list(r["k_seen"][:4]) == [1.0, 2.0, 3.0, 4.0], "after each step"
    assert np.array_equal(r["depth_error"], r["zd"] - r["z"])
    r2 = pickle_roundtrip(r)
    assert np.array_equal(r2["depth_error"], r["depth_error"]) and r2.controller == "Tel"

    class Clash(Tel):
        def telemetry(self):
            return {"x": 1.0}

    with pytest.raises(ValueError, match="`x`"):
        at.run(short(), controller=Clash())

    class Missing(Tel):
        def telemetry(self):
            return {"a": 1.0} if self.k == 0 else {"b": 2.0}

    with pytest.raises(ValueError, match="no key `a`"):
        at.run(short(), controller=Missing())


def test_an_exception_in_telemetry_is_noted_as_telemetrys():
    class Fails:
        def __init__(self):
            self.calls = 0

        def step(self, t, measured, reference):
            return (0.0, 0.0, 0.0)

        def telemetry(self):
            self.calls += 1
            if self.calls > 3:
                raise ZeroDivisionError("telemetry fails")
            return {"a": 1.0}

    with pytest.raises(ZeroDivisionError, match="telemetry fails") as info:
        at.run(short(), controller=Fails())
    notes = " ".join(getattr(info.value, "__notes__", [getattr(info.value, "auvtrack_note", "")]))
    assert "in the controller's telemetry() at t = " in notes and "step()" not in notes


@pytest.mark.parametrize("value, shown", [(float("nan"), "NaN"), (float("inf"), "inf")])
def test_a_non_finite_telemetry_channel_ends_the_run_naming_it(value, shown):
    class Bad:
        def step(self, t, measured, reference):
            return (0.0, 0.0, 0.0)

        def telemetry(self):
            return {"a": 1.0, "b": value}

    r = at.run(short(), controller=Bad())
    assert r.end == "non_finite" and r.end_time == 0.0
    assert r.detail.startswith(f"non-finite controller channel at t = 0.00 s: the controller's channel `b` = {shown}:"), r.detail
    assert "`a`" not in r.detail


def pickle_roundtrip(obj):
    import pickle

    return pickle.loads(pickle.dumps(obj))


def test_observe_gets_what_observer_input_selects():
    class Obs:
        def __init__(self):
            self.seen = []

        def step(self, t, measured, reference):
            return (1e6, 0.0, 0.0)  # far beyond any saturation

        def observe(self, applied):
            self.seen.append(applied)

    sc = short("saturation")
    assert sc["actuators.observer_input"] == "limited"
    o = Obs()
    r = at.run(sc, controller=o, decimation=1)
    assert len(o.seen) == len(r)
    limited = np.array([s[0] for s in o.seen])
    assert np.all(r["tau_u_cmd"] == 1e6)
    assert limited.max() <= sc["actuators.tau_u.limit"]
    assert np.array_equal(limited, r["tau_u"]), "no lag: limited = applied"
    o = Obs()
    text = sc.to_toml()
    assert text.count('observer_input = "limited"') == 1
    commanded = at.Scenario.from_toml(text.replace('observer_input = "limited"', 'observer_input = "commanded"'))
    at.run(commanded, controller=o)
    assert {s[0] for s in o.seen} == {1e6}


def test_run_without_gil_and_saves(tmp_path):
    r = at.run(short(), controller=Constant())
    out = r.save(tmp_path / "mine")
    assert (out / "Constant.csv").exists()


def test_ctrl_c_during_a_python_controller_run_stops_it():
    from test_robust import LONG, interrupt

    class Interrupting(Constant):
        """Sends Ctrl-C from its own `step` at period `at_step`."""

        def __init__(self, how, at_step):
            super().__init__()
            self.how, self.at_step, self.steps = how, at_step, 0

        def step(self, t, measured, reference):
            self.steps += 1
            if self.steps == self.at_step:
                interrupt(self.how)
            return super().step(t, measured, reference)

    sc = at.Scenario.builtin("paper").with_values(LONG)
    samples = round(LONG["simulation.duration"] / sc["simulation.step"]) + 1
    for how in ("interrupt_main", "pthread_kill"):
        c = Interrupting(how, 100)
        with pytest.raises(KeyboardInterrupt):
            at.run(sc, controller=c, decimation=10000)
        # Stopped after the signal, long before the run's end.
        assert 100 <= c.steps < samples, (how, c.steps)


def test_remus100_measures_its_twelve_rigid_body_states():
    seen = {}

    class Look:
        def step(self, t, measured, reference):
            if t == 0.0:
                seen["m"] = measured.copy()
            return (10.0, 0.0, 0.0)

    r = at.run(short("remus100-helix"), controller=Look(), decimation=1)
    names = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]
    assert seen["m"].shape == (12,)
    assert list(seen["m"]) == [r[n][0] for n in names]
    assert r.end == "finished" and "tau_u_cmd" in r.columns


def test_the_builtin_laws_as_python_controllers_give_the_builtin_runs():
    sc = at.Scenario.builtin("paper").with_values(
        {"simulation.duration": 30.0, "metrics.steady_after": 10.0}
    )
    for kind in ("adrc", "smc"):
        builtin = at.run(sc, controller=kind)
        wrapped = at.run(sc, controller=at.BuiltinController(kind, sc))
        for name in ("x", "y", "z", "theta", "psi", "u", "tau_u", "tau_q", "tau_r", "Du_hat", "theta_star"):
            assert np.array_equal(builtin[name], wrapped[name]), f"{kind} {name}"
        assert wrapped.metrics["rmse_norm"] == builtin.metrics["rmse_norm"]
    with pytest.raises(ValueError, match="adrc"):
        at.BuiltinController("lqr", sc)
    law = at.BuiltinController("adrc", sc)
    with pytest.raises(ValueError, match="10"):
        law.step(0.0, np.zeros(3), at.Simulation(sc).reference)
