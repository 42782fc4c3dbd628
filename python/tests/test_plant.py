"""A vehicle model written in Python in the Rust loop (`run(..., plant=)`):
the 5-DOF model of docs/model.md §3–§6, written here from that page with
NumPy, reproduces the built-in plant's runs; bad models are refused by name;
an exception in the model ends the run and is re-raised."""

from __future__ import annotations

import math

import numpy as np
import pytest

import auvtrack as at

FIELDS = ["x", "y", "z", "theta", "psi", "u", "v", "w", "q", "r"]


class FiveDof:
    """docs/model.md §3 (kinematics with φ = 0), §4 (dynamics), §5 (the true
    plant = nominal × factors) and §6 (the sinusoidal disturbance)."""

    state_names = FIELDS
    input_names = ("tau_u", "tau_q", "tau_r")

    def __init__(self, scenario: at.Scenario):
        d = scenario.to_dict()
        nominal, factors = d["model"]["nominal"], d["model"]["true_factors"]
        self.p = {k: nominal[k] * factors[k] for k in nominal}
        self.disturbance = [d["disturbance"][c] for c in "uvwqr"]

    def tau_d(self, t):
        out = []
        for channel in self.disturbance:
            value = channel["offset"]
            for term in channel["terms"]:
                f = math.sin if term["kind"] == "sin" else math.cos
                value += term["amplitude"] * f(term["omega"] * t + term["phase"])
            out.append(value)
        return out

    def derivatives(self, t, state, inputs):
        x, y, z, th, ps, u, v, w, q, r = state
        p = self.p
        st, ct, sp, cp = math.sin(th), math.cos(th), math.sin(ps), math.cos(ps)
        tu, tq, tr = inputs
        du, dv, dw, dq, dr = self.tau_d(t)
        return [
            u * cp * ct - v * sp + w * cp * st,
            u * sp * ct + v * cp + w * sp * st,
            -u * st + w * ct,
            q,
            r / ct,
            (p["m22"] * v * r - p["m33"] * w * q - p["d11"] * u - p["du2"] * abs(u) * u) / p["m11"]
            + (tu + du) / p["m11"],
            (-p["m11"] * u * r - p["d22"] * v - p["dv2"] * abs(v) * v) / p["m22"] + dv / p["m22"],
            (p["m11"] * u * q - p["d33"] * w - p["dw2"] * abs(w) * w) / p["m33"] + dw / p["m33"],
            ((p["m33"] - p["m11"]) * u * w - p["d55"] * q - p["dq2"] * abs(q) * q - p["gm"] * st)
            / p["m55"]
            + (tq + dq) / p["m55"],
            ((p["m11"] - p["m22"]) * u * v - p["d66"] * r - p["dr2"] * abs(r) * r) / p["m66"]
            + (tr + dr) / p["m66"],
        ]


def short(name="paper", duration=40.0, **values):
    windows = {"metrics.steady_after": 0.0, "metrics.observer_after": 0.0}
    return at.Scenario.builtin(name).with_values(
        {"simulation.duration": duration, **windows, **values}
    )


def worst(a: at.RunResult, b: at.RunResult) -> float:
    return max(
        float(np.max(np.abs(a[c] - b[c]) / np.maximum(np.abs(a[c]), 1.0))) for c in FIELDS
    )


def test_the_five_dof_model_in_python_reproduces_the_built_in_adrc_run():
    sc = at.Scenario.builtin("paper")
    ours = at.run(sc, "adrc", decimation=1)
    theirs = at.run(sc, "adrc", decimation=1, plant=FiveDof(sc))
    assert theirs.end == ours.end == "finished"
    assert len(theirs) == len(ours)
    assert worst(ours, theirs) < 1e-9
    for metric in ["rmse_norm", "max_abs_z", "max_norm_over_kb", "iabs_tau_u"]:
        assert theirs.metrics[metric] == pytest.approx(ours.metrics[metric], rel=1e-9)


def test_both_controllers_and_a_python_controller_run_on_a_python_plant():
    sc = short(**{"simulation.substeps": 2})
    both = at.run(sc, "both", plant=FiveDof(sc))
    reference = at.run(sc, "both")
    for name in ["adrc", "smc"]:
        assert worst(both[name], reference[name]) < 1e-9, name

    def hold(t, measured, reference):
        return (50.0, 0.0, 0.0)

    mine = at.run(sc, hold, plant=FiveDof(sc))
    assert worst(mine, at.run(sc, hold)) < 1e-9


class Extra(FiveDof):
    """The 5-DOF model with an eleventh state (distance run through the
    water) and its own initial state."""

    state_names = FIELDS + ["s"]

    def __init__(self, scenario):
        super().__init__(scenario)
        self.initial_state = [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 5.0]

    def derivatives(self, t, state, inputs):
        return super().derivatives(t, state[:10], inputs) + [state[5]]


