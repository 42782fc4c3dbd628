"""Sweep the ADRC's surge-channel gain k1 on the `paper` scenario and plot
how the tracking error and the control effort change (matplotlib); gains
whose run ended early (the pitch limit, from k1 ≈ 0.8 on) are shaded.

    pip install ./python matplotlib
    python examples/python/gain_sweep.py            # writes gain_sweep.png

Each point is one 150 s run on the Rust loop (about 30 ms each); the
scenario is changed by key path, validated like a file.
"""

from __future__ import annotations

import sys

import numpy as np

import auvtrack as at


def main(out: str = "gain_sweep.png") -> None:
    base = at.Scenario.builtin("paper")
    gains = np.linspace(0.1, 1.0, 10)
    rmse, effort, ends = [], [], []
    for k1 in gains:
        r = at.run(base.with_values({"controller.gains.k1": float(k1)}), controller="adrc")
        rmse.append(r.metrics["rmse_norm"])
        effort.append(r.metrics["iabs_tau_u"])
        ends.append(r.end)
        print(f"k1 = {k1:.2f}: rmse |e| = {rmse[-1]:.4g} m, ∫|tau_u| = {effort[-1]:.4g} N s, {r.end}")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = np.array([e == "finished" for e in ends])
    rmse, effort = np.array(rmse), np.array(effort)
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(gains[ok], rmse[ok], "o-", label="RMSE of |e| after the transient [m]")
    ax.set_xlabel("k1 [1/s]")
    ax.set_ylabel("RMSE |e| [m]")
    ax2 = ax.twinx()
    ax2.plot(gains[ok], effort[ok], "s--", color="tab:red", label="∫|tau_u| dt [N s]")
    for k1, end in zip(gains[~ok], np.array(ends)[~ok]):
        ax.axvspan(k1 - 0.05, k1 + 0.05, color="0.9")
        ax.text(k1, ax.get_ylim()[0], end.replace("_", " "), rotation=90, va="bottom", ha="center", fontsize=8)
    ax2.set_ylabel("∫|tau_u| dt [N s]")
    default = base["controller.gains.k1"]
    ax.axvline(default, color="grey", lw=0.8)
    ax.set_title(f"paper scenario, ADRC: surge gain k1 (default {default})")
    fig.legend(loc="upper center", bbox_to_anchor=(0.5, 0.9))
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(*sys.argv[1:])
