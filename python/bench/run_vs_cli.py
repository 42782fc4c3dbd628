"""Wall time of `at.run("paper", controller="adrc")` (timed inside Python)
against the CLI process `auvtrack run paper --controller adrc --no-plots`,
interleaved, N rounds each; prints medians and steps/s.

    python python/bench/run_vs_cli.py [--cli target/release/auvtrack] [--rounds 15]
"""

from __future__ import annotations

import argparse
import pathlib
import statistics
import subprocess
import tempfile
import time

import auvtrack as at

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--cli", default=str(ROOT / "target" / "release" / "auvtrack"))
    p.add_argument("--rounds", type=int, default=15)
    args = p.parse_args()
    sc = at.Scenario.builtin("paper")
    steps = at.run(sc, controller="adrc").samples  # warm up, and the step count
    py, cli = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for _ in range(args.rounds):
            t0 = time.perf_counter()
            subprocess.run(
                [args.cli, "run", "paper", "--controller", "adrc", "--no-plots", "--quiet",
                 "--out", f"{tmp}/cli"],
                check=True,
            )
            cli.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            at.run("paper", controller="adrc")
            py.append(time.perf_counter() - t0)
    mp, mc = statistics.median(py), statistics.median(cli)
    print(f"rounds {args.rounds}, {steps} control periods per run")
    print(f"at.run  median {mp * 1e3:.1f} ms  ({steps / mp:,.0f} steps/s)  min {min(py) * 1e3:.1f} ms")
    print(f"CLI     median {mc * 1e3:.1f} ms  ({steps / mc:,.0f} steps/s)  min {min(cli) * 1e3:.1f} ms")
    print(f"ratio at.run / CLI: median {mp / mc:.2f}, min {min(py) / min(cli):.2f}")


if __name__ == "__main__":
    main()
