"""Trim and linearisation of a scenario's vehicle (docs/model.md §22).

`trim` finds the equilibrium of a steady run (straight and level, a steady
climb or descent, a steady turn); `linearize` gives the Jacobians
A = df/dx, B = df/du at a state and input, and C = [I 0], D = 0 for the
measured states. The mathematics is auvtrack-core's (`auvtrack_core::linear`).

Which model and which inputs:

* WL-II (`vehicle.kind = "wl2"`): the 5-DOF model of docs/model.md §3-§4,
  ten states (x y z theta psi u v w q r), inputs (tau_u, tau_q, tau_r)
  [N, N m, N m]; `model="true"` is the simulated plant (nominal x true
  factors), `model="nominal"` the controllers' model. Jacobians analytic.
* REMUS 100 (`vehicle.kind = "remus100"`, or a `Remus100` object):
  `model="true"` is the 6-DOF vehicle with its fifteen states (the twelve
  rigid-body states and the actuator states delta_r, delta_s, n) and the
  actuator-level inputs: the commands (delta_r, delta_s, n) [rad, rad, rpm]
  through the first-order lags; outputs are the twelve rigid-body states.
  `model="nominal"` is the τ-level view: the controllers' 5-DOF nominal
  model of docs/remus100.md §7 with inputs (tau_u, tau_q, tau_r). Jacobians
  by central differences (step eps^(1/3) max(1, |v|), halved and combined
  so the |v| v drag terms at v = 0 cost no accuracy).

Calm water: the scenario's disturbance and current are not part of the
trim or the linearisation.
"""

from __future__ import annotations

from typing import NamedTuple, Optional, Tuple

import numpy as np
import numpy.typing as npt

from . import _core

__all__ = ["Trim", "Linearization", "trim", "linearize"]


class Trim(NamedTuple):
    """An equilibrium: the state (positions x, y, z and psi at 0) and the
    inputs that hold it, with their names."""

    state: npt.NDArray[np.float64]
    inputs: npt.NDArray[np.float64]
    state_names: Tuple[str, ...]
    input_names: Tuple[str, ...]


class Linearization(NamedTuple):
    """dx/dt = A dx + B du, y = C dx + D du about a point."""

    A: npt.NDArray[np.float64]
    B: npt.NDArray[np.float64]
    C: npt.NDArray[np.float64]
    D: npt.NDArray[np.float64]
    state_names: Tuple[str, ...]
    input_names: Tuple[str, ...]
    output_names: Tuple[str, ...]


def trim(
    scenario_or_vehicle: object,
    speed: float,
    pitch: Optional[float] = None,
    depth_rate: Optional[float] = None,
    turn_rate: float = 0.0,
    model: str = "true",
) -> Trim:
    """The equilibrium of a steady run.

    Parameters
    ----------
    scenario_or_vehicle : Scenario, str, os.PathLike or Remus100
        The vehicle of a scenario (built-in name or file), or a `Remus100`.
    speed : float
        Surge velocity u [m/s] (> 0).
    pitch : float, optional
        Pitch angle theta [rad], |theta| < pi/2; the depth rate follows.
    depth_rate : float, optional
        dz/dt [m/s], positive down (descending); theta follows. Without
        `pitch` or `depth_rate` the run is level (dz/dt = 0). Not both.
    turn_rate : float
        dpsi/dt [rad/s]; 0 runs straight.
    model : {"true", "nominal"}
        The simulated vehicle or the controllers' nominal 5-DOF model
        (see the module docstring for the states and inputs of each).

    Returns
    -------
    Trim
        Every derivative but those of x, y, z and psi is zero to 1e-11;
        dpsi/dt equals `turn_rate`, dz/dt `depth_rate`.

    Raises
    ------
    ValueError
        When no equilibrium is found (the message gives the residual left
        and its equation, e.g. a speed beyond full propeller speed), or
        for an invalid argument.
    """
    state, inputs, sn, un = _core._trim(
        scenario_or_vehicle, speed, pitch, depth_rate, turn_rate, model
    )
    return Trim(state, inputs, tuple(sn), tuple(un))


def linearize(
    scenario_or_vehicle: object,
    state: npt.ArrayLike,
    inputs: npt.ArrayLike,
    model: str = "true",
) -> Linearization:
    """The linearisation at a state and input (e.g. a `Trim`'s).

    Parameters
    ----------
    scenario_or_vehicle : Scenario, str, os.PathLike or Remus100
        As for `trim`.
    state, inputs : array_like
        In the order of the model's `state_names` and `input_names` (those
        of `trim` with the same `model`).
    model : {"true", "nominal"}
        As for `trim`.

    Returns
    -------
    Linearization
        A (n x n), B (n x m), C (p x n), D (p x m) as float64 arrays and
        the names; the outputs are the measured states (all ten of the
        5-DOF model, the twelve rigid-body states of REMUS 100).

    Raises
    ------
    ValueError
        For a length that is not the model's, a state or input that is not
        finite, and a pitch theta at or beyond +-pi/2 (the Euler kinematics'
        singularity, the bound `trim` puts on `pitch`), naming the entry
        and its value.
    """
    a, b, c, d, sn, un, yn = _core._linearize(
        scenario_or_vehicle,
        [float(v) for v in np.asarray(state, dtype=float).ravel()],
        [float(v) for v in np.asarray(inputs, dtype=float).ravel()],
        model,
    )
    return Linearization(a, b, c, d, tuple(sn), tuple(un), tuple(yn))
