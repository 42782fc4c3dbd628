"""Type stubs of the Rust extension module `auvtrack._core`.

The docstrings here (numpydoc style, with units) are the API reference:
the book's Python API page is generated from them
(scripts/gen-python-api.py), and CI checks these stubs against the built
module with mypy's stubtest. Units are SI: m, rad, m/s, rad/s, N, N m, s.
"""

import os
from typing import Any, Callable, Dict, Iterable, List, Literal, Mapping, Optional, Protocol, Sequence, Tuple, Union, final, overload

import numpy as np
import numpy.typing as npt

__version__: str
__all__ = [
    "__version__",
    "ScenarioError",
    "Scenario",
    "RunResult",
    "Reference",
    "McResult",
    "BuiltinController",
    "Simulation",
    "TrackingDifferentiator",
    "Rleso",
    "Remus100",
    "builtin_scenarios",
    "run",
    "mc",
    "merge_mc",
    "tune",
    "_join_shards",
    "_shard",
    "_internal_error",
    "_trim",
    "_linearize",
    "_TrackingEnv",
    "_TrackingVectorEnv",
]

ScenarioLike = Union["Scenario", str, "os.PathLike[str]"]
End = Literal["finished", "non_finite", "pitch_limit", "barrier_lost", "interrupted"]
FloatArray = npt.NDArray[np.float64]

class ScenarioError(ValueError):
    """A scenario that cannot be used: an unknown key, a wrong type or a
    broken rule. A `ValueError`.

    The message is the command line's: the source, the key path, the value
    and the rule (and "did you mean" for a misspelt key).
    """

def builtin_scenarios() -> List[str]:
    """The names of the built-in scenarios.

    Returns
    -------
    list of str
        `paper` first; each is accepted wherever a scenario is
        (`Scenario.builtin`, `run`, `mc`, `Simulation`).
    """

@final
class Scenario:
    """A validated scenario: every number of one study, in SI units.

    Build one with `Scenario.builtin`, `Scenario.from_file` or
    `Scenario.from_toml`; derive copies with `with_values` and `draw`.
    Scenarios compare equal when their resolved contents are equal, and
    pickle.
    """

    @staticmethod
    def builtin(name: str) -> Scenario:
        """The built-in scenario `name`.

        Parameters
        ----------
        name : str
            A name of `builtin_scenarios()`, e.g. "paper".

        Raises
        ------
        ScenarioError
            If there is no built-in scenario of that name.
        """
    @staticmethod
    def from_file(path: Union[str, "os.PathLike[str]"]) -> Scenario:
        """Read and validate a scenario TOML file as the command line does.

        Parameters
        ----------
        path : str or os.PathLike
            The file (a regular UTF-8 file of at most 16 MiB). A file
            without `name` is named after its stem.

        Raises
        ------
        ScenarioError
            If the file cannot be read or breaks a rule.
        """
    @staticmethod
    def from_toml(text: str) -> Scenario:
        """Parse and validate scenario TOML text.

        Parameters
        ----------
        text : str
            The TOML; omitted keys take the `paper` scenario's values, and
            a text without `name` is named "scenario".

        Raises
        ------
        ScenarioError
            If the text breaks a rule.
        """
    @property
    def name(self) -> str:
        """The scenario's name (the default output folder `runs/<name>`)."""
    @property
    def description(self) -> str:
        """The scenario's one-line description."""
    def to_toml(self) -> str:
        """The fully resolved scenario as TOML (angles in radians), as
        `scenario.toml` of an output folder holds it."""
    def to_dict(self) -> Dict[str, Any]:
        """The fully resolved scenario as nested dicts and lists (SI units)."""
    def __getitem__(self, key: str, /) -> Any:
        """The value at a key path.

        Parameters
        ----------
        key : str
            A key path as in a `[montecarlo]` table, e.g.
            "controller.gains.k1" or "disturbance.u.terms[0].amplitude".

        Returns
        -------
        Any
            The value in the key's SI unit (see the book's key reference).

        Raises
        ------
        KeyError
            If the scenario has no such key.
        """
    def with_values(self, values: Mapping[str, Union[float, str]]) -> Scenario:
        """A validated copy with new values at key paths.

        Parameters
        ----------
        values : mapping of str to float or str
            Key path to value, in the key's SI unit; an angle key also
            takes a string with its unit ("30 deg", "0.5 rad").

        Returns
        -------
        Scenario
            The copy, validated like a scenario file.

        Raises
        ------
        ScenarioError
            For an unknown key, a wrong type or a broken rule.
        """
    def draw(self, seed: int, run: int) -> Scenario:
        """Run `run` of a campaign seeded `seed`, as a plain scenario.

        Parameters
        ----------
        seed : int
            The campaign seed S (0 … 2^64 − 1).
        run : int
            The run index I (0 … 2^64 − 1).

        Returns
        -------
        Scenario
            This scenario with run I's drawn values and its sensor-noise
            seed (which depends on both); run alone it gives row I of the
            campaign's `runs.csv`. Without a `[montecarlo]` table: this
            scenario with that sensor seed.

        Raises
        ------
        ValueError
            For a seed or run outside 0 … 2^64 − 1 (naming it).
        """
    @property
    def seed(self) -> Optional[int]:
        """The campaign seed S of a scenario made by `draw(S, I)` (the
        draw a campaign's controller factory receives); `None` otherwise."""
    @property
    def run(self) -> Optional[int]:
        """The run index I of a scenario made by `draw(S, I)`; `None`
        otherwise."""
    def __eq__(self, other: object, /) -> bool:
        """Whether the two resolved scenarios are equal."""
    def _state(self) -> Any:
        """The state `pickle` stores (private)."""
    @staticmethod
    def _from_state(state: Any) -> Scenario:
        """Rebuild from `_state()` (private)."""

