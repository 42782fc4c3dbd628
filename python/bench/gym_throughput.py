"""Throughput of the Gymnasium environments (`auvtrack.gym`), in env-steps
per second: the vector env with N WL-II vehicles and uniform random
actions (autoresets included, counted), the unwrapped single env, both in
direct and residual (ADRC) mode, against a pure-Python loop over
`at.Simulation.step(command=...)` doing the same work (observation from the
simulation's properties, a random command, reward, reset on the end).
Each case runs for about `--seconds`; medians over `--rounds`, interleaved.
Also the cost of a reset.

    python python/bench/gym_throughput.py [--num-envs 256] [--rounds 5] [--seconds 2]
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np

import auvtrack as at
import auvtrack.gym as ag


def vector(scenario, num_envs, seconds, **kwargs):
    env = ag.TrackingVectorEnv(scenario, num_envs=num_envs, **kwargs)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (64, num_envs, 3)).astype(np.float32)
    steps = ends = 0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        for a in actions:
            _, _, term, trunc, _ = env.step(a)
            ends += int(np.count_nonzero(term | trunc))
        steps += len(actions) * num_envs
    return steps / (time.perf_counter() - t0), ends / steps


def single(scenario, seconds, **kwargs):
    env = ag.TrackingEnv(scenario, **kwargs)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (4096, 3)).astype(np.float32)
    steps = ends = 0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        for a in actions:
            _, _, term, trunc, _ = env.step(a)
            if term or trunc:
                env.reset()
                ends += 1
        steps += len(actions)
    return steps / (time.perf_counter() - t0), ends / steps


def python_loop(scenario, seconds):
    """What an environment written in Python over `at.Simulation` does per step."""
    sim = at.Simulation(scenario)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (4096, 3)) * np.array([800.0, 150.0, 200.0])
    steps = ends = 0
    run = 0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        for a in actions:
            sim.step(command=(a[0], a[1], a[2]))
            e, kb = sim.measured_errors, sim.kb
            obs = np.concatenate([e, sim.measured[5:], e / kb, [kb]]).astype(np.float32)
            rho = math.sqrt(float(sim.errors @ sim.errors)) / kb
            _reward = 1.0 - rho * rho
            if sim.done or rho >= 1.0:
                run += 1
                sim.reset(seed=0, run=run)
                ends += 1
        steps += len(actions)
    del obs
    return steps / (time.perf_counter() - t0), ends / steps


def reset_cost(scenario, n=2000):
    env = ag.TrackingEnv(scenario)
    t0 = time.perf_counter()
    for i in range(n):
        env.reset(seed=i)
    return (time.perf_counter() - t0) / n


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--num-envs", type=int, default=256)
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--seconds", type=float, default=2.0)
    p.add_argument("--scenario", default="paper")
    args = p.parse_args()
    sc, n, s = args.scenario, args.num_envs, args.seconds
    cases = {
        f"vector env N={n}, direct": lambda: vector(sc, n, s),
        f"vector env N={n}, residual adrc": lambda: vector(sc, n, s, base="adrc"),
        "single env (unwrapped), direct": lambda: single(sc, s),
        "single env (unwrapped), residual adrc": lambda: single(sc, s, base="adrc"),
        "Python loop over at.Simulation.step": lambda: python_loop(sc, s),
    }
    rates = {name: [] for name in cases}
    ends = {}
    for _ in range(args.rounds):
        for name, f in cases.items():
            rate, end_share = f()
            rates[name].append(rate)
            ends[name] = end_share
    print(f"scenario {sc}, {args.rounds} rounds of ~{s} s each, random actions")
    for name, r in rates.items():
        print(
            f"{name:40s} median {statistics.median(r):12,.0f} env-steps/s"
            f"  (max {max(r):12,.0f}; episodes ended per step {ends[name]:.4f})"
        )
    print(f"reset (draw + new episode): {reset_cost(sc) * 1e6:.1f} µs on {sc}, "
          f"{reset_cost('paper-mc') * 1e6:.1f} µs on paper-mc")


if __name__ == "__main__":
    main()
