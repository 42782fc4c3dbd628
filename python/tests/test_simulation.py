"""`at.Simulation`: a scenario stepped one control period at a time, and
`Scenario.draw`, run `run` of a campaign alone."""

from __future__ import annotations

import math

import numpy as np
import pytest

import auvtrack as at

STATES = ["x", "y", "z", "theta", "psi", "u", "v", "w", "q", "r"]
REMUS_STATES = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]


def short(name: str, duration: float = 30.0, **values) -> at.Scenario:
    """The built-in scenario `name` cut to `duration` s, metric windows inside."""
    return at.Scenario.builtin(name).with_values(
        {
            "simulation.duration": duration,
            "metrics.steady_after": duration / 2,
            "metrics.observer_after": 0.0,
            **values,
        }
    )


def bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def assert_same_columns(a: at.RunResult, b: at.RunResult, names=None) -> None:
    for name in names if names is not None else a.columns:
        assert np.array_equal(bits(a[name]), bits(b[name])), name


def same_value(x, y) -> bool:
    if isinstance(x, float) and isinstance(y, float) and math.isnan(x):
        return math.isnan(y)
    return x == y


def assert_same_metrics(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for k in a:
        assert same_value(a[k], b[k]), (k, a[k], b[k])


def step_to_end(sim: at.Simulation, command=None) -> int:
    """Step to the end, checking t after every step; the number of steps."""
    h = sim.h
    n = 0
    while not sim.done:
        sim.step(command(n) if command else None)
        n += 1
        assert sim.t == n * h
    return n


CASES = [
    ("paper", "adrc"),
    ("paper", "smc"),
    ("sensor-noise", "adrc"),
    ("saturation", "smc"),
    ("remus100-helix", "adrc"),
    ("remus100-step", "open_loop"),
]


@pytest.mark.parametrize("name,controller", CASES)
def test_stepping_to_the_end_is_at_run_bit_for_bit(name, controller):
    sc = at.Scenario.builtin(name) if name == "remus100-step" else short(name)
    ref = at.run(sc, controller=controller)
    sim = at.Simulation(sc, controller)
    assert sim.t == 0.0 and not sim.done and sim.end is None
    n = step_to_end(sim)
    r = sim.result()
    assert r.columns == ref.columns
    assert_same_columns(r, ref)
    assert_same_metrics(r.metrics, ref.metrics)
    assert (r.end, r.end_time, r.samples, r.controller) == (
        ref.end,
        ref.end_time,
        ref.samples,
        ref.controller,
    )
    assert n == ref.samples and sim.end == ref.end
    assert sim.result() is r, "the same result until reset()"


def test_after_n_steps_the_state_is_the_csv_row_at_t_n():
    sc = short("sensor-noise", 3.0, **{"simulation.decimation": 1})
    sim = at.Simulation(sc, "adrc")
    seen = []
    while not sim.done:
        s, m = sim.state, sim.measured
        assert s.dtype == np.float64 and s.shape == (10,) and m.shape == (10,)
        assert not np.array_equal(s, m), "noisy sensors"
        ref = sim.reference
        assert ref.t == sim.t and ref.kb == sim.kb
        seen.append((sim.t, s, sim.errors, sim.kb, (ref.xd, ref.yd, ref.zd), sim.measured_errors))
        sim.step()
    r = sim.result()
    assert len(seen) == len(r)
    for k, (t, s, e, kb, p, me) in enumerate(seen):
        assert t == r.t[k]
        assert np.array_equal(s, [r[c][k] for c in STATES])
        assert np.array_equal(e, [r[c][k] for c in ("xe", "ye", "ze")])
        assert kb == r["kb"][k] and p == (r["xd"][k], r["yd"][k], r["zd"][k])
        assert me.shape == (3,)
    remus = at.Simulation(short("remus100-helix", 1.0), "adrc")
    assert remus.state.shape == (12,) and remus.measured.shape == (12,)
    assert np.array_equal(remus.state[[0, 1, 2, 4, 5]], remus.measured[[0, 1, 2, 4, 5]])


@pytest.mark.parametrize("name", ["paper", "saturation", "remus100-helix"])
def test_replayed_commands_reproduce_an_adrc_run(name):
    sc = short(name, 30.0, **{"simulation.decimation": 1})
    adrc = at.run(sc, controller="adrc")
    cmd = "_cmd" if "tau_u_cmd" in adrc.columns else ""
    tau = np.stack([adrc[f"tau_{c}{cmd}"] for c in "uqr"], axis=1)
    # No controller: the plant sees exactly the command (through the same
    # actuators), so no observer state is involved.
    sim = at.Simulation(sc)
    n = step_to_end(sim, lambda k: tuple(float(v) for v in tau[k]))
    r = sim.result()
    assert n == len(adrc) and r.end == adrc.end == "finished"
    assert r.controller == "python"
    assert set(r.columns) <= set(adrc.columns) and "Du_hat" not in r.columns
    assert_same_columns(r, adrc, r.columns)
    for m in ["rmse_x", "rmse_y", "rmse_z", "rmse_norm", "max_norm"]:
        if m in adrc.metrics:
            assert same_value(r.metrics[m], adrc.metrics[m]), m


def test_a_zero_offset_is_the_controller_and_an_offset_adds_to_it():
    sc = short("paper", 5.0)
    ref = at.run(sc, controller="adrc")
    sim = at.Simulation(sc, "adrc")
    while not sim.done:
        sim.step(offset=(0.0, 0.0, 0.0))
    assert_same_columns(sim.result(), ref)
    pushed = at.Simulation(sc, "adrc")
    pushed.step(offset=np.array([50.0, 0.0, 0.0]))
    r = pushed.result()
    assert r.end == "interrupted" and len(r) == 1
    assert r["tau_u"][0] == ref["tau_u"][0] + 50.0


def test_a_python_controller_steps_as_at_run_runs_it():
    class Hold:
        def step(self, t, measured, reference):
            return (200.0 * (reference.ud - measured[5]), 0.5, -0.25)

        def telemetry(self):
            return {"hold": 1.0}

    sc = short("paper", 5.0)
    ref = at.run(sc, controller=Hold())
    sim = at.Simulation(sc, Hold())
    step_to_end(sim)
    r = sim.result()
    assert r.columns == ref.columns and "hold" in r.columns
    assert_same_columns(r, ref)

    class Fails:
        def step(self, t, measured, reference):
            if t > 0.02:
                raise ArithmeticError("no")
            return (0.0, 0.0, 0.0)

    failing = at.Simulation(sc, Fails())
    failing.step()
    failing.step()
    failing.step()
    with pytest.raises(ArithmeticError, match="no"):
        failing.step()
    assert failing.done and failing.end == "non_finite"


def test_bad_steps_raise_naming_the_argument():
    sc = short("paper", 0.05)
    sim = at.Simulation(sc)
    with pytest.raises(ValueError, match="no controller.*command"):
        sim.step()
    with pytest.raises(ValueError, match="no controller"):
        sim.step(offset=(0.0, 0.0, 0.0))
    for bad in [(1.0, 2.0), [1.0, 2.0, 3.0, 4.0], "abc", 3.0, np.zeros((3, 1)), ("a", 1.0, 2.0)]:
        with pytest.raises(ValueError, match="command must be 3 numbers"):
            sim.step(command=bad)
    for bad in [(math.nan, 0.0, 0.0), (0.0, math.inf, 0.0)]:
        with pytest.raises(ValueError, match="command .* is not finite"):
            sim.step(command=bad)
    with pytest.raises(ValueError, match="not both"):
        sim.step(command=(0.0, 0.0, 0.0), offset=(0.0, 0.0, 0.0))
    assert sim.t == 0.0, "a refused step changes nothing"
    sim.step([0.0, 0.0, 0.0])
    assert sim.t == sc["simulation.step"]
    while not sim.done:
        sim.step((0.0, 0.0, 0.0))
    # The step that ended the run moved on one period; the error names the
    # last row's time.
    assert sim.t == pytest.approx(0.06)
    with pytest.raises(RuntimeError, match=r'has ended \(end = "finished" at t = 0.05 s, its last sample\)'):
        sim.step((0.0, 0.0, 0.0))
    adrc = at.Simulation(sc, "adrc")
    with pytest.raises(ValueError, match="offset must be 3 numbers"):
        adrc.step(offset=(1.0,))
    with pytest.raises(ValueError, match="offset .* is not finite"):
        adrc.step(offset=(0.0, 0.0, math.nan))
    for kwargs in [{"seed": -1}, {"seed": 1, "run": -2}, {"run": 3}]:
        with pytest.raises(ValueError, match="reset"):
            adrc.reset(**kwargs)
    with pytest.raises(ValueError, match="not a controller"):
        at.Simulation(sc, "nope")
    with pytest.raises(TypeError):
        at.Simulation(sc, 3)
    with pytest.raises(ValueError, match="open loop|open-loop"):
        at.Simulation("paper", "open_loop")


def test_reset_starts_again_and_result_ends_a_run_early():
    sc = short("paper", 2.0)
    sim = at.Simulation(sc, "smc")
    for _ in range(10):
        sim.step()
    early = sim.result()
    assert early.end == "interrupted" and early.samples == 10
    assert list(early.t) == [0.0, 9 * sim.h], "row 0 and the last recorded one"
    assert sim.done and sim.end == "interrupted"
    with pytest.raises(RuntimeError):
        sim.step()
    sim.reset()
    assert sim.t == 0.0 and not sim.done and sim.scenario == sc
    step_to_end(sim)
    assert_same_columns(sim.result(), at.run(sc, controller="smc"))


@pytest.mark.parametrize("name", ["paper-mc", "remus100-mc"])
def test_draw_is_the_campaign_row_with_sensor_noise(name):
    sc = short(name, 20.0, **{"sensors.x.sigma": 0.01, "sensors.psi.sigma": 0.002, "sensors.u.bias": 0.01})
    seed = 5
    c = at.mc(sc, runs=3, seed=seed)
    rows = c.runs
    seeds = set()
    for i in range(3):
        d = sc.draw(seed, i)
        seeds.add(d["sensors.seed"])
        sim = at.Simulation(sc, "adrc")
        sim.reset(seed=seed, run=i)
        assert sim.scenario == d
        step_to_end(sim)
        stepped = sim.result()
        for controller in ("adrc", "smc"):
            alone = at.run(d, controller=controller)
            (j,) = np.flatnonzero((rows["run"] == i) & (rows["controller"] == controller))
            for key in sc.to_dict()["montecarlo"]:
                assert d[key] == rows[key][j], key
            for m, v in alone.metrics.items():
                alone_value = math.nan if v is None else float(v)
                assert same_value(alone_value, float(rows[m][j])), (m, v, rows[m][j])
            assert alone.end == rows["end"][j]
            if controller == "adrc":
                assert_same_metrics(stepped.metrics, alone.metrics)
    assert len(seeds) == 3, "each run its own sensor noise"
    assert sc.draw(seed + 1, 0)["sensors.seed"] != sc.draw(seed, 0)["sensors.seed"]
    with pytest.raises(ValueError, match="seed"):
        sc.draw(-1, 0)
    with pytest.raises(ValueError, match="run"):
        sc.draw(0, -1)


def test_a_nameless_file_is_named_after_its_stem(tmp_path):
    p = tmp_path / "stiff.toml"
    p.write_text("[controller.observer]\nu = 20.0\n")
    sc = at.Scenario.from_file(p)
    assert sc.name == "stiff"
    assert "`paper`" in sc.description and "stiff.toml" in sc.description
    via_run = at.run(str(p), controller="adrc").scenario
    assert (sc.name, sc.description) == (via_run.name, via_run.description)
    named = tmp_path / "other.toml"
    named.write_text('name = "mine"\ndescription = "my own"\n')
    assert (at.Scenario.from_file(named).name, at.Scenario.from_file(named).description) == ("mine", "my own")


def test_seeds_and_runs_take_the_whole_u64_range():
    mc = at.Scenario.builtin("paper-mc")
    top = 2**64 - 1
    for seed, run in [(2**63, 0), (top, top), (0, 2**63)]:
        d = mc.draw(seed, run)
        assert (d.seed, d.run) == (seed, run)
        sim = at.Simulation(short("paper-mc", duration=1.0), "adrc")
        sim.reset(seed=seed, run=run)
        assert (sim.scenario.seed, sim.scenario.run) == (seed, run)
    assert mc.draw(2**63, 1) == mc.draw(np.uint64(2**63), np.int64(1))
    for call, name in [
        (lambda v: mc.draw(v, 0), "draw\\(\\): seed"),
        (lambda v: mc.draw(0, v), "draw\\(\\): run"),
        (lambda v: at.Simulation(mc, "adrc").reset(seed=v), "reset\\(\\): seed"),
        (lambda v: at.Simulation(mc, "adrc").reset(seed=1, run=v), "reset\\(\\): run"),
    ]:
        with pytest.raises(ValueError, match=name + " = -1: must be ≥ 0"):
            call(-1)
        with pytest.raises(ValueError, match=name + " = 18446744073709551616: must be ≤ 2\\^64 − 1"):
            call(2**64)
        with pytest.raises(ValueError, match=name + " = 1" + "0" * 30 + ": must be ≤ 2\\^64 − 1"):
            call(10**30)
        with pytest.raises(ValueError, match=name + " = -1" + "0" * 40 + ": must be ≥ 0"):
            call(-(10**40))
        with pytest.raises(TypeError, match=name):
            call("1")