@final
class Reference:
    """The reference a controller of your own gets each control period.

    Position, velocity and acceleration of the trajectory in the earth
    frame (x north, y east, z down) [m, m/s, m/s²], the desired attitude
    [rad] and speed [m/s] derived from its tangent (docs/model.md §10) and
    the scenario's barrier kb(t) [m]. One object, updated in place every
    period: copy what you keep.
    """

    t: float
    """Sample time t_k = k h [s]."""
    xd: float
    """Desired x [m]."""
    yd: float
    """Desired y [m]."""
    zd: float
    """Desired depth z [m] (positive down)."""
    dxd: float
    """dx_d/dt [m/s]."""
    dyd: float
    """dy_d/dt [m/s]."""
    dzd: float
    """dz_d/dt [m/s]."""
    ddxd: float
    """d²x_d/dt² [m/s²]."""
    ddyd: float
    """d²y_d/dt² [m/s²]."""
    ddzd: float
    """d²z_d/dt² [m/s²]."""
    theta_d: float
    """Desired pitch atan2(-dz_d, rho_d) [rad]."""
    psi_d: float
    """Desired yaw atan2(dy_d, dx_d), wrapped to [-pi, pi) [rad] (the
    recorded `psi_d` column is its continuous branch)."""
    ud: float
    """Desired speed U_d = |dp_d/dt| [m/s] (not the built-in runs' `ud`
    column, which is their virtual surge control)."""
    dtheta_d: float
    """d theta_d/dt [rad/s]."""
    dpsi_d: float
    """d psi_d/dt [rad/s]."""
    dud: float
    """dU_d/dt [m/s²]."""
    ddtheta_d: float
    """d² theta_d/dt² [rad/s²]: the time derivative of the expression
    that gives `dtheta_d`, with the trajectory's third derivative
    (docs/model.md §10)."""
    ddpsi_d: float
    """d² psi_d/dt² [rad/s²]."""
    rho_d: float
    """Horizontal speed sqrt(dx_d² + dy_d²) [m/s]."""
    kb: float
    """The scenario's barrier bound kb(t) [m] (docs/model.md §12)."""
    dkb: float
    """d kb/dt [m/s]."""

class ControllerLike(Protocol):
    """What `run(controller=...)` and `Simulation` accept besides a name.

    Only `step` is required. Optional methods: `observe(applied)`, called
    after each period with the (tau_u, tau_q, tau_r) [N, N m, N m] that
    `actuators.observer_input` selects; `telemetry() -> dict[str, float]`,
    called once before the run (its keys name extra CSV columns) and after
    every `step`. Optional attribute `output`: "tau" (the default) or
    "inputs": then `step` returns the vehicle's own inputs, for REMUS 100
    (delta_r [rad], delta_s [rad], n [rpm]) through its lags and limits with
    the control allocation bypassed, for a vehicle model of your own those
    of its `input_names`.
    """

    def step(
        self, t: float, measured: npt.NDArray[np.float64], reference: Reference
    ) -> Sequence[float]:
        """The command for control period k, held over [t_k, t_k + h).

        Called once per control period, in order, at t = k h.

        Parameters
        ----------
        t : float
            The sample time t_k [s].
        measured : numpy.ndarray of float64
            The states in CSV order after the sensor model (x y z theta psi
            u v w q r for the 5-DOF vehicle; x y z phi theta psi u v w p q r
            for REMUS 100) [m, rad, m/s, rad/s]; one array updated in place
            every period.
        reference : Reference
            The reference at t_k.

        Returns
        -------
        sequence of float
            (tau_u [N], tau_q [N m], tau_r [N m]). A non-finite command
            ends the run with end = "non_finite"; an exception ends it and
            is re-raised with the sample time noted.
        """
    # Optional:
    # def observe(self, applied: Tuple[float, float, float]) -> None:
    #     after each period, with what actuators.observer_input selects
    #     (commanded, limited or applied) [N, N m, N m].
    # def telemetry(self) -> Dict[str, float]:
    #     called once before the run (its keys name the extra columns,
    #     its values are not recorded) and after every step.

