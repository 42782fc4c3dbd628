"""Cost of a campaign of your own Python controller: `at.mc(scenario,
controller=factory)` with jobs=1 and jobs=2 against the same controller's
single runs summed in one process (`at.run(scenario.draw(seed, i),
controller=factory(draw))` for i = 0 … N − 1, each timed around the call).
The controller is the built-in ADRC as a Python object
(`at.BuiltinController`), so every control period crosses into Python.
Prints the walls and the ratios.

    python python/bench/user_campaign.py [--runs 200] [--scenario paper-mc]
"""

from __future__ import annotations

import argparse
import time

import auvtrack as at


def factory(draw):
    return at.BuiltinController("adrc", draw)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=200)
    p.add_argument("--scenario", default="paper-mc")
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args()
    sc = at.Scenario.builtin(a.scenario)
    singles = 0.0
    for i in range(a.runs):
        draw = sc.draw(a.seed, i)
        controller = factory(draw)
        t0 = time.perf_counter()
        at.run(draw, controller=controller)
        singles += time.perf_counter() - t0
    walls = {}
    for jobs in (1, 2):
        t0 = time.perf_counter()
        c = at.mc(sc, runs=a.runs, seed=a.seed, jobs=jobs, controller=factory)
        walls[jobs] = time.perf_counter() - t0
        assert c.runs_completed == a.runs
    print(f"{a.scenario}, {a.runs} runs of a Python controller (BuiltinController('adrc')):")
    print(f"  single runs summed (one process) {singles:8.2f} s")
    for jobs, wall in walls.items():
        print(f"  at.mc jobs={jobs}                  {wall:8.2f} s  ({wall / singles:.2f}x the single runs)")


if __name__ == "__main__":
    main()
