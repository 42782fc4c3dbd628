"""Type stubs of the Rust extension module `auvtrack._core` (see the
docstrings of the objects themselves for units and meaning)."""

import os
from typing import Any, Dict, Iterable, List, Literal, Mapping, Optional, Protocol, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

ScenarioLike = Union["Scenario", str, "os.PathLike[str]"]
End = Literal["finished", "non_finite", "pitch_limit", "barrier_lost", "interrupted"]
FloatArray = npt.NDArray[np.float64]

class ScenarioError(ValueError):
    """A scenario that cannot be used (unknown key, wrong type, broken rule);
    the message is the command line's: source, key path, value, rule."""

def builtin_scenarios() -> List[str]:
    """Names of the built-in scenarios, `paper` first."""

class Scenario:
    """A validated scenario (every number of one study)."""

    @staticmethod
    def builtin(name: str) -> Scenario:
        """The built-in scenario `name`; `ScenarioError` if there is none."""
    @staticmethod
    def from_file(path: Union[str, "os.PathLike[str]"]) -> Scenario:
        """Read and validate a scenario TOML file as the CLI does (a file
        without `name` is named after its stem); `ScenarioError` on error."""
    @staticmethod
    def from_toml(text: str) -> Scenario:
        """Parse and validate scenario TOML text (unnamed: "scenario")."""
    @property
    def name(self) -> str:
        """The scenario's name."""
    @property
    def description(self) -> str:
        """The one-line description."""
    def to_toml(self) -> str:
        """The fully resolved scenario as TOML."""
    def to_dict(self) -> Dict[str, Any]:
        """The fully resolved scenario as nested dicts and lists."""
    def __getitem__(self, key: str) -> Any:
        """The value at a key path like "controller.gains.k1"; `KeyError` if absent."""
    def with_values(self, values: Mapping[str, Union[float, str]]) -> Scenario:
        """A validated copy with numbers written at key paths (angles also as "30 deg")."""
    def draw(self, seed: int, run: int) -> Scenario:
        """Run `run` of a campaign seeded `seed`: its drawn values and its
        sensor-noise seed (which depends on both); run alone it gives that
        run's row. Without a [montecarlo] table: this scenario with that
        sensor seed. `ValueError` for a negative seed or run."""
    def __eq__(self, other: object) -> bool: ...

class Reference:
    """The reference a controller of your own gets each control period
    (SI units; one object updated in place every period: copy what you keep).
    Position, velocity and acceleration of the trajectory in the earth
    frame (x north, z down), the desired attitude and speed derived from
    its tangent (docs/model.md §10) and the scenario's barrier kb(t)."""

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
    rho_d: float
    """Horizontal speed sqrt(dx_d² + dy_d²) [m/s]."""
    kb: float
    """The scenario's barrier bound kb(t) [m] (docs/model.md §12)."""
    dkb: float
    """d kb/dt [m/s]."""

class ControllerLike(Protocol):
    """What `run(controller=...)` accepts besides a built-in name. Only
    `step` is required; `observe` and `telemetry` are optional."""

    def step(
        self, t: float, measured: npt.NDArray[np.float64], reference: Reference
    ) -> Sequence[float]:
        """The command (tau_u [N], tau_q [N m], tau_r [N m]) for period k,
        held over [t_k, t_k + h). Called once per control period, in order,
        at t = k h. `measured`: the states in CSV order after the sensor
        model (x y z theta psi u v w q r for the 5-DOF vehicle; x y z phi
        theta psi u v w p q r for REMUS 100) [m, rad, m/s, rad/s]; one
        array updated in place every period. An exception ends the run and
        is re-raised with the sample time noted; a non-finite command ends
        it with end = "non_finite"."""
    # Optional:
    # def observe(self, applied: Tuple[float, float, float]) -> None:
    #     after each period, with what actuators.observer_input selects
    #     (commanded, limited or applied) [N, N m, N m].
    # def telemetry(self) -> Dict[str, float]:
    #     called once before the run (its keys name the extra columns,
    #     its values are not recorded) and after every step.

class RunResult:
    """One controller's run: recorded columns (float64 arrays), metrics, end."""

    @property
    def columns(self) -> List[str]:
        """Column names in the CSV's order."""
    def __getitem__(self, name: str) -> FloatArray:
        """The column `name` (float64, SI units)."""
    def __contains__(self, name: str) -> bool: ...
    def __len__(self) -> int:
        """Recorded rows."""
    @property
    def t(self) -> FloatArray:
        """Sample times of the recorded rows [s]."""
    def to_dict(self) -> Dict[str, FloatArray]:
        """Every column as {name: array}."""
    def to_pandas(self) -> Any:
        """The columns as a pandas DataFrame (needs pandas)."""
    @property
    def metrics(self) -> Dict[str, Union[float, bool, None]]:
        """The metrics.json names and values."""
    @property
    def end(self) -> End:
        """How the run ended."""
    @property
    def detail(self) -> str:
        """What ended the run, in words (empty when finished)."""
    @property
    def end_time(self) -> float:
        """Time of the last recorded sample [s]."""
    @property
    def samples(self) -> int:
        """Control periods simulated."""
    @property
    def wall_seconds(self) -> float:
        """Wall time of the simulation loop [s]."""
    @property
    def controller(self) -> Literal["adrc", "smc", "open_loop", "python"]:
        """Which controller ran."""
    @property
    def scenario(self) -> Scenario:
        """The scenario that was run."""
    def save(self, dir: Union[str, "os.PathLike[str]"], force: bool = False) -> "os.PathLike[str]":
        """Write the output folder `auvtrack run --no-plots` writes."""

