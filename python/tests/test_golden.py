"""Golden: the `paper` runs against the NumPy reference data the Rust
golden test uses (crates/auvtrack-core/tests/data, one row every 0.1 s),
with its tolerances: states 1e-6, controls 1e-3, intermediates 1e-5
(psi_d modulo 2 pi)."""

from __future__ import annotations

import numpy as np
import pytest

import auvtrack as at
from conftest import ROOT, read_csv

DATA = ROOT / "crates" / "auvtrack-core" / "tests" / "data"
STATES = {"x", "y", "z", "theta", "psi", "u", "v", "w", "q", "r"}
CONTROLS = {"tau_u", "tau_q", "tau_r"}


def tolerance(name: str) -> float:
    if name in CONTROLS:
        return 1e-3
    if name in STATES:
        return 1e-6
    return 1e-5


@pytest.mark.parametrize("controller", ["adrc", "smc"])
def test_paper_run_matches_the_reference(controller):
    header, rows = read_csv(DATA / f"{controller}_ref.csv")
    header = [h.strip() for h in header]
    r = at.run("paper", controller=controller, decimation=10)
    assert r.end == "finished"
    assert len(r) == len(rows) == 1501
    ref = np.array([[float(v) for v in row] for row in rows])
    compared = 0
    for j, name in enumerate(header):
        diff = r[name] - ref[:, j]
        if name == "psi_d":
            # The CSV records psi_d continuous (on the branch that follows
            # psi); the reference wraps it to [-pi, pi): equal modulo 2 pi.
            diff = (diff + np.pi) % (2 * np.pi) - np.pi
        worst = np.max(np.abs(diff))
        assert worst <= tolerance(name), f"{controller} {name}: worst |diff| {worst:e}"
        compared += 1
    assert compared == len(header) >= 46