class PlantLike(Protocol):
    """A vehicle model of your own, for `run(..., plant=...)`.

    `state_names` must hold the ten states `x y z theta psi u v w q r`
    (the controllers, the sensors and the metrics read them) and may add
    others (at most 64 states; no name of a column the loop records; each
    name non-empty, without comma, quote, space or line break, as a
    telemetry key; the same for `input_names`).
    Optional attributes: `input_names`, the body forces `tau_u tau_q tau_r` by
    default (after the scenario's actuator models), or three
    names of the model's own inputs (recorded as columns of those names:
    given every period by a controller with `output = "inputs"` or by
    `Simulation.step(inputs=...)`; a built-in controller is refused), and
    `initial_state` (one value per state; without it the scenario's
    `[initial]` ten states and zero elsewhere). The model
    runs on a 5-DOF scenario (`vehicle.kind = "wl2"`, whose `model.nominal`
    the built-in controllers are designed from); the scenario's
    `[disturbance]` and `[current]` act on the built-in plant only, so the
    model adds its own.
    """

    state_names: Sequence[str]

    def derivatives(
        self, t: float, state: npt.NDArray[np.float64], inputs: Tuple[float, float, float]
    ) -> Sequence[float]:
        """d state / dt at time `t` [s] under the held `inputs` (tau_u [N],
        tau_q [N m], tau_r [N m], or the model's own three).

        Called at every RK4 stage (t, t + h/2 twice, t + h of each of the
        `simulation.substeps` steps per control period), so it must depend
        on its arguments only. `state` is one float64 array updated in
        place at every call: copy what you keep. An exception ends the run
        and is re-raised with the time noted.
        """

@final
class RunResult:
    """One controller's run: its recorded columns, metrics and end.

    `r["x"]` and `r.t` are float64 NumPy arrays in SI units (m, rad, m/s,
    rad/s, N, N m, s); one row every `decimation` control periods plus the
    last sample, the floats of the command line's CSV. Pickles.
    """

    @property
    def columns(self) -> List[str]:
        """The column names, in the CSV's order (see the book's CSV column reference)."""
    def __getitem__(self, name: str, /) -> FloatArray:
        """The column `name` (float64 array, SI units); `KeyError` if absent."""
    def __contains__(self, name: str, /) -> bool:
        """Whether the run recorded the column `name`."""
    def __len__(self) -> int:
        """The number of recorded rows."""
    @property
    def t(self) -> FloatArray:
        """The sample times of the recorded rows [s]."""
    def to_dict(self) -> Dict[str, FloatArray]:
        """Every column as {name: float64 array} (SI units)."""
    def to_pandas(self) -> Any:
        """The columns as a pandas DataFrame, one column per name (needs pandas)."""
    @property
    def metrics(self) -> Dict[str, Union[float, bool, None]]:
        """The metrics of `metrics.json`: name to value in the metric's unit
        (see the book's metric reference); `None` where a window is empty."""
    @property
    def end(self) -> End:
        """How the run ended: "finished", "non_finite", "pitch_limit",
        "barrier_lost" or "interrupted"."""
    @property
    def detail(self) -> str:
        """What ended the run, in words (empty when finished)."""
    @property
    def end_time(self) -> float:
        """The time of the last simulated sample [s]."""
    @property
    def samples(self) -> int:
        """The number of control periods simulated."""
    @property
    def wall_seconds(self) -> float:
        """The wall time of the simulation loop [s]."""
    @property
    def controller(self) -> str:
        """Which controller ran: "adrc", "smc", "open_loop", "alos", or for
        a controller object of your own its `name` attribute ("python"
        without one)."""
    @property
    def scenario(self) -> Scenario:
        """The scenario that was run."""
    def save(
        self,
        dir: Union[str, "os.PathLike[str]"],
        plots: bool = True,
        report: bool = True,
        force: bool = False,
    ) -> "os.PathLike[str]":
        """Write the output folder `auvtrack run` writes for this run: the
        same files with the same bytes (`<controller>.csv`, `metrics.json`,
        `scenario.toml`, `README.md`, `manifest.json`, `figures/`,
        `report.html`), but for the manifest's timings and the folder's
        path shown in the report.

        Parameters
        ----------
        dir : str or os.PathLike
            The folder; it follows the command line's data-safety rules.
        plots : bool
            Draw the figures; False is `--no-plots` (and no report).
        report : bool
            Write `report.html`; False is `--no-report`.
        force : bool
            Replace a folder of another command or scenario (never files
            auvtrack did not write), as `--force`.

        Returns
        -------
        os.PathLike
            The folder written.

        Raises
        ------
        OSError
            The folder may not be written, or the figures or the report
            failed (the data are written then).
        """
    def _state(self) -> Any:
        """The state `pickle` stores (private)."""
    @staticmethod
    def _from_state(state: Any) -> RunResult:
        """Rebuild from `_state()` (private)."""

