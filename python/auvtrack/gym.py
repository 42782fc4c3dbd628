"""Gymnasium environments of auvtrack's tracking task (needs the ``gym``
extra: ``pip install "auvtrack[gym]"``, from a checkout
``pip install "./python[gym]"``).

Importing this module registers ``auvtrack/Tracking-v0``:

>>> import gymnasium, auvtrack.gym
>>> env = gymnasium.make("auvtrack/Tracking-v0", scenario="paper-mc")
>>> obs, info = env.reset(seed=1)
>>> obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
>>> envs = gymnasium.make_vec("auvtrack/Tracking-v0", num_envs=256)  # TrackingVectorEnv

``scenario`` is a built-in name, a file path or an ``auvtrack.Scenario``
(WL-II or REMUS 100; not an open-loop one). Every episode is a draw of it:
``reset(seed=s)`` gives ``Scenario.draw(s, 0)``, the j-th ``reset()`` after
it without a seed ``Scenario.draw(s, j)``; before any seeded reset the
stream starts at seed 0. Env i of a ``TrackingVectorEnv`` reset with seed s
is a ``TrackingEnv`` reset with seed s + i; reset with a list of seeds, one
per env (int or None), env i is a ``TrackingEnv`` reset with ``seed[i]``.

Observation: ``observation_names`` (units ``observation_units``), each
raw value divided by its ``observation_scales`` entry and clipped to
±``observation_bound`` (10; a non-finite value reads 0), float32 unless
``dtype=np.float64``: the measured body-frame position errors, pitch and
(wrapped) yaw errors, body velocities and rates, the reference speed,
acceleration, turn and pitch rates, e/kb and kb(t); for REMUS 100 also
roll, roll rate and the three actuator states.

Action in [-1, 1]^3: direct mode, WL-II (tau_u, tau_q, tau_r) = a * range
(``action_range``: the scenario's actuator limits where set, else 800 N,
150 N m, 200 N m) and REMUS 100 delta_r = a0 * 15 deg, delta_s = a1 * 15
deg, n = (a2 + 1) / 2 * 1525 rpm (the allocation bypassed); residual mode
(``base="adrc"`` or ``"smc"``) adds a * ``residual_scale`` (default WL-II
80 N, 15 N m, 20 N m; REMUS 100 2 deg, 2 deg, 100 rpm) to the built-in
law's command, for REMUS 100 to its allocated inputs before the limits.

Reward of a period, rho = |e| / kb(t) of the true error at the sample it
leads to: ``w_tracking * (1 - rho**2) - w_effort * |a|**2 / 3``, and
``-w_effort * |a|**2 / 3 - w_terminal`` when the episode fails (defaults 1,
0.1, 100). Terminated (failed) when rho reaches 1, at the pitch limit, on
a non-finite state, and in residual mode when the built-in law stops the
run; truncated at the scenario's duration. The last step's
``info["metrics"]`` holds the episode's metrics under the ``metrics.json``
names and ``info["end"]`` how its simulation ended.
"""

from __future__ import annotations

try:
    import gymnasium
    from gymnasium import spaces
    from gymnasium.vector import AutoresetMode, VectorEnv
    from gymnasium.vector.utils import batch_space
except ImportError as e:  # pragma: no cover - exercised without gymnasium
    raise ImportError(
        'auvtrack.gym needs gymnasium, which is not installed: pip install "auvtrack[gym]" '
        '(from a checkout: pip install "./python[gym]")'
    ) from e

import numpy as np

from ._core import _TrackingEnv, _TrackingVectorEnv

__all__ = ["TrackingEnv", "TrackingVectorEnv", "ENV_ID"]

#: The registered id.
ENV_ID = "auvtrack/Tracking-v0"

_INFO_LEVELS = ("default", "full")


def _options(dtype, info_level):
    dtype = np.dtype(dtype)
    if dtype not in (np.dtype(np.float32), np.dtype(np.float64)):
        raise ValueError(f"dtype: {dtype} is not float32 or float64")
    if info_level not in _INFO_LEVELS:
        raise ValueError(f"info_level: {info_level!r} is not 'default' or 'full'")
    return dtype


def _no_options(options):
    # reset() takes no options: one given would otherwise be silently ignored.
    if options:
        raise ValueError(
            f"reset(): this environment takes no options, got {sorted(map(str, options))}"
        )


class _Spaces:
    """The spaces and names an engine describes."""

    def _describe(self, engine, dtype):
        d = engine.describe()
        self.vehicle = d["vehicle"]
        self.observation_names = tuple(d["observation_names"])
        self.observation_units = tuple(d["observation_units"])
        self.observation_scales = tuple(d["observation_scales"])
        self.observation_docs = tuple(d["observation_docs"])
        self.observation_bound = d["observation_bound"]
        self.action_names = tuple(d["action_names"])
        self._metric_names = tuple(d["metric_names"])
        self._masked_metric_names = tuple("_" + n for n in self._metric_names)
        bound = self.observation_bound
        n = len(self.observation_names)
        return (
            spaces.Box(-bound, bound, shape=(n,), dtype=dtype),
            spaces.Box(-1.0, 1.0, shape=(3,), dtype=dtype),
        )


