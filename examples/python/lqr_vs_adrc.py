"""An LQR designed with python-control from auvtrack's own trim and
linearisation, run beside the built-in backstepping ADRC.

    pip install ./python control
    python examples/python/lqr_vs_adrc.py [--runs N] [--jobs J]

The design, step by step (docs/model.md §22):
  1. `at.trim(sc, speed=1, model="nominal")`: straight-and-level cruise of
     the controllers' nominal 5-DOF model (what a designer knows, not the
     simulated plant with its modelling errors);
  2. `at.linearize(...)` there: A (10 x 10) and B (10 x 3) in the states
     (x y z theta psi u v w q r) and inputs (tau_u, tau_q, tau_r);
  3. `control.lqr(A, B, Q, R)` with Bryson's rule (Q = 1/max error²,
     R = 1/max input²);
  4. the law tau = tau_ff - K delta, with delta the errors against the
     reference in the path frame (heading psi_d: along-, cross-track and
     depth error, attitude and rate errors) and tau_ff the nominal trim of
     the steady run the reference asks for (`at.trim` with its speed,
     depth rate and turn rate).

The comparison is a `paper-mc` campaign of both controllers on the same
draws: `at.mc(controller=factory, compare=["adrc"])`, the factory building
each run's LQR from its drawn scenario (one gain for all: it is designed on
the nominal model, which the draws do not change).
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import auvtrack as at

try:
    import control
except ImportError:  # pragma: no cover - the test skips without it
    control = None


def wrap(a: float) -> float:
    """The angle a [rad] in [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def design(scenario: at.Scenario, speed: float = 1.0) -> np.ndarray:
    """The LQR gain K (3 x 10) at the nominal model's level cruise."""
    t = at.trim(scenario, speed=speed, model="nominal")
    lin = at.linearize(scenario, t.state, t.inputs, model="nominal")
    # Bryson: position 0.1 m, angles 0.1 rad, speed 0.2 m/s, v w 0.5 m/s,
    # rates 0.1 rad/s; inputs 300 N, 60 N m, 60 N m.
    q = np.array([0.1, 0.1, 0.1, 0.1, 0.1, 0.2, 0.5, 0.5, 0.1, 0.1]) ** -2.0
    r = np.array([300.0, 60.0, 60.0]) ** -2.0
    k, _, _ = control.lqr(lin.A, lin.B, np.diag(q), np.diag(r))
    return np.asarray(k)


class Lqr:
    """tau = tau_ff - K delta (see the module docstring)."""

    def __init__(self, scenario: at.Scenario, gain: np.ndarray):
        self.scenario = scenario
        self.k = gain
        self.feedforward = None

    def step(self, t, measured, ref):
        if self.feedforward is None:
            # The steady run this reference asks for, on the nominal model.
            self.feedforward = at.trim(self.scenario, speed=ref.ud, depth_rate=ref.dzd,
                                       turn_rate=ref.dpsi_d, model="nominal").inputs
        x, y, z, theta, psi, u, v, w, q, r = measured
        c, s = math.cos(ref.psi_d), math.sin(ref.psi_d)
        ex, ey = x - ref.xd, y - ref.yd
        delta = np.array([
            c * ex + s * ey, -s * ex + c * ey, z - ref.zd,
            theta - ref.theta_d, wrap(psi - ref.psi_d),
            u - ref.ud * math.cos(ref.theta_d), v, w,
            q - ref.dtheta_d, r - ref.dpsi_d * math.cos(theta),
        ])
        tau = self.feedforward - self.k @ delta
        return (float(tau[0]), float(tau[1]), float(tau[2]))


class LqrFactory:
    """factory(draw) -> the LQR of that draw (a module-level class, so that
    it pickles for worker processes)."""

    def __init__(self, gain: np.ndarray):
        self.gain = gain

    def __call__(self, draw: at.Scenario) -> Lqr:
        return Lqr(draw, self.gain)


def compare(runs: int = 4, seed: int = 1, jobs=None) -> at.McResult:
    """The campaign of the LQR (label "lqr") beside the ADRC on `runs`
    draws of `paper-mc`."""
    campaign = at.Scenario.builtin("paper-mc")
    return at.mc(campaign, runs=runs, seed=seed, jobs=jobs, label="lqr",
                 controller=LqrFactory(design(campaign)), compare=["adrc"])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", type=int, default=20)
    p.add_argument("--jobs", type=int, default=None)
    args = p.parse_args()
    if control is None:
        raise SystemExit("this example needs python-control: pip install control")
    k = design(at.Scenario.builtin("paper-mc"))
    print("LQR gain K (rows tau_u, tau_q, tau_r; columns x y z theta psi u v w q r):")
    print(np.array2string(k, precision=3, suppress_small=True))
    c = compare(args.runs, jobs=args.jobs)
    runs = c.runs
    for name in ("lqr", "adrc"):
        mine = runs["controller"] == name
        done = mine & (runs["end"] == "finished")
        rmse = np.median(runs["rmse_norm"][done]) if done.any() else float("nan")
        print(f"{name:4s}: {int(done.sum())} of {int(mine.sum())} runs finished, "
              f"median RMSE |e| of those {rmse:.4g} m")


if __name__ == "__main__":
    main()
