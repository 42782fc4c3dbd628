"""auvtrack: trajectory tracking of underactuated AUVs from Python.

The simulation (plant, disturbances, ocean current, actuators, sensors,
the backstepping ADRC and SMC controllers, metrics, Monte Carlo statistics)
runs in Rust; results come back as NumPy float64 arrays.

>>> import auvtrack as at
>>> r = at.run("paper", controller="adrc")
>>> r["x"][:3], r.metrics["rmse_norm"], r.end
>>> c = at.mc("paper-mc", runs=20, seed=1)
>>> c.summary["controllers"]["adrc"]["finished"]

Your own controller: any object with `step(t, measured, reference)`
returning (tau_u, tau_q, tau_r), optionally `observe(applied)` and
`telemetry()`, runs on the same plant, disturbances, actuators, sensors
and metrics (see `help(auvtrack.run)` and `auvtrack.Reference`):

>>> class Hold:
...     def step(self, t, measured, reference):
...         return (200.0 * (reference.ud - measured[5]), 0.0, 0.0)
>>> at.run("paper", controller=Hold()).metrics["rmse_norm"]

Stepping a simulation one control period at a time (no controller: the
command of each period is yours):

>>> sim = at.Simulation("paper")
>>> while not sim.done:
...     sim.step(command=(200.0 * (1.0 - sim.measured[5]), 0.0, 0.0))
>>> sim.result().metrics["rmse_norm"]

Units are SI throughout: m, rad, m/s, rad/s, N, N m, s.
"""

from __future__ import annotations

import copyreg as _copyreg

from ._core import (
    BuiltinController,
    McResult,
    Reference,
    Remus100,
    RunResult,
    Scenario,
    ScenarioError,
    Simulation,
    Rleso,
    TrackingDifferentiator,
    __version__,
    builtin_scenarios,
    mc,
    merge_mc,
    run,
)
from .linear import Linearization, Trim, linearize, trim

__all__ = [
    "BuiltinController",
    "McResult",
    "Linearization",
    "Reference",
    "Remus100",
    "RunResult",
    "Scenario",
    "ScenarioError",
    "Simulation",
    "Rleso",
    "TrackingDifferentiator",
    "Trim",
    "__version__",
    "builtin_scenarios",
    "linearize",
    "mc",
    "merge_mc",
    "run",
    "trim",
]


def _rebuild_scenario(state):
    return Scenario._from_state(state)


def _rebuild_run(state):
    return RunResult._from_state(state)


def _rebuild_mc(state):
    return McResult._from_state(state)


_copyreg.pickle(Scenario, lambda s: (_rebuild_scenario, (s._state(),)))
_copyreg.pickle(RunResult, lambda r: (_rebuild_run, (r._state(),)))
_copyreg.pickle(McResult, lambda c: (_rebuild_mc, (c._state(),)))
