"""examples/python/lqr_vs_adrc.py: an LQR designed with python-control
from at.trim and at.linearize runs beside the ADRC (skipped without
python-control)."""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

control = pytest.importorskip("control")


def test_the_lqr_example_designs_a_stabilising_gain_and_tracks(root):
    spec = importlib.util.spec_from_file_location("lqr_vs_adrc", root / "examples/python/lqr_vs_adrc.py")
    example = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(example)
    import auvtrack as at

    sc = at.Scenario.builtin("paper-mc")
    k = example.design(sc)
    t = at.trim(sc, speed=1.0, model="nominal")
    lin = at.linearize(sc, t.state, t.inputs, model="nominal")
    # The closed loop of the design model is stable.
    assert np.max(np.linalg.eigvals(lin.A - lin.B @ k).real) < 0.0
    c = example.compare(runs=2)
    runs = c.runs
    lqr = runs["controller"] == "lqr"
    assert list(runs["controller"]) == ["lqr", "adrc"] * 2
    assert all(runs["end"][lqr] == "finished"), runs["end"]
    assert np.all(runs["rmse_norm"][lqr] < 0.5), runs["rmse_norm"][lqr]
    assert "lqr" in c.summary["controllers"] and "adrc" in c.summary["controllers"]
