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
    rows = example.compare(draws=2)
    for end, rmse in rows["lqr"]:
        assert end == "finished" and rmse < 0.5, (end, rmse)
    assert len(rows["adrc"]) == 2