@final
class McResult:
    """The results of a Monte Carlo campaign, or of one shard of it.

    The rows of `runs.csv` and `summary.json` of `auvtrack mc`, in memory.
    Pickles, so shards can be computed in other processes and merged with
    `merge_mc`.
    """

    @property
    def runs(self) -> Dict[str, npt.NDArray[Any]]:
        """The `runs.csv` columns as arrays: run, controller, the drawn
        values (SI units), every metric, end, end_time [s], detail."""
    def to_pandas(self) -> Any:
        """`runs.csv` as a pandas DataFrame (needs pandas)."""
    @property
    def summary(self) -> Dict[str, Any]:
        """`summary.json` as a dict (statistics per controller and metric)."""
    @property
    def summary_json(self) -> str:
        """`summary.json` exactly as the command line writes it."""
    @property
    def envelope(self) -> Dict[str, npt.NDArray[Any]]:
        """The `envelope.csv` columns as arrays: t [s], and per controller
        the runs still going and p5, median, p95 of |e|/kb(t) [-]."""
    @property
    def scenario(self) -> Scenario:
        """The campaign's scenario."""
    @property
    def seed(self) -> int:
        """The campaign seed S."""
    @property
    def shard(self) -> Tuple[int, int]:
        """(k, m): shard k of m; (1, 1) for a whole campaign."""
    @property
    def runs_completed(self) -> int:
        """The number of runs completed (fewer than asked if interrupted)."""
    @property
    def wall_seconds(self) -> float:
        """The wall time of the campaign [s]."""
    @property
    def samples(self) -> int:
        """The control periods simulated, over every run and controller."""
    def save(
        self,
        dir: Union[str, "os.PathLike[str]"],
        plots: bool = True,
        report: bool = True,
        force: bool = False,
    ) -> "os.PathLike[str]":
        """Write the output folder `auvtrack mc` writes for these results:
        the same files with the same bytes (`runs.csv`, `ratio_traces.csv`,
        `envelope.csv`, `summary.json`, `scenario.toml`, `README.md`,
        `manifest.json`, `figures/`, `report.html`), but for the manifest's
        timings and the folder's path shown in the report. A shard's folder
        merges with `auvtrack mc merge`.

        Parameters
        ----------
        dir : str or os.PathLike
            The folder; it follows the command line's data-safety rules.
        plots : bool
            Draw the figures; False is `--no-plots` (and no report).
        report : bool
            Write `report.html`; False is `--no-report`.
        force : bool
            Replace a folder of another command or scenario, as `--force`.

        Returns
        -------
        os.PathLike
            The folder written.

        Raises
        ------
        OSError
            The folder may not be written, or the figures or the report
            failed (the data are written then).
        """
    def _state(self) -> Any:
        """The state `pickle` stores (private)."""
    @staticmethod
    def _from_state(state: Any) -> McResult:
        """Rebuild from `_state()` (private)."""

@final
class BuiltinController:
    """A built-in control law of a scenario as a controller object.

    `BuiltinController("adrc" | "smc", scenario)` has the `step`,
    `observe` and `telemetry` of a controller of your own, to wrap, modify
    or run beside one. Run by `run(scenario, controller=...)` it computes
    the built-in run's commands; it cannot stop a run when the barrier is
    lost.
    """

    def __new__(cls, kind: str, scenario: ScenarioLike) -> BuiltinController:
        """The law `kind` of `scenario`.

        Parameters
        ----------
        kind : {"adrc", "smc"}
            The backstepping ADRC or SMC.
        scenario : Scenario, str or os.PathLike
            Its gains, barrier, observers and nominal model are the law's.

        Raises
        ------
        ValueError
            For another kind, or a scenario whose law is invalid.
        """
    def step(self, t: float, measured: FloatArray, reference: Reference) -> Tuple[float, float, float]:
        """The command of the control period at `t`.

        Parameters
        ----------
        t : float
            Time [s].
        measured : ndarray of float64
            The measured state in the CSV's state order (10 states for
            WL-II, 12 for REMUS 100) [m, rad, m/s, rad/s].
        reference : Reference
            The reference of the period.

        Returns
        -------
        tuple of 3 float
            (tau_u [N], tau_q [N m], tau_r [N m]).
        """
    def observe(self, applied: Tuple[float, float, float]) -> None:
        """Advance the observers with the applied (tau_u [N], tau_q [N m], tau_r [N m])."""
    def telemetry(self) -> Dict[str, float]:
        """The law's channels of its last step by name (Du_hat … [m/s², rad/s²], ud … [m/s, rad/s], theta_star … [rad])."""

