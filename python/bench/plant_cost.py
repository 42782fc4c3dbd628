"""Cost of a vehicle model written in Python (`run(..., plant=obj)`): the
paper's ADRC run on the built-in plant, on a Python model whose
`derivatives` returns a constant list (the binding's own cost: four calls
per control period, the state array written, the inputs tuple built, the
result read back), and on the 5-DOF model of docs/model.md written in plain
Python (python/tests/test_plant.py), interleaved, N rounds. Prints µs per
control period (medians).

    python python/bench/plant_cost.py [--rounds 5]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

import auvtrack as at

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests"))
from test_plant import FIELDS, FiveDof  # noqa: E402


class Still:
    """A vehicle that never moves (the ADRC loses it at the barrier after a
    few seconds: the cost per period counts the periods it ran): the
    binding's cost alone."""

    state_names = FIELDS

    def derivatives(self, t, state, inputs):
        return [0.0] * 10


def per_period(sc: at.Scenario, plant) -> float:
    t0 = time.perf_counter()
    r = at.run(sc, "adrc", plant=plant)
    return (time.perf_counter() - t0) / r.samples * 1e6


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--rounds", type=int, default=5)
    args = p.parse_args()
    sc = at.Scenario.builtin("paper")
    cases = {
        "built-in plant": lambda: per_period(sc, None),
        "Python model, constant derivatives": lambda: per_period(sc, Still()),
        "Python model, the 5-DOF equations": lambda: per_period(sc, FiveDof(sc)),
    }
    times = {name: [] for name in cases}
    for _ in range(args.rounds):
        for name, f in cases.items():
            times[name].append(f())
    for name, t in times.items():
        print(f"{name:40s} median {statistics.median(t):8.2f} µs per control period")


if __name__ == "__main__":
    main()
