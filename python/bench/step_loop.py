"""Cost of owning the loop in Python: a `while not sim.done: sim.step()`
loop over `at.Simulation("paper", "adrc")` (and with a command from
Python each period, no controller), against `at.run("paper",
controller="adrc")`, the same run on the Rust loop, interleaved, N rounds.
Prints µs per control period (medians) and the Python loop's cost over
the Rust loop.

    python python/bench/step_loop.py [--rounds 15]
"""

from __future__ import annotations

import argparse
import statistics
import time

import auvtrack as at


def stepped(sc: at.Scenario) -> int:
    sim = at.Simulation(sc, "adrc")
    n = 0
    while not sim.done:
        sim.step()
        n += 1
    sim.result()
    return n


def commanded(sc: at.Scenario) -> int:
    sim = at.Simulation(sc)
    command = (100.0, 0.0, 0.0)
    n = 0
    while not sim.done:
        sim.step(command)
        n += 1
    sim.result()
    return n


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--rounds", type=int, default=15)
    args = p.parse_args()
    sc = at.Scenario.builtin("paper")
    cases = {
        "at.run adrc (Rust loop)": lambda: at.run(sc, controller="adrc").samples,
        "Python loop of step(), adrc": lambda: stepped(sc),
        "Python loop of step(command)": lambda: commanded(sc),
    }
    steps = {name: f() for name, f in cases.items()}  # warm up
    times = {name: [] for name in cases}
    for _ in range(args.rounds):
        for name, f in cases.items():
            t0 = time.perf_counter()
            f()
            times[name].append(time.perf_counter() - t0)
    per = {name: statistics.median(ts) / steps[name] * 1e6 for name, ts in times.items()}
    print(f"rounds {args.rounds}, {steps['at.run adrc (Rust loop)']} control periods per run (paper)")
    for name, us in per.items():
        print(f"{name:30s} median {us:5.2f} µs/period  (min {min(times[name]) / steps[name] * 1e6:.2f})")
    base = per["at.run adrc (Rust loop)"]
    print(f"Python loop of step() over the Rust loop: {per['Python loop of step(), adrc'] - base:+.2f} µs/period")


if __name__ == "__main__":
    main()