class TrackingEnv(_Spaces, gymnasium.Env):
    """One vehicle tracking its scenario's reference (see the module doc).

    Keywords: ``base`` (None: direct mode; "adrc" or "smc": residual mode),
    ``residual_scale`` (3 positive numbers in the action's units),
    ``w_tracking``, ``w_effort``, ``w_terminal`` (the reward's weights),
    ``dtype`` (np.float32 or np.float64, of both spaces), ``clip_actions``
    (clip an action outside [-1, 1] instead of raising ``ValueError``),
    ``info_level`` ("default": ``info`` only at the end; "full": also
    ``info["raw"]``, the raw observation values by name, and ``info["t"]``).
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        scenario="paper",
        *,
        base=None,
        residual_scale=None,
        w_tracking=1.0,
        w_effort=0.1,
        w_terminal=100.0,
        dtype=np.float32,
        clip_actions=False,
        info_level="default",
    ):
        dtype = _options(dtype, info_level)
        self._engine = _TrackingEnv(
            scenario,
            base=base,
            residual_scale=residual_scale,
            w_tracking=w_tracking,
            w_effort=w_effort,
            w_terminal=w_terminal,
            float64=dtype == np.float64,
            clip_actions=clip_actions,
        )
        self._full = info_level == "full"
        self.observation_space, self.action_space = self._describe(self._engine, dtype)

    def _info(self):
        if not self._full:
            return {}
        raw, t = self._engine.raw()
        return {"t": t, "raw": dict(zip(self.observation_names, raw.tolist()))}

    def reset(self, *, seed=None, options=None):
        _no_options(options)
        super().reset(seed=seed)
        return self._engine.reset(seed), self._info()

    def step(self, action):
        obs, reward, terminated, truncated = self._engine.step(action)
        info = self._info() if self._full else {}
        if terminated or truncated:
            info["metrics"] = self._engine.metrics()
            info["end"] = self._engine.end()
        return obs, reward, terminated, truncated, info

    @property
    def state(self):
        """The true state of the present sample (x y z theta psi u v w q r),
        float64 [m, rad, m/s, rad/s]; None before the first reset."""
        return self._engine.state()


class TrackingVectorEnv(_Spaces, VectorEnv):
    """``num_envs`` vehicles stepped together in Rust, one call for all,
    with the GIL released, over the cores; autoreset mode NEXT_STEP (an
    environment whose episode ended at a step is reset by the next one,
    which ignores its action and gives reward 0). Keywords as
    ``TrackingEnv``. Rewards are float64; at a step where env i's episode
    ended, ``infos["metrics"]`` holds its metrics (float64 arrays, NaN
    where ``metrics.json`` writes null, boolean arrays for flags) with the
    mask ``infos["_metrics"]``, and ``infos["end"]`` how it ended."""

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        scenario="paper",
        num_envs=1,
        *,
        base=None,
        residual_scale=None,
        w_tracking=1.0,
        w_effort=0.1,
        w_terminal=100.0,
        dtype=np.float32,
        clip_actions=False,
        info_level="default",
    ):
        dtype = _options(dtype, info_level)
        self._engine = _TrackingVectorEnv(
            scenario,
            num_envs,
            base=base,
            residual_scale=residual_scale,
            w_tracking=w_tracking,
            w_effort=w_effort,
            w_terminal=w_terminal,
            float64=dtype == np.float64,
            clip_actions=clip_actions,
        )
        self._full = info_level == "full"
        self.num_envs = num_envs
        self.single_observation_space, self.single_action_space = self._describe(
            self._engine, dtype
        )
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)

    def _infos(self):
        if not self._full:
            return {}
        raw = self._engine.raw()
        return {"raw": {n: raw[:, i] for i, n in enumerate(self.observation_names)}}

    def reset(self, *, seed=None, options=None):
        """Reset every env: with one int s, env i with seed s + i; with a
        list of ``num_envs`` seeds (int or None), env i with ``seed[i]``
        (None: its next episode, as a single env's ``reset()``); with
        None, each env with its next episode. The environment takes no
        ``options``: any given are refused rather than ignored."""
        _no_options(options)
        if seed is None or isinstance(seed, (int, np.integer)):
            super().reset(seed=None if seed is None else int(seed))
            return self._engine.reset(None if seed is None else int(seed)), self._infos()
        try:
            seeds = list(seed)
        except TypeError:
            raise ValueError(
                f"reset(): seed must be an int (env i gets seed + i), a list of "
                f"{self.num_envs} seeds (int or None) or None, not {seed!r}"
            ) from None
        for i, s in enumerate(seeds):
            if s is not None and not isinstance(s, (int, np.integer)):
                raise ValueError(f"reset(): seed[{i}] = {s!r} must be an int or None")
        seeds = [None if s is None else int(s) for s in seeds]
        return self._engine.reset_each(seeds), self._infos()

    def step(self, actions):
        obs, rewards, terminated, truncated, ended = self._engine.step(actions)
        infos = self._infos()
        if ended:
            infos.update(self._ended())
        return obs, rewards, terminated, truncated, infos

    def _ended(self):
        """The ended episodes' metrics and ends in Gymnasium's vector-info
        layout (one read-only mask array under every `_name` key)."""
        table, flags, end, mask = self._engine.ended()
        mask.flags.writeable = False
        metrics = dict(zip(self._metric_names, table.T))
        for k in flags:
            name = self._metric_names[k]
            metrics[name] = metrics[name].astype(bool)
        metrics.update(dict.fromkeys(self._masked_metric_names, mask))
        return {"metrics": metrics, "_metrics": mask, "end": end, "_end": mask}


if ENV_ID not in gymnasium.registry:
    gymnasium.register(
        id=ENV_ID,
        entry_point="auvtrack.gym:TrackingEnv",
        vector_entry_point="auvtrack.gym:TrackingVectorEnv",
    )