@final
class Simulation:
    """A scenario's simulation, stepped one control period at a time.

    The plant, sensors, actuators and metrics of `run`. Ready at
    construction, at t = 0; after the n-th `step()`, `t == n * h` [s] and
    `state` is the true state at t_n, the CSV row at t_n. Stepped to its
    end with a built-in controller it gives `run`'s columns and metrics
    bit for bit.
    """

    def __new__(
        cls,
        scenario: ScenarioLike,
        controller: Union[None, Literal["adrc", "smc", "open_loop"], "ControllerLike"] = None,
        *,
        plant: Optional[PlantLike] = None,
    ) -> Simulation:
        """Set the simulation up at t = 0.

        Parameters
        ----------
        scenario : Scenario, str or os.PathLike
            A `Scenario`, a built-in name or a file path.
        controller : {None, "adrc", "smc", "open_loop"} or ControllerLike
            A built-in controller, an object of your own, or `None`: no
            controller, every `step` needs a command.
        plant : PlantLike, optional
            A vehicle model of your own in place of the scenario's plant
            (as `run(..., plant=...)`; the same object after a reset).

        Raises
        ------
        ScenarioError
            For a bad scenario.
        """
    def reset(self, seed: Optional[int] = None, run: int = 0) -> None:
        """Start again at t = 0.

        Parameters
        ----------
        seed : int, optional
            With a seed, restart on `scenario.draw(seed, run)`; without,
            on the scenario as given.
        run : int
            The campaign run index (needs `seed`); both 0 … 2^64 − 1.

        Raises
        ------
        ValueError
            For a seed or run outside 0 … 2^64 − 1, or a run without a seed.
        """
    def step(
        self,
        command: Optional[Sequence[float]] = None,
        offset: Optional[Sequence[float]] = None,
        *,
        inputs: Optional[Sequence[float]] = None,
        input_offset: Optional[Sequence[float]] = None,
    ) -> None:
        """Advance one control period h.

        Parameters
        ----------
        command : sequence of 3 float, optional
            (tau_u [N], tau_q [N m], tau_r [N m]) instead of the
            controller's command (REMUS 100: forces and moments, allocated
            to its fins and propeller).
        offset : sequence of 3 float, optional
            Added to the controller's command [N, N m, N m].
        inputs : sequence of 3 float, optional
            REMUS 100 only: (delta_r [rad], delta_s [rad], n [rpm]) held
            over the period in place of the allocation.
        input_offset : sequence of 3 float, optional
            REMUS 100 only: added to the allocated (delta_r, delta_s, n).

        At most one of the four.

        Raises
        ------
        ValueError
            Without a command and a controller, for a value that is not 3
            finite numbers, or inputs for WL-II.
        RuntimeError
            After the run has ended.
        """
    @property
    def t(self) -> float:
        """The time of the present sample [s]."""
    @property
    def h(self) -> float:
        """The control period h [s]."""
    @property
    def state(self) -> FloatArray:
        """The true state at t in CSV order: x y z theta psi u v w q r
        (REMUS 100: x y z phi theta psi u v w p q r) [m, rad, m/s, rad/s]."""
    @property
    def measured(self) -> FloatArray:
        """What the controller measures at t (after the sensors), ordered
        and in units as `state`."""
    @property
    def reference(self) -> Reference:
        """The reference at t (SI units; see `Reference`)."""
    @property
    def errors(self) -> FloatArray:
        """True body-frame errors (xe, ye, ze) at t [m]."""
    @property
    def measured_errors(self) -> FloatArray:
        """Body-frame errors of the measured state at t [m]."""
    @property
    def kb(self) -> float:
        """Barrier bound kb(t) [m]."""
    @property
    def done(self) -> bool:
        """Whether the run has ended (its duration reached, or an early end)."""
    @property
    def end(self) -> Optional[End]:
        """How the run ended (as `RunResult.end`); `None` while it runs."""
    @property
    def scenario(self) -> Scenario:
        """The scenario simulated (the drawn one after `reset(seed=...)`)."""
    def result(self) -> RunResult:
        """The run's `RunResult`, as `run` gives it.

        Returns
        -------
        RunResult
            Ends a run still going, as "interrupted".
        """

@overload
def run(
    scenario: ScenarioLike,
    controller: Literal["adrc", "smc"] = "adrc",
    decimation: Optional[int] = None,
    *,
    plant: Optional[PlantLike] = None,
) -> RunResult:
    """Run a scenario with a built-in controller, or one of your own.

    Plant, disturbances, current, actuators, sensors and metrics run on the
    Rust loop; the GIL is released while Rust works, and Ctrl-C raises
    `KeyboardInterrupt`.

    Parameters
    ----------
    scenario : Scenario, str or os.PathLike
        A `Scenario`, a built-in name ("paper") or a file path.
    controller : {"adrc", "smc", "both"} or ControllerLike
        "adrc" (backstepping ADRC with the time-varying barrier), "smc"
        (backstepping sliding mode), "both" (the two side by side on the
        identical plant and disturbance), an object with
        `step(t, measured, reference) -> (tau_u, tau_q, tau_r)` [N, N m,
        N m] (see `ControllerLike`), or a plain function of the same three
        arguments (`ControllerFunction`, called as `step`); the result's
        `controller` of either is "python".
    decimation : int, optional
        Keep one row every `decimation` control periods (plus the last);
        `None` takes the scenario's `simulation.decimation`.
    plant : PlantLike, optional
        A vehicle model of your own in place of the scenario's plant,
        integrated by the loop's RK4 with the scenario's reference,
        sensors, actuators, barrier and metrics (see `PlantLike`).

    Returns
    -------
    RunResult or dict of str to RunResult
        For "both": {"adrc": ..., "smc": ...}.

    Raises
    ------
    ScenarioError
        For a bad scenario.
    TypeError
        For wrong argument types.
    ValueError
        For a bad controller name or decimation.
    """
