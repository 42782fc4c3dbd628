"""A Monte Carlo campaign of your own controller as shards on a
dask.distributed cluster, merged exactly as `auvtrack mc merge` does.

    pip install ./python "dask[distributed]"
    python examples/python/dask_campaign.py [scenario] [runs] [shards]
    # e.g. python examples/python/dask_campaign.py paper-mc 200 8

The controller is a factory `factory(draw) -> controller` (here
`adrc_factory`, the built-in ADRC as a Python controller: put your own
law there), run beside the built-in ADRC on every draw (`compare=["adrc"]`).

Shard k of m runs the campaign indices i with i mod m = k - 1 (each run
draws from the seed's stream at its own index, so a shard's runs are the
single-process campaign's runs); `at.merge_mc` combines the shards into
the same summary, byte for byte. Here the cluster is a `LocalCluster` (one
single-threaded worker process per core); on a real cluster pass its
scheduler address instead (`campaign(..., address="tcp://host:8786")`):
the code is the same. Scenarios and results pickle, so they travel to the
workers and back (dask pickles the factory with cloudpickle, so it may
even be a lambda); each worker needs the `auvtrack` package installed.
"""

from __future__ import annotations

import sys
import time
from typing import Any, Callable, Optional, Sequence

import auvtrack as at


def adrc_factory(draw: at.Scenario) -> at.BuiltinController:
    """A fresh controller for one run, built from its draw (`draw.seed`,
    `draw.run` say which): replace it with your own controller."""
    return at.BuiltinController("adrc", draw)


def campaign(scenario, runs: int, seed: int, shards: int, address: Optional[str] = None,
             workers: Optional[int] = None, controller: Optional[Callable[[at.Scenario], Any]] = None,
             compare: Optional[Sequence[str]] = None) -> at.McResult:
    """Run `runs` draws of `scenario` (a Scenario, built-in name or path)
    with `seed`, as `shards` dask tasks, and merge them; `controller` and
    `compare` as in `at.mc`."""
    from dask.distributed import Client, LocalCluster

    sc = scenario if isinstance(scenario, at.Scenario) else at.Scenario.builtin(scenario) \
        if scenario in at.builtin_scenarios() else at.Scenario.from_file(scenario)
    cluster = None
    if address is None:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        address = cluster
    try:
        with Client(address) as client:
            # at.mc pickles by reference (auvtrack.mc): the workers import it.
            futures = [
                client.submit(at.mc, sc, runs=runs, seed=seed, jobs=1, shard=(k, shards),
                              controller=controller, compare=compare, pure=False)
                for k in range(1, shards + 1)
            ]
            parts = client.gather(futures)
    finally:
        if cluster is not None:
            cluster.close()
    return at.merge_mc(parts)


def main(scenario: str = "paper-mc", runs: str = "40", shards: str = "4") -> None:
    t0 = time.perf_counter()
    merged = campaign(scenario, int(runs), seed=1, shards=int(shards), controller=adrc_factory,
                      compare=["adrc"])
    wall = time.perf_counter() - t0
    s = merged.summary["controllers"]
    print(f"{scenario}: {merged.runs_completed} runs in {int(shards)} shards, {wall:.1f} s wall")
    for name, c in s.items():
        print(f"  {name}: finished {c.get('finished')}")


if __name__ == "__main__":
    main(*sys.argv[1:])