def test_a_model_with_more_states_and_its_own_initial_state():
    sc = short(duration=10.0)
    r = at.run(sc, "adrc", decimation=1, plant=Extra(sc))
    assert r.end == "finished"
    assert r["u"][0] == 1.0 and r["x"][0] == 0.0


class Broken(FiveDof):
    def derivatives(self, t, state, inputs):
        if t >= 2.0:
            raise ZeroDivisionError("the model failed")
        return super().derivatives(t, state, inputs)


def test_an_exception_in_the_model_is_raised_with_the_time_noted():
    sc = short(duration=10.0)
    for controller in ["adrc", lambda t, m, r: (0.0, 0.0, 0.0)]:
        with pytest.raises(ZeroDivisionError, match="the model failed") as caught:
            at.run(sc, controller, plant=Broken(sc))
        notes = " ".join(getattr(caught.value, "__notes__", []))
        assert "derivatives() at t = 2" in notes, notes


class Named(FiveDof):
    def __init__(self, scenario, **attributes):
        super().__init__(scenario)
        for k, v in attributes.items():
            setattr(self, k, v)


@pytest.mark.parametrize(
    "attributes, error, words",
    [
        ({"state_names": FIELDS[:-1]}, ValueError, "`r` is missing"),
        ({"state_names": FIELDS + ["u"]}, ValueError, "`u` is named twice"),
        ({"state_names": "xyz"}, TypeError, "state_names"),
        ({"state_names": 3}, TypeError, "state_names"),
        ({"input_names": ("a", "b")}, ValueError, "input_names: a model's own inputs are three"),
        ({"input_names": ("a", "a", "b")}, ValueError, "`a` is given twice"),
        ({"input_names": ("kb", "b", "c")}, ValueError, "`kb` is a column the loop records"),
        ({"state_names": FIELDS + ["tau_u"]}, ValueError, "`tau_u` is a column the loop records"),
        ({"state_names": FIELDS + ["a,b"]}, ValueError, "the state `a,b` of state_names: a column name must be non-empty"),
        ({"state_names": FIELDS + [""]}, ValueError, "the state `` of state_names: a column name must be non-empty"),
        ({"input_names": ("a b", "b", "c")}, ValueError, "input_names: .*`a b`: a column name must be non-empty"),
        ({"initial_state": [0.0] * 9}, ValueError, "9 values for 10 states"),
        ({"initial_state": [math.nan] + [0.0] * 9}, ValueError, "`x`"),
    ],
)
def test_bad_models_are_refused_by_name(attributes, error, words):
    sc = short(duration=5.0)
    with pytest.raises(error, match=words):
        at.run(sc, "adrc", plant=Named(sc, **attributes))


def test_a_model_returning_the_wrong_number_of_derivatives_ends_the_run():
    class Short(FiveDof):
        def derivatives(self, t, state, inputs):
            return super().derivatives(t, state, inputs)[:9]

    sc = short(duration=5.0)
    with pytest.raises(ValueError, match="9 values for 10 states"):
        at.run(sc, "adrc", plant=Short(sc))
    with pytest.raises(TypeError, match="plant"):
        at.run(sc, "adrc", plant=object())


def test_a_model_of_ones_own_needs_a_five_dof_scenario():
    sc = at.Scenario.builtin("remus100-helix")
    with pytest.raises(ValueError, match='vehicle.kind = "wl2"'):
        at.run(sc, "adrc", plant=FiveDof(at.Scenario.builtin("paper")))


@pytest.mark.parametrize("how", ["interrupt_main", "pthread_kill"])
def test_ctrl_c_stops_a_run_on_a_python_plant(how):
    from test_robust import LONG, interrupt

    class Interrupting(FiveDof):
        """Sends Ctrl-C from its own `derivatives` at call `at_call`."""

        calls = 0

        def derivatives(self, t, state, inputs):
            self.calls += 1
            if self.calls == 400:
                interrupt(how)
            return super().derivatives(t, state, inputs)

    sc = at.Scenario.builtin("paper").with_values(LONG)
    plant = Interrupting(sc)
    with pytest.raises(KeyboardInterrupt):
        at.run(sc, "adrc", decimation=10000, plant=plant)
    periods = round(LONG["simulation.duration"] / sc["simulation.step"])
    assert 400 <= plant.calls < 4 * periods, plant.calls