@overload
def run(
    scenario: ScenarioLike,
    controller: Union["ControllerLike", ControllerFunction],
    decimation: Optional[int] = None,
    *,
    plant: Optional[PlantLike] = None,
) -> RunResult: ...
@overload
def run(
    scenario: ScenarioLike,
    controller: Literal["both"],
    decimation: Optional[int] = None,
    *,
    plant: Optional[PlantLike] = None,
) -> Dict[str, RunResult]: ...
ControllerFunction = Callable[[float, npt.NDArray[np.float64], Reference], Sequence[float]]
"""A controller as a plain function `f(t, measured, reference) -> (tau_u,
tau_q, tau_r)`: the `step` method of `ControllerLike` without an object
(no `observe`, no `telemetry`)."""

ControllerFactory = Callable[..., Union["ControllerLike", ControllerFunction]]
"""A campaign's controller: `factory(draw) -> controller`, called once per
run with the drawn `Scenario` (`draw.seed`, `draw.run`), returning what
`run(controller=...)` takes; `tune` calls `factory(draw, **params)`."""

def mc(
    scenario: ScenarioLike,
    runs: int,
    seed: int,
    jobs: Optional[int] = None,
    shard: Optional[Union[Tuple[int, int], str]] = None,
    controller: Optional[ControllerFactory] = None,
    compare: Optional[Sequence[str]] = None,
    label: Optional[str] = None,
) -> McResult:
    """Run a Monte Carlo campaign in this process (the engine of
    `auvtrack.mc`, which adds worker processes for `jobs > 1` with a
    controller factory: call that one).

    Parameters
    ----------
    scenario : Scenario, str or os.PathLike
        A scenario with a `[montecarlo]` table (a `Scenario`, a built-in
        name such as "paper-mc", or a file path).
    runs : int
        N, the runs of the whole campaign (indices 0 … N − 1).
    seed : int
        The campaign seed S (≥ 0).
    jobs : int, optional
        Worker threads (`None`: one per core) without a controller
        factory; with one, only `None` or 1.
    shard : (int, int) or str, optional
        (k, m) or "k/m": only the run indices i with i mod m = k − 1;
        combine the shards with `merge_mc`.
    controller : ControllerFactory, optional
        Your controller, built per run by `factory(draw)`.
    compare : list of str, optional
        Built-in controllers run beside it on the same draws ("adrc",
        "smc"; "alos" for a scenario with `[controller.alos]`).
    label : str, optional
        Your controller's name in the results ("python" by default).

    Returns
    -------
    McResult

    Raises
    ------
    ScenarioError
        For a scenario without a `[montecarlo]` table or with an invalid one.
    TypeError, ValueError
        For bad arguments.
    """

def tune(
    scenario: ScenarioLike,
    factory: ControllerFactory,
    params: Mapping[str, Union[Tuple[float, float], Tuple[float, float, Literal["log"]]]],
    runs: int,
    seed: int,
    budget: int,
    objective: Literal["robust-rmse", "mean-rmse"] = "robust-rmse",
    effort_weight: float = 0.0,
    saturation_weight: float = 0.0,
    duration: Optional[float] = None,
    label: Optional[str] = None,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    force: bool = False,
) -> Dict[str, Any]:
    """Tune the parameters of your own controller with `auvtrack tune`'s rules.

    CMA-ES over the ranges of `params`, every candidate simulated on the
    same draws (runs 0 … N − 1 of `seed`: common random numbers), the
    objective J = failures + C/(1 + C), the best candidates re-evaluated on
    fresh draws (seed + 2) and the chosen one validated against the start
    on max(200, N) draws of seed + 1 — the CLI tuner's code
    (`auvtrack_sim::tune::Tuner`), with the controller built per run by
    `factory(draw, **params)`.

    Parameters
    ----------
    scenario : Scenario, str or os.PathLike
        Its `[montecarlo]` table supplies the draws (without one, a
        candidate is one nominal run).
    factory : callable
        `factory(draw, **params) -> controller`: the drawn `Scenario`
        (`draw.seed`, `draw.run`) and the candidate's values by name.
    params : dict of str to (lo, hi) or (lo, hi, "log")
        The ranges searched; the search starts in their middle (the
        geometric middle on a log scale).
    runs, seed, budget : int
        Draws per candidate N, tuning seed S (0 … 2^64 − 3, since the
        validation uses S + 1 and the re-evaluation S + 2), evaluations
        in all.
    objective, effort_weight, saturation_weight, duration
        As `auvtrack tune`'s `--objective`, `--effort-weight`,
        `--saturation-weight`, `--duration` (with the same rules; an
        error names the keyword argument, e.g. `budget`).
    label : str, optional
        The controller's name in `summary.json` ("python" by default).
    out : str or os.PathLike, optional
        Write the files of `auvtrack tune` there (`best.toml` is the
        scenario: the values found are in `summary.json`'s `keys`).
    force : bool
        Replace an existing output folder of auvtrack.

    Returns
    -------
    dict
        `values` ({name: value} chosen), `start` ({name: value}),
        `summary` (`summary.json`), `folder` (path written or None).
    """