class McResult:
    """The results of a Monte Carlo campaign or of one shard of it."""

    @property
    def runs(self) -> Dict[str, npt.NDArray[Any]]:
        """The runs.csv columns as arrays."""
    def to_pandas(self) -> Any:
        """runs.csv as a pandas DataFrame (needs pandas)."""
    @property
    def summary(self) -> Dict[str, Any]:
        """summary.json as a dict."""
    @property
    def summary_json(self) -> str:
        """summary.json exactly as the command line writes it."""
    @property
    def envelope(self) -> Dict[str, npt.NDArray[Any]]:
        """envelope.csv columns as arrays."""
    @property
    def scenario(self) -> Scenario:
        """The campaign's scenario."""
    @property
    def seed(self) -> int: ...
    @property
    def shard(self) -> Tuple[int, int]: ...
    @property
    def runs_completed(self) -> int: ...
    @property
    def wall_seconds(self) -> float: ...
    @property
    def samples(self) -> int: ...
    def save(self, dir: Union[str, "os.PathLike[str]"], force: bool = False) -> "os.PathLike[str]":
        """Write the output folder `auvtrack mc --no-plots` writes."""

class BuiltinController:
    """A built-in control law of a scenario as a controller object:
    `BuiltinController("adrc" | "smc", scenario)` with the `step`, `observe`
    and `telemetry` of a controller of your own, to wrap, modify or run
    beside one. Run by `run(scenario, controller=...)` it computes the
    built-in run's commands; it cannot stop a run when the barrier is lost.

    Parameters
    ----------
    kind : str
        "adrc" or "smc".
    scenario : Scenario or str or os.PathLike
        Its gains, barrier, observers and nominal model are the law's.
    """
    def __init__(self, kind: str, scenario: Union[Scenario, str, "os.PathLike[str]"]) -> None: ...
    def step(self, t: float, measured: FloatArray, reference: Reference) -> Tuple[float, float, float]:
        """The command (tau_u, tau_q, tau_r) [N, N m, N m] at t [s] for the
        measured state (CSV state order) and the reference."""
    def observe(self, applied: Tuple[float, float, float]) -> None:
        """Advance the observers with the applied (tau_u, tau_q, tau_r) [N, N m, N m]."""
    def telemetry(self) -> Dict[str, float]:
        """The law's channels of its last step by name (Du_hat …, ud …, theta_star …)."""

class Simulation:
    """A scenario's simulation stepped one control period at a time (the
    plant, sensors, actuators and metrics of `run`). Ready at construction,
    at t = 0; after the n-th `step()`, `t == n * h` and `state` is the true
    state at t_n, the CSV row at t_n."""

    def __init__(
        self,
        scenario: ScenarioLike,
        controller: Union[None, Literal["adrc", "smc", "open_loop"], "ControllerLike"] = None,
    ) -> None:
        """`controller=None`: no controller, every `step` needs a command."""
    def reset(self, seed: Optional[int] = None, run: int = 0) -> None:
        """Start again at t = 0: with `seed`, on `scenario.draw(seed, run)`;
        without, on the scenario as given. `ValueError` for a negative seed
        or run, or a run without a seed."""
    def step(
        self,
        command: Optional[Sequence[float]] = None,
        offset: Optional[Sequence[float]] = None,
        *,
        inputs: Optional[Sequence[float]] = None,
        input_offset: Optional[Sequence[float]] = None,
    ) -> None:
        """One control period with the controller's command, `command`
        (tau_u, tau_q, tau_r) [N, N m, N m] instead, or the controller's
        plus `offset`; for REMUS 100, `inputs` (delta_r, delta_s, n) [rad,
        rad, rpm] as its actuator-level commands (the allocation bypassed)
        or `input_offset` added to the allocated ones. At most one of the
        four. `ValueError` without a command and controller, for a value not
        3 finite numbers, inputs for WL-II; `RuntimeError` after the end."""
    @property
    def t(self) -> float:
        """Time of the present sample [s]."""
    @property
    def h(self) -> float:
        """Control period [s]."""
    @property
    def state(self) -> FloatArray:
        """True state at t in CSV order (REMUS 100: x y z phi theta psi u v w p q r)."""
    @property
    def measured(self) -> FloatArray:
        """What the controller measures at t (after the sensors), as `state`."""
    @property
    def reference(self) -> Reference:
        """The reference at t."""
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
        """Whether the run has ended."""
    @property
    def end(self) -> Optional[End]:
        """How the run ended, `None` while it runs."""
    @property
    def scenario(self) -> Scenario:
        """The scenario simulated (the drawn one after `reset(seed=...)`)."""
    def result(self) -> RunResult:
        """The run's `RunResult` (ends a run still going: "interrupted")."""

