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

A campaign of your own controller: `controller=` is a factory that builds
a fresh controller per run from the drawn scenario (which carries `.seed`
and `.run`), run beside built-in controllers on the same draws:

>>> def factory(draw):
...     return Hold()
>>> c = at.mc("paper-mc", runs=20, seed=1, controller=factory, compare=["adrc"])
>>> c.summary["paired"]["python_win_rate"]["rmse_norm"]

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
import multiprocessing as _multiprocessing
import os as _os
import pickle as _pickle
import time as _time
from typing import Any, Callable, Optional, Sequence, Tuple, Union

from . import _core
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
    merge_mc,
    run,
    tune,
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
    "tune",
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


def _campaign_part(task: Tuple[Any, ...]) -> McResult:
    """One worker process's share of `mc(..., jobs > 1)`."""
    scenario, runs, seed, shard, controller, compare, label = task
    return _core.mc(
        scenario, runs, seed, jobs=1, shard=shard, controller=controller, compare=compare, label=label
    )


def _sub_shards(
    shard: Union[None, Tuple[int, int], str], jobs: int, runs: Any
) -> Tuple[Tuple[int, int], list]:
    """The shard (k, m) asked for (checked, its errors naming `shard` as
    given) and its sub-shards, at most `jobs` and none empty: run i is in
    shard (k, m) iff i mod m = k - 1, and in sub-shard j (1..jobs) iff
    moreover i mod (m * jobs) = k - 1 + m * (j - 1); sub-shard j holds a
    run of 0 ... runs - 1 iff its first, k - 1 + m * (j - 1), is one."""
    k, m = _core._shard(shard, runs)
    return (k, m), [(k + m * j, m * jobs) for j in range(jobs) if k + m * j <= runs]


def mc(
    scenario: Any,
    runs: int,
    seed: int,
    jobs: Optional[int] = None,
    shard: Union[None, Tuple[int, int], str] = None,
    controller: Optional[Callable[..., Any]] = None,
    compare: Optional[Sequence[str]] = None,
    label: Optional[str] = None,
) -> McResult:
    """Run a Monte Carlo campaign over the draws of the scenario's
    `[montecarlo]` table: run i draws from the ChaCha8 stream (seed, i) and
    simulates every controller of the campaign on the same draw — the
    numbers of `auvtrack mc SCENARIO --runs N --seed S`, with the CLI's
    statistics, envelope and output folder (`McResult.save`).

    scenario: a `Scenario`, a built-in name ("paper-mc") or a file path,
      with a `[montecarlo]` table.
    runs: N, the runs of the whole campaign (indices 0 ... N - 1).
    seed: the campaign seed S (a whole number >= 0).
    jobs: without `controller`, worker threads (None: one per core); with
      a `controller` factory, worker processes (None or 1: this process).
      The results do not depend on it, bit for bit.
    shard: (k, m) or "k/m" runs only the indices i with i mod m = k - 1;
      combine the shards with `merge_mc`.
    controller: your own controller, as a factory `factory(draw) ->
      controller` called once per run with the drawn `Scenario` (its
      `.seed` and `.run` say which draw it is); the controller is what
      `auvtrack.run(controller=...)` takes (an object with
      `step(t, measured, reference)` or a plain function of those three).
    compare: built-in controllers simulated beside it on the same draws,
      e.g. ["adrc"] or ["adrc", "smc"]; `summary["paired"]` compares the
      first two of the lineup [yours, *compare].
    label: your controller's name in `runs.csv`, `summary.json` and the
      envelope ("python", the name `auvtrack.run` gives it, by default;
      letters, digits, `_` and `-`, not a built-in's name).

    With `jobs > 1` and a factory, the runs are split into `jobs`
    interleaved shards, each run in a worker process started with `spawn`
    (the parent holds Rust threads, so `fork` is never used); the factory
    and the scenario are pickled to reach them, so the factory must be a
    module-level function or a picklable object (a lambda or a nested
    function raises `TypeError` saying so), and a script must guard its
    entry point with `if __name__ == "__main__":` (a spawned worker
    imports the main module). Ctrl-C stops every worker and raises
    `KeyboardInterrupt`.

    Returns an `McResult`. Raises `ScenarioError` for a scenario without a
    `[montecarlo]` table or with an invalid one, `TypeError` / `ValueError`
    for bad arguments, and whatever your factory or controller raises.
    """
    if controller is None or jobs is None or jobs == 1:
        return _core.mc(
            scenario, runs, seed, jobs=jobs, shard=shard, controller=controller, compare=compare, label=label
        )
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise ValueError(f"jobs = {jobs!r}: worker processes, a whole number >= 1")
    cores = _os.cpu_count() or 1
    if jobs > 4 * cores:
        raise ValueError(
            f"jobs = {jobs}: must be at most {4 * cores} worker processes (4 per core, {cores} cores here; "
            "more only add switching)"
        )
    try:
        _pickle.dumps(controller)
    except Exception as e:
        raise TypeError(
            f"jobs = {jobs}: the controller factory {controller!r} cannot be pickled ({e}), but worker "
            "processes receive it pickled: define it at module level (not a lambda, a nested function or "
            "an object holding one), or run with jobs=1"
        ) from e
    whole, parts = _sub_shards(shard, jobs, runs)
    tasks = [(scenario, runs, seed, part, controller, compare, label) for part in parts]
    started = _time.perf_counter()
    pool = _multiprocessing.get_context("spawn").Pool(len(parts))
    try:
        results = pool.map_async(_campaign_part, tasks, chunksize=1).get()
    except BaseException:
        pool.terminate()
        pool.join()
        raise
    pool.close()
    pool.join()
    return _core._join_shards(results, whole, len(parts), _time.perf_counter() - started)