def _join_shards(parts: List[McResult], whole: Tuple[int, int], jobs: int, wall_seconds: float) -> McResult:
    """The shards of one campaign run by worker processes as the result
    of shard `whole` (private: `auvtrack.mc` uses it)."""

def _shard(shard: Union[None, Tuple[int, int], str], runs: int) -> Tuple[int, int]:
    """The shard (k, m) of a campaign of `runs` runs that `shard` names,
    checked as `mc` checks it (private: `auvtrack.mc` uses it)."""

def merge_mc(shards: Iterable[Union[McResult, str, "os.PathLike[str]"]]) -> McResult:
    """Combine the shards of one campaign exactly as `auvtrack mc merge` does.

    Parameters
    ----------
    shards : iterable of McResult, str or os.PathLike
        The shards, as results or as output folders of `auvtrack mc
        --shard`; every run index exactly once.

    Returns
    -------
    McResult
        The unsharded campaign's result, `summary_json` byte for byte.

    Raises
    ------
    TypeError
        For an item that is neither a result nor a folder path.
    ValueError
        For shards of different campaigns, or a missing or repeated run.
    """

@final
class TrackingDifferentiator:
    """Han's discrete tracking differentiator.

    `v1` tracks the input signal and `v2` is its derivative. The first
    input starts it on the signal with zero slope. The built-in ADRC
    filters u_d, q_d and r_d with this type (`controller.td`).
    """

    def __new__(cls, r: float, h: float, h0: Optional[float] = None) -> TrackingDifferentiator:
        """A differentiator at rest.

        Parameters
        ----------
        r : float
            The acceleration bound R [unit/s²] (> 0).
        h : float
            The step [s] (> 0): one `update` per step.
        h0 : float, optional
            The filter factor [s], ≥ h; `None` means h0 = h.

        Raises
        ------
        ValueError
            For a non-positive value, or h0 < h.
        """
    def update(self, v: float) -> Tuple[float, float]:
        """Feed one input sample.

        Parameters
        ----------
        v : float
            The input [unit].

        Returns
        -------
        (float, float)
            The updated (v1 [unit], v2 [unit/s]).
        """
    def update_many(self, v: FloatArray) -> Tuple[FloatArray, FloatArray]:
        """Feed a whole sequence, one sample per step.

        Parameters
        ----------
        v : numpy.ndarray of float64
            The input samples [unit].

        Returns
        -------
        (numpy.ndarray, numpy.ndarray)
            v1 [unit] and v2 [unit/s] after each sample.
        """
    def output(self) -> Tuple[float, float]:
        """The present (v1 [unit], v2 [unit/s]), without feeding a sample."""
    @property
    def r(self) -> float:
        """The acceleration bound R [unit/s²]."""
    @property
    def h(self) -> float:
        """The step h [s]."""
    @property
    def h0(self) -> float:
        """The filter factor h0 [s]."""

@final
class Rleso:
    """A reduced-order linear extended state observer of one velocity channel.

    For a measured velocity ν with ν̇ = known + D it estimates the total
    disturbance D, discretised with forward Euler (omega · h < 2). The
    built-in ADRC runs one per channel (`controller.observer`).
    """

    def __new__(cls, omega: float, nu0: float = 0.0) -> Rleso:
        """An observer started at the velocity `nu0` with D̂ = 0.

        Parameters
        ----------
        omega : float
            The bandwidth ω [rad/s] (> 0).
        nu0 : float
            The initial velocity [m/s or rad/s].

        Raises
        ------
        ValueError
            For a non-positive omega or a non-finite nu0.
        """
    def estimate(self, nu: float) -> float:
        """The disturbance estimate D̂.

        Parameters
        ----------
        nu : float
            The measured velocity [m/s or rad/s].

        Returns
        -------
        float
            D̂ [m/s² or rad/s²].
        """
    def update(self, h: float, nu: float, known: float) -> None:
        """One observer step.

        Parameters
        ----------
        h : float
            The step [s].
        nu : float
            The step's measured velocity [m/s or rad/s].
        known : float
            The model-explained acceleration f + b τ with the applied
            input [m/s² or rad/s²].
        """
    @property
    def omega(self) -> float:
        """The bandwidth ω [rad/s]."""

