"""Cost of a controller of your own: `at.run("paper", controller=obj)`
where obj.step returns constants, timed inside Python (plant, the call,
the conversions of measured and reference, recording and metrics all
included), against the built-in ADRC's at.run, interleaved, N rounds.
Prints µs per control period and steps/s (medians).

    python python/bench/controller_speed.py [--rounds 15]
"""

from __future__ import annotations

import argparse
import statistics
import time

import auvtrack as at


class Constant:
    """The cheapest controller: the same command every period."""

    def step(self, t, measured, reference):
        return (100.0, 0.0, 0.0)


class ConstantObserved(Constant):
    """Constant, with observe and a telemetry column too."""

    def observe(self, applied):
        pass

    def telemetry(self):
        return {"one": 1.0}


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--rounds", type=int, default=15)
    args = p.parse_args()
    sc = at.Scenario.builtin("paper")
    cases = {
        "python constant step": lambda: at.run(sc, controller=Constant()),
        "python step+observe+telemetry": lambda: at.run(sc, controller=ConstantObserved()),
        "built-in adrc": lambda: at.run(sc, controller="adrc"),
    }
    steps = {name: f().samples for name, f in cases.items()}  # warm up
    times = {name: [] for name in cases}
    for _ in range(args.rounds):
        for name, f in cases.items():
            t0 = time.perf_counter()
            f()
            times[name].append(time.perf_counter() - t0)
    print(f"rounds {args.rounds}, {steps['built-in adrc']} control periods per run (paper, 150 s at h = 0.01 s)")
    for name, ts in times.items():
        m = statistics.median(ts)
        n = steps[name]
        print(f"{name:31s} median {m * 1e3:6.1f} ms  {m / n * 1e6:5.2f} µs/period  {n / m:12,.0f} steps/s"
              f"  (min {min(ts) / n * 1e6:.2f} µs/period)")


if __name__ == "__main__":
    main()
