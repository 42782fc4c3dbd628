"""`at.tune(scenario, factory, params=...)`: the CLI tuner's rules over
the parameters of a controller factory of your own."""

from __future__ import annotations

import csv

import pytest

import auvtrack as at

SEED = 4


class ScaledAdrc:
    """The built-in ADRC with its surge force scaled by `scale`."""

    def __init__(self, draw, scale):
        self.law = at.BuiltinController("adrc", draw)
        self.scale = scale

    def step(self, t, measured, reference):
        tau_u, tau_q, tau_r = self.law.step(t, measured, reference)
        return (self.scale * tau_u, tau_q, tau_r)

    def observe(self, applied):
        self.law.observe(applied)


SEEN = []


def scaled(draw, scale):
    SEEN.append((draw.seed, draw.run, scale))
    return ScaledAdrc(draw, scale)


def test_the_start_is_the_middle_and_its_objective_is_the_documented_one(tmp_path):
    SEEN.clear()
    r = at.tune("paper", scaled, params={"scale": (0.5, 1.5)}, runs=1, seed=SEED, budget=5,
                label="scaled", out=tmp_path / "tune")
    assert r["start"] == {"scale": 1.0}
    assert list(r["values"]) == ["scale"] and 0.5 <= r["values"]["scale"] <= 1.5
    s = r["summary"]
    assert s["controller"] == "scaled" and s["evaluations"] == 5 and s["budget"] == 5
    assert [k["key"] for k in s["keys"]] == ["scale"]
    assert s["keys"][0]["written"] == r["values"]["scale"]
    # scale = 1 is the ADRC itself: one nominal run without a [montecarlo]
    # table, J = C / (1 + C) with C its RMSE |e| (p90 of one value).
    rmse = at.run("paper", controller="adrc").metrics["rmse_norm"]
    assert s["start"]["failures"] == 0
    assert s["start"]["objective"] == pytest.approx(rmse / (1.0 + rmse), rel=1e-12)
    # Common random numbers: the search on seed S, the re-evaluation on
    # S + 2, the validation on S + 1; runs 0 … N − 1 each time.
    assert {(seed, run) for seed, run, _ in SEEN} == {(SEED, 0), (SEED + 1, 0), (SEED + 2, 0)}
    folder = r["folder"]
    names = sorted(p.name for p in folder.iterdir())
    assert names == sorted(["README.md", "best.toml", "history.csv", "manifest.json", "scenario.toml",
                            "summary.json"])
    with open(folder / "history.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 5 and float(rows[0]["scale"]) == 1.0


def test_bad_settings_are_named_by_their_keyword_arguments():
    ok = dict(runs=1, seed=1, budget=2)
    for bad, message in [
        (dict(budget=0), r"`budget` = 0: must be between 1 and"),
        (dict(runs=0), r"`runs` = 0"),
        (dict(effort_weight=-1.0), r"`effort_weight` = -1: must be a finite number ≥ 0"),
        (dict(duration=0.5), r"`duration` = 0.5: .*duration must exceed"),
    ]:
        with pytest.raises(at.ScenarioError, match=message) as caught:
            at.tune("paper", scaled, params={"scale": (0.5, 1.5)}, **{**ok, **bad})
        assert "--" not in str(caught.value), "no command-line flag in the Python API"
    for name in ("budget", "runs", "seed"):
        with pytest.raises(ValueError, match=rf"{name} = -1: must be ≥ 0"):
            at.tune("paper", scaled, params={"scale": (0.5, 1.5)}, **{**ok, name: -1})
        with pytest.raises(ValueError, match=rf"{name} = 18446744073709551616: must be ≤ 2\^64 − 1"):
            at.tune("paper", scaled, params={"scale": (0.5, 1.5)}, **{**ok, name: 2**64})


def test_bad_params_and_factories_say_what_is_wrong():
    with pytest.raises(at.ScenarioError, match="params.scale"):
        at.tune("paper", scaled, params={"scale": (1.5, 0.5)}, runs=1, seed=1, budget=2)
    with pytest.raises(TypeError, match="lo, hi"):
        at.tune("paper", scaled, params={"scale": "wide"}, runs=1, seed=1, budget=2)
    # The validation draws seed + 1 and the re-evaluation seed + 2: no wrap.
    with pytest.raises(at.ScenarioError, match=r"`seed` = 18446744073709551615"):
        at.tune("paper", scaled, params={"scale": (0.5, 1.5)}, runs=1, seed=2**64 - 1, budget=2)

    def broken(draw, scale):
        raise RuntimeError("cannot build")

    with pytest.raises(RuntimeError, match="cannot build"):
        at.tune("paper", broken, params={"scale": (0.5, 1.5)}, runs=1, seed=1, budget=2)