@final
class Remus100:
    """The REMUS 100 AUV's equations of motion (docs/remus100.md §4).

    Fossen's 6-DOF model with a propeller [rpm], a rudder and stern planes
    [rad], their limits and first-order lags.
    """

    def __new__(cls) -> Remus100:
        """The vehicle with the parameters of docs/remus100.md."""
    def derivatives(
        self,
        eta: Sequence[float],
        nu: Sequence[float],
        u_actual: Sequence[float],
        u_command: Sequence[float],
        V_c: float = 0.0,
        beta_c: float = 0.0,
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """The time derivatives of the state.

        Parameters
        ----------
        eta : sequence of 6 float
            (x, y, z, phi, theta, psi) [m, m, m, rad, rad, rad].
        nu : sequence of 6 float
            (u, v, w, p, q, r) [m/s, m/s, m/s, rad/s, rad/s, rad/s].
        u_actual : sequence of 3 float
            The actuator states (delta_r, delta_s, n) [rad, rad, rpm].
        u_command : sequence of 3 float
            The commands (delta_r, delta_s, n) [rad, rad, rpm].
        V_c : float
            The current's speed [m/s].
        beta_c : float
            The direction the current flows toward, from north to east [rad].

        Returns
        -------
        (numpy.ndarray, numpy.ndarray, numpy.ndarray)
            eta_dot [m/s, rad/s], nu_dot [m/s², rad/s²] and u_actual_dot
            [rad/s, rad/s, rpm/s].
        """

def _internal_error() -> None: ...
def _trim(
    scenario_or_vehicle: object,
    speed: float,
    pitch: Optional[float] = None,
    depth_rate: Optional[float] = None,
    turn_rate: float = 0.0,
    model: str = "true",
) -> Tuple[FloatArray, FloatArray, List[str], List[str]]:
    """Private: see `auvtrack.trim`."""
def _linearize(
    scenario_or_vehicle: object,
    state: Sequence[float],
    inputs: Sequence[float],
    model: str = "true",
) -> Tuple[FloatArray, FloatArray, FloatArray, FloatArray, List[str], List[str], List[str]]:
    """Private: see `auvtrack.linearize`."""

@final
class _TrackingEnv:
    """The engine of `auvtrack.gym.TrackingEnv` (use that class)."""

    def __new__(
        cls,
        scenario: ScenarioLike,
        *,
        base: Optional[Literal["adrc", "smc"]] = None,
        residual_scale: Optional[Sequence[float]] = None,
        w_tracking: float = 1.0,
        w_effort: float = 0.1,
        w_terminal: float = 100.0,
        float64: bool = False,
        clip_actions: bool = False,
    ) -> _TrackingEnv: ...
    def describe(self) -> Dict[str, Any]:
        """Observation names, units, scales, docs and bound; action names;
        metric names; vehicle."""
    def reset(self, seed: Optional[int] = None) -> npt.NDArray[Any]:
        """Start an episode; its first observation."""
    def step(self, action: Any) -> Tuple[npt.NDArray[Any], float, bool, bool]:
        """(observation, reward, terminated, truncated)."""
    def observation(self) -> npt.NDArray[Any]: ...
    def raw(self) -> Tuple[FloatArray, float]:
        """The raw observation values and t [s]."""
    def metrics(self) -> Optional[Dict[str, Union[float, bool, None]]]:
        """The ended episode's metrics (metrics.json names), else None."""
    def end(self) -> Optional[End]: ...
    def state(self) -> Optional[FloatArray]:
        """The true state (x y z theta psi u v w q r) of the present sample."""

@final
class _TrackingVectorEnv:
    """The engine of `auvtrack.gym.TrackingVectorEnv` (use that class)."""

    def __new__(
        cls,
        scenario: ScenarioLike,
        num_envs: int,
        *,
        base: Optional[Literal["adrc", "smc"]] = None,
        residual_scale: Optional[Sequence[float]] = None,
        w_tracking: float = 1.0,
        w_effort: float = 0.1,
        w_terminal: float = 100.0,
        float64: bool = False,
        clip_actions: bool = False,
    ) -> _TrackingVectorEnv: ...
    def describe(self) -> Dict[str, Any]: ...
    def reset(self, seed: Optional[int] = None) -> npt.NDArray[Any]:
        """Reset every env (env i with seed + i); the observations."""
    def reset_each(self, seeds: Sequence[Optional[int]]) -> npt.NDArray[Any]:
        """Reset env i with seeds[i] (None: its next episode); the observations."""
    def step(
        self, actions: Any
    ) -> Tuple[npt.NDArray[Any], FloatArray, npt.NDArray[np.bool_], npt.NDArray[np.bool_], bool]:
        """(observations, rewards, terminated, truncated, whether an episode ended)."""
    def raw(self) -> FloatArray:
        """The raw observation values, one row per env."""
    def ended(self) -> Tuple[FloatArray, List[int], npt.NDArray[np.object_], npt.NDArray[np.bool_]]:
        """(table, flag columns, end, mask) of the envs whose episode has ended:
        table[i, k] is metric k (describe()["metric_names"]) of env i."""
