"""A user-written PD-type depth-and-heading controller, in plain Python,
run beside the built-in backstepping ADRC on the `paper` and `current`
scenarios (same plant, disturbances, current, actuators, sensors and
metrics: only the control law differs).

    pip install ./python matplotlib
    python examples/python/pd_vs_adrc.py            # writes pd_vs_adrc.png

The PD law (units SI; nominal model from the scenario):
  along-/cross-track errors of the reference point in the path frame
  (heading psi_d); surge: speed U_d plus k_s times the along-track error,
  tracked with a P term, the nominal drag fed forward;
  depth: pitch command theta_d + atan(k_z (z - z_d)), tracked with a PD
  law on theta and q, the restoring moment fed forward;
  heading: yaw command psi_d - atan(k_y e_cross), tracked with PD on psi
  and r.
It has no observer and no barrier: the ADRC's RLESOs estimate and cancel
the lumped disturbance, the PD law only rejects it through its gains.
"""

from __future__ import annotations

import math
import sys

import numpy as np

import auvtrack as at


def wrap(a: float) -> float:
    """The angle a [rad] in [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class DepthHeadingPD:
    """PD-type depth and heading control with a surge-speed loop."""

    def __init__(self, scenario: at.Scenario, k_s=0.3, k_u=1.0, k_z=0.5, k_y=0.5,
                 kp_theta=2.0, kd_theta=2.5, kp_psi=2.0, kd_psi=2.5):
        n = lambda key: scenario[f"model.nominal.{key}"]  # noqa: E731
        self.m11, self.d11, self.du2 = n("m11"), n("d11"), n("du2")
        self.m55, self.m66, self.gm = n("m55"), n("m66"), n("gm")
        self.k_s, self.k_u, self.k_z, self.k_y = k_s, k_u, k_z, k_y
        self.kp_theta, self.kd_theta = kp_theta, kd_theta
        self.kp_psi, self.kd_psi = kp_psi, kd_psi
        self.e_along = self.e_cross = self.e_z = 0.0

    def step(self, t, measured, ref):
        x, y, z, theta, psi, u, v, w, q, r = measured
        c, s = math.cos(ref.psi_d), math.sin(ref.psi_d)
        self.e_along = c * (ref.xd - x) + s * (ref.yd - y)
        self.e_cross = -s * (ref.xd - x) + c * (ref.yd - y)
        self.e_z = ref.zd - z
        # Surge: desired speed plus the along-track correction [m/s].
        u_cmd = ref.ud + self.k_s * self.e_along
        tau_u = self.m11 * (self.k_u * (u_cmd - u) + ref.dud) + self.d11 * u + self.du2 * u * abs(u)
        # Depth: nose down (theta < 0) to go deeper (z_d > z).
        theta_cmd = ref.theta_d - math.atan(self.k_z * self.e_z)
        tau_q = self.m55 * (-self.kp_theta * (theta - theta_cmd) - self.kd_theta * (q - ref.dtheta_d)) \
            + self.gm * math.sin(theta)
        # Heading: turn toward the path (cross-track error to the left = +).
        psi_cmd = ref.psi_d + math.atan(self.k_y * self.e_cross)
        tau_r = self.m66 * (-self.kp_psi * wrap(psi - psi_cmd) - self.kd_psi * (r - ref.dpsi_d))
        return (tau_u, tau_q, tau_r)

    def telemetry(self):
        return {"e_along": self.e_along, "e_cross": self.e_cross, "e_depth": self.e_z}


def main(out: str = "pd_vs_adrc.png") -> None:
    runs = {}
    for name in ("paper", "current"):
        sc = at.Scenario.builtin(name)
        runs[name] = {"ADRC": at.run(sc, controller="adrc"), "PD": at.run(sc, controller=DepthHeadingPD(sc))}
        for label, r in runs[name].items():
            m = r.metrics
            print(f"{name:8s} {label:5s} end={r.end:9s} rmse |e| = {m['rmse_norm']:.4g} m, "
                  f"max |z - z_d| after the transient = {m['max_abs_z_ss']:.4g} m, "
                  f"∫|tau_u| dt = {m['iabs_tau_u']:.4g} N s")
    try:
        import matplotlib
    except ImportError:
        print("matplotlib not installed: no figure")
        return
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for ax, (name, pair) in zip(axes, runs.items()):
        for label, r in pair.items():
            e = np.sqrt((r["x"] - r["xd"]) ** 2 + (r["y"] - r["yd"]) ** 2 + (r["z"] - r["zd"]) ** 2)
            ax.semilogy(r.t, e, label=label)
        ax.set_title(f"scenario `{name}`")
        ax.set_ylabel("|p - p_d| [m]")
        ax.legend()
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main(*sys.argv[1:])
