"""auvtrack.Remus100 against the REMUS 100 specification's test vectors
(docs/remus100.md; the values are the specification's, from an
independent implementation), and the remus100-step scenario from Python
against the command line."""

from __future__ import annotations

import math

import numpy as np
import pytest

import auvtrack as at
from conftest import read_csv

D = math.pi / 180.0

VECTORS = [
    (  # TV1: cruise-like, fins inside their limits, with current
        dict(eta=[10, -5, 20, 0.1, -0.2, 0.5], nu=[2, 0.1, -0.05, 0.02, -0.03, 0.04],
             u_actual=[5 * D, -3 * D, 1200], u_command=[10 * D, 2 * D, 1525], V_c=0.5, beta_c=1.2),
        [1.6770158042443617, 1.035226008366432, 0.35836448473075716, 0.012539223876011495,
         -0.033843461624213901, 0.037553738637619537],
        [0.26134584543505457, 0.069692909997529445, 0.040818822733366331, -2.8262273071444364,
         0.25477825428308781, -0.06394594446940674],
        [0.87266462599716466, 0.87266462599716488, 325],
    ),
    (  # TV2: fins and rpm saturated, large sway and heave
        dict(eta=[0, 0, 5, -0.8, 1, -2.5], nu=[0.3, -1.2, 0.9, -0.7, 0.6, -0.9],
             u_actual=[20 * D, -18 * D, 1700], u_command=[-20 * D, 20 * D, -300], V_c=0.9, beta_c=-2.0),
        [-1.2468503872376706, -0.69373036798218102, 0.55145470202418101, -2.346880320237652,
         -0.22759645620127131, -1.9571445123727309],
        [13.996403848695662, 9.6617362587313842, -4.6531588039601157, 57.894063355672081,
         -1.9151698232979824, 19.722402752201162],
        [-6.1086523819801526, 6.1086523819801526, -1825],
    ),
    (  # TV3: reverse rpm, at rest, no current (defaults V_c = beta_c = 0)
        dict(eta=[0] * 6, nu=[0] * 6, u_actual=[0, 0, -600], u_command=[0, 0, 0]),
        [0] * 6,
        [-0.50907600225138006, -0.0026139021895858188, 0, -0.25468580872472912,
         0.042313119854961077, 0],
        [0, 0, 600],
    ),
]


@pytest.mark.parametrize("args,eta_dot,nu_dot,ua_dot", VECTORS)
def test_derivatives_match_the_specification_vectors(args, eta_dot, nu_dot, ua_dot):
    got = at.Remus100().derivatives(**args)
    assert len(got) == 3
    for ours, theirs in zip(got, (eta_dot, nu_dot, ua_dot)):
        assert ours.dtype == np.float64
        # The specification's agreement with its reference: 2.2e-16 relative.
        np.testing.assert_allclose(ours, theirs, rtol=1e-14, atol=1e-15)


def test_derivatives_take_arrays_and_positional_current():
    args, eta_dot, _, _ = VECTORS[0]
    got = at.Remus100().derivatives(
        np.array(args["eta"], float), np.array(args["nu"]), tuple(args["u_actual"]),
        args["u_command"], args["V_c"], args["beta_c"])
    np.testing.assert_allclose(got[0], eta_dot, rtol=1e-14)
    with pytest.raises(ValueError, match="eta: expected 6 values, got 5"):
        at.Remus100().derivatives([0] * 5, [0] * 6, [0] * 3, [0] * 3)
    with pytest.raises(TypeError, match="nu"):
        at.Remus100().derivatives([0] * 6, "abcdef", [0] * 3, [0] * 3)


def test_remus100_step_equals_the_cli(run_cli, tmp_path):
    run_cli("run", "remus100-step", "--no-plots", "--quiet", "--out", "cli")
    header, rows = read_csv(tmp_path / "cli" / "open_loop.csv")
    r = at.run("remus100-step", controller="open_loop")
    assert r.columns == header and len(r) == len(rows)
    for j, name in enumerate(header):
        theirs = np.array([float(row[j]) for row in rows])
        assert np.array_equal(r[name], theirs, equal_nan=True), name
    # The specification's open-loop reference at t = 200 s (given to the
    # digits it prints).
    assert r.end_time == 200.0
    end = {c: r[c][-1] for c in ("x", "y", "z", "u", "phi", "psi")}
    assert round(end["x"], 2) == 257.66 and round(end["y"], 2) == 17.64
    assert round(end["z"], 2) == -39.55 and round(end["u"], 5) == 2.55364
    assert round(math.degrees(end["phi"]), 3) == 1.019
    assert round(math.degrees(end["psi"]), 1) == 366.3


def test_a_torpedo_of_ones_own_from_scenario_keys():
    sc = at.Scenario.builtin("torpedo-large-helix")
    assert sc["vehicle.torpedo.length"] == 2.0 and sc["vehicle.torpedo.kt_0"] == 0.4566
    with pytest.raises(at.ScenarioError, match=r"vehicle\.torpedo\.fin_x.*behind the centre"):
        at.Scenario.from_toml('[vehicle]\nkind = "remus100"\n[vehicle.torpedo]\nfin_x = 0.5\n')
    # Trim and linearisation use the scenario's vehicle, not REMUS 100.
    big, remus = at.trim(sc, speed=1.5), at.trim("remus100-helix", speed=1.5)
    assert abs(big.inputs[2] - remus.inputs[2]) > 1.0, (big.inputs, remus.inputs)


class Schedule:
    """An actuator-level controller (`output = "inputs"`): the rows of an
    open-loop schedule, (delta_r, delta_s, n) of the last row at or before t."""

    output = "inputs"

    def __init__(self, rows):
        self.rows = rows

    def step(self, t, measured, reference):
        row = [r for r in self.rows if t >= r["t"]][-1]
        return (row["delta_r"], row["delta_s"], row["n"])


def closed_loop(open_loop: at.Scenario) -> at.Scenario:
    """The same vehicle, start and duration with a controller instead of the schedule."""
    text = open_loop.to_toml()
    head, rest = text.split('[controller]\nkind = "open_loop"\n', 1)
    rest = rest[rest.index("[controller.gains]") :]
    return at.Scenario.from_toml(head + "[controller]\n" + rest)


def test_an_actuator_level_python_controller_replays_remus100_step_bit_for_bit():
    sc = at.Scenario.builtin("remus100-step").with_values({"simulation.duration": 60.0})
    ref = at.run(sc, "open_loop", decimation=1)
    mine = at.run(closed_loop(sc), Schedule(sc["controller.schedule"]), decimation=1)
    assert mine.end == ref.end == "finished"
    plant = ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]
    for name in plant + ["delta_r", "delta_s", "n", "delta_r_cmd", "delta_s_cmd", "n_cmd"]:
        assert np.array_equal(mine[name], ref[name]), name
    # The allocation is bypassed: the forces applied are the schedule's.
    for name in ["tau_u", "tau_q", "tau_r"]:
        assert np.array_equal(mine[name], ref[name]), name


def test_actuator_level_output_is_refused_where_it_cannot_apply():
    class Inputs(Schedule):
        def __init__(self):
            super().__init__([{"t": 0.0, "delta_r": 0.0, "delta_s": 0.0, "n": 0.0}])

    with pytest.raises(ValueError, match="takes tau only"):
        at.run("paper", Inputs())
    bad = Inputs()
    bad.output = "fins"
    with pytest.raises(ValueError, match='"tau".*"inputs"'):
        at.run("remus100-helix", bad)
    bad.output = 3
    with pytest.raises(TypeError, match="controller.output"):
        at.run("remus100-helix", bad)