@overload
def run(
    scenario: ScenarioLike,
    controller: Literal["adrc", "smc"] = "adrc",
    decimation: Optional[int] = None,
) -> RunResult: ...
@overload
def run(
    scenario: ScenarioLike,
    controller: "ControllerLike",
    decimation: Optional[int] = None,
) -> RunResult: ...
@overload
def run(
    scenario: ScenarioLike,
    controller: Literal["both"],
    decimation: Optional[int] = None,
) -> Dict[str, RunResult]: ...
def mc(
    scenario: ScenarioLike,
    runs: int,
    seed: int,
    jobs: Optional[int] = None,
    shard: Optional[Union[Tuple[int, int], str]] = None,
) -> McResult:
    """Run a Monte Carlo campaign (both controllers per draw)."""

def merge_mc(shards: Iterable[Union[McResult, str, "os.PathLike[str]"]]) -> McResult:
    """Combine shards exactly as `auvtrack mc merge` does."""

class TrackingDifferentiator:
    """Han's discrete tracking differentiator (v1 tracks the input, v2 its derivative)."""

    def __init__(self, r: float, h: float, h0: Optional[float] = None) -> None: ...
    def update(self, v: float) -> Tuple[float, float]:
        """Feed one sample; the updated (v1, v2)."""
    def update_many(self, v: FloatArray) -> Tuple[FloatArray, FloatArray]:
        """Feed a sequence; (v1, v2) after each sample."""
    def output(self) -> Tuple[float, float]: ...
    @property
    def r(self) -> float: ...
    @property
    def h(self) -> float: ...
    @property
    def h0(self) -> float: ...

class Rleso:
    """Reduced-order linear extended state observer of one velocity channel."""

    def __init__(self, omega: float, nu0: float = 0.0) -> None: ...
    def estimate(self, nu: float) -> float:
        """The disturbance estimate for the measured velocity."""
    def update(self, h: float, nu: float, known: float) -> None:
        """One observer step of h seconds."""
    @property
    def omega(self) -> float: ...

class Remus100:
    """The REMUS 100 AUV's equations of motion (docs/remus100.md §4)."""

    def __init__(self) -> None: ...
    def derivatives(
        self,
        eta: Sequence[float],
        nu: Sequence[float],
        u_actual: Sequence[float],
        u_command: Sequence[float],
        V_c: float = 0.0,
        beta_c: float = 0.0,
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """(eta_dot, nu_dot, u_actual_dot). eta = (x, y, z, phi, theta, psi)
        [m, rad], nu = (u, v, w, p, q, r) [m/s, rad/s], u_actual and
        u_command = (delta_r, delta_s, n) [rad, rad, rpm], a current of
        V_c [m/s] toward beta_c [rad]."""

def _internal_error() -> None: ...

class _TrackingEnv:
    """The engine of `auvtrack.gym.TrackingEnv` (use that class)."""

    def __init__(
        self,
        scenario: ScenarioLike,
        *,
        base: Optional[Literal["adrc", "smc"]] = None,
        residual_scale: Optional[Sequence[float]] = None,
        w_tracking: float = 1.0,
        w_effort: float = 0.1,
        w_terminal: float = 100.0,
        float64: bool = False,
        clip_actions: bool = False,
    ) -> None: ...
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

class _TrackingVectorEnv:
    """The engine of `auvtrack.gym.TrackingVectorEnv` (use that class)."""

    def __init__(
        self,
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
    ) -> None: ...
    def describe(self) -> Dict[str, Any]: ...
    def reset(self, seed: Optional[int] = None) -> npt.NDArray[Any]:
        """Reset every env (env i with seed + i); the observations."""
    def step(
        self, actions: Any
    ) -> Tuple[npt.NDArray[Any], FloatArray, npt.NDArray[np.bool_], npt.NDArray[np.bool_], bool]:
        """(observations, rewards, terminated, truncated, whether an episode ended)."""
    def raw(self) -> FloatArray:
        """The raw observation values, one row per env."""
    def ended(self) -> Tuple[FloatArray, List[int], npt.NDArray[np.object_], npt.NDArray[np.bool_]]:
        """(table, flag columns, end, mask) of the envs whose episode has ended:
        table[i, k] is metric k (describe()["metric_names"]) of env i."""