def test_a_python_plant_steps_in_a_simulation_as_it_runs():
    sc = short(duration=20.0, **{"simulation.decimation": 1})
    ran = at.run(sc, "adrc", plant=FiveDof(sc))
    sim = at.Simulation(sc, "adrc", plant=FiveDof(sc))
    while not sim.done:
        sim.step()
    stepped = sim.result()
    for c in FIELDS:
        assert np.array_equal(stepped[c], ran[c]), c
    # The caller's commands on a model without a controller, and a reset.
    sim = at.Simulation(sc, plant=FiveDof(sc))
    sim.step(command=(100.0, 0.0, 0.0))
    assert sim.state[5] > sc["initial.u"]
    sim.reset()
    assert sim.t == 0.0 and sim.state[5] == sc["initial.u"]
    broken = at.Simulation(sc, "adrc", plant=Broken(sc))
    with pytest.raises(ZeroDivisionError, match="the model failed"):
        while not broken.done:
            broken.step()


class Thrusters(FiveDof):
    """The 5-DOF model driven by inputs of its own: a surge thruster's force
    and two moments, named as the model names them (τ in disguise)."""

    input_names = ("thrust", "pitch_moment", "yaw_moment")


class ActuatorLevel:
    """An actuator-level controller: the built-in ADRC's τ as the model's
    own inputs. The loop cannot tell the observers what forces the model's
    inputs made (it gives zero), so this one feeds them its own command."""

    output = "inputs"

    def __init__(self, scenario):
        self.adrc = at.BuiltinController("adrc", scenario)

    def step(self, t, measured, reference):
        self.command = self.adrc.step(t, measured, reference)
        return self.command

    def observe(self, applied):
        assert applied == (0.0, 0.0, 0.0)
        self.adrc.observe(self.command)


def test_a_model_with_inputs_of_its_own_takes_them_from_the_controller_or_the_caller():
    sc = short(duration=20.0, **{"simulation.decimation": 1})
    # Open loop: the same held commands through tau and through own inputs.
    commands = [(80.0 + 10.0 * math.sin(0.3 * k), 2.0, -1.0) for k in range(2001)]
    by_tau = at.Simulation(sc, plant=FiveDof(sc))
    own = at.Simulation(sc, plant=Thrusters(sc))
    for c in commands:
        if by_tau.done:
            break
        by_tau.step(command=c)
        own.step(inputs=c)
    a, b = by_tau.result(), own.result()
    for name in FIELDS:
        assert np.array_equal(a[name], b[name]), name
    assert np.array_equal(b["thrust"], a["tau_u"]) and not np.any(b["tau_u"])
    with pytest.raises(ValueError, match="give inputs="):
        at.Simulation(sc, plant=Thrusters(sc)).step(command=(1.0, 0.0, 0.0))
    # A controller at the actuator level drives it in run and Simulation.
    r = at.run(sc, ActuatorLevel(sc), plant=Thrusters(sc))
    assert r.end == "finished" and "thrust" in r.columns
    assert worst(r, at.run(sc, "adrc", plant=FiveDof(sc))) < 1e-9
    sim = at.Simulation(sc, ActuatorLevel(sc), plant=Thrusters(sc))
    while not sim.done:
        sim.step()
    assert np.array_equal(sim.result()["x"], r["x"])
    # A built-in controller (tau) or a tau controller is refused, by name.
    with pytest.raises(ValueError, match="controller `adrc` commands tau"):
        at.run(sc, "adrc", plant=Thrusters(sc))
    with pytest.raises(ValueError, match="controller `smc` commands tau"):
        at.Simulation(sc, "smc", plant=Thrusters(sc))
    with pytest.raises(ValueError, match='declares output = "inputs"'):
        at.run(sc, lambda t, m, ref: (0.0, 0.0, 0.0), plant=Thrusters(sc))
    # And a controller of inputs on a tau vehicle.
    with pytest.raises(ValueError, match="takes tau only"):
        at.run(sc, ActuatorLevel(sc), plant=FiveDof(sc))


def test_a_saved_run_on_a_python_plant_says_so(tmp_path):
    import json
    import pickle

    sc = short(duration=30.0)
    r = at.run(sc, "adrc", plant=FiveDof(sc))
    out = r.save(tmp_path / "mine", plots=False)
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["runs"]["adrc"]["plant"] == "FiveDof"
    readme = (out / "README.md").read_text()
    assert "## Vehicle" in readme and "`FiveDof`, not the scenario's plant" in readme
    again = pickle.loads(pickle.dumps(r)).save(tmp_path / "again", plots=False)
    assert json.loads((again / "manifest.json").read_text())["runs"]["adrc"]["plant"] == "FiveDof"
    # The scenario's own plant: no such entry.
    plain = at.run(sc, "adrc").save(tmp_path / "plain", plots=False)
    assert "plant" not in json.loads((plain / "manifest.json").read_text())["runs"]["adrc"]
    assert "## Vehicle" not in (plain / "README.md").read_text()
