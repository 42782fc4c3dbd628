"""Cost of a campaign of your own Python controller: `at.mc(scenario,
controller=factory)` with jobs=1 and jobs=2 against the same controller's
single runs summed in one process (`at.run(scenario.draw(seed, i),
controller=factory(draw))` for i = 0 … N − 1, each timed around the call).
The controller is the built-in ADRC as a Python object
(`at.BuiltinController`), so every control period crosses into Python.
The three are measured in turn, `--rounds` times (interleaved, so that a
change in the machine's load hits all three); prints each round's walls
and ratios and the median ratios.

    python python/bench/user_campaign.py [--runs 200] [--rounds 3] [--scenario paper-mc]
"""

from __future__ import annotations

import argparse
import statistics
import time

import auvtrack as at


def factory(draw):
    return at.BuiltinController("adrc", draw)


def singles(sc: at.Scenario, runs: int, seed: int) -> float:
    """The single runs' walls summed (each timed around `at.run`)."""
    total = 0.0
    for i in range(runs):
        draw = sc.draw(seed, i)
        controller = factory(draw)
        t0 = time.perf_counter()
        at.run(draw, controller=controller)
        total += time.perf_counter() - t0
    return total


def campaign(sc: at.Scenario, runs: int, seed: int, jobs: int) -> float:
    t0 = time.perf_counter()
    c = at.mc(sc, runs=runs, seed=seed, jobs=jobs, controller=factory)
    wall = time.perf_counter() - t0
    assert c.runs_completed == runs
    return wall


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=200)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--scenario", default="paper-mc")
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args()
    sc = at.Scenario.builtin(a.scenario)
    print(f"{a.scenario}, {a.runs} runs of a Python controller (BuiltinController('adrc')):")
    ratios: dict = {1: [], 2: []}
    for k in range(a.rounds):
        alone = singles(sc, a.runs, a.seed)
        walls = {jobs: campaign(sc, a.runs, a.seed, jobs) for jobs in (1, 2)}
        print(f"  round {k + 1}: single runs summed {alone:7.2f} s, at.mc jobs=1 {walls[1]:7.2f} s "
              f"({walls[1] / alone:.2f}x), jobs=2 {walls[2]:7.2f} s ({walls[2] / alone:.2f}x)")
        for jobs in (1, 2):
            ratios[jobs].append(walls[jobs] / alone)
    for jobs in (1, 2):
        print(f"  median at.mc jobs={jobs} / single runs: {statistics.median(ratios[jobs]):.2f}x")


if __name__ == "__main__":
    main()
