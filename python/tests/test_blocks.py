"""The controller building blocks against the Rust types the built-in ADRC
runs, and against properties derived by hand."""

from __future__ import annotations

import numpy as np
import pytest

import auvtrack as at


@pytest.fixture(scope="module")
def adrc_every_step():
    return at.run("paper", controller="adrc", decimation=1)


@pytest.mark.parametrize("channel, r_key", [("ud", "r1"), ("qd", "r2"), ("rd", "r3")])
def test_td_reproduces_the_adrc_filter_bit_for_bit(adrc_every_step, channel, r_key):
    run = adrc_every_step
    sc = run.scenario
    h = sc["simulation.step"]
    td = at.TrackingDifferentiator(sc[f"controller.td.{r_key}"], h)
    v1, v2 = td.update_many(run[channel])
    assert np.array_equal(v1, run[f"{channel}_td"])
    assert np.array_equal(v2, run[f"d{channel}_td"])
    # One sample at a time gives the same.
    td2 = at.TrackingDifferentiator(sc[f"controller.td.{r_key}"], h)
    first = [td2.update(x) for x in run[channel][:50]]
    assert [a for a, _ in first] == list(v1[:50])


def test_td_properties():
    td = at.TrackingDifferentiator(r=10.0, h=0.01)
    assert td.update(2.0) == (2.0, 0.0), "starts on the signal with zero slope"
    v1, v2 = td.update_many(np.full(2000, 2.0))
    assert np.all(v1 == 2.0) and np.all(v2 == 0.0), "a constant is at rest"
    # A ramp of slope 0.5 is tracked with derivative 0.5 once settled.
    t = np.arange(4000) * 0.01
    td = at.TrackingDifferentiator(r=10.0, h=0.01, h0=0.02)
    v1, v2 = td.update_many(0.5 * t)
    assert abs(v2[-1] - 0.5) < 1e-6 and abs(v1[-1] - 0.5 * t[-1]) < 0.05
    for bad in [dict(r=0.0, h=0.01), dict(r=1.0, h=-1.0), dict(r=1.0, h=0.01, h0=0.001)]:
        with pytest.raises(ValueError):
            at.TrackingDifferentiator(**bad)
    with pytest.raises(TypeError):
        at.TrackingDifferentiator("1", 0.01)


def test_rleso_is_a_first_order_low_pass_of_the_disturbance():
    # With nu[k+1] = nu[k] + h (known[k] + D[k]) (forward Euler), the
    # observer's D̂ obeys D̂[k+1] = (1 − hω) D̂[k] + hω D[k] exactly
    # (substitute z = D̂ − ω ν into its update).
    rng = np.random.default_rng(3)
    h, omega = 0.01, 20.0
    nu = 0.3
    obs = at.Rleso(omega, nu)
    assert obs.estimate(nu) == 0.0
    expected = 0.0
    for _ in range(500):
        known, d = rng.normal(size=2)
        obs.update(h, nu, known)
        nu = nu + h * (known + d)
        expected = (1 - h * omega) * expected + h * omega * d
        assert obs.estimate(nu) == pytest.approx(expected, abs=1e-9)
    with pytest.raises(ValueError):
        at.Rleso(-1.0)
