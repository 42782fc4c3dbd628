"""`auvtrack.gym`: the Gymnasium environments (checker, seeding, vector env
against single envs, residual mode against the built-in run, refusals), and
REMUS 100's actuator-level commands on `at.Simulation.step`."""

from __future__ import annotations

import math
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import auvtrack as at

gymnasium = pytest.importorskip("gymnasium")
import auvtrack.gym as ag  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402

STATES = ["x", "y", "z", "theta", "psi", "u", "v", "w", "q", "r"]


def short(name: str, duration: float, **values) -> at.Scenario:
    return at.Scenario.builtin(name).with_values(
        {
            "simulation.duration": duration,
            "metrics.steady_after": duration / 2,
            "metrics.observer_after": 0.0,
            **values,
        }
    )


def bits(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64).view(np.uint64)


def same_metrics(a: dict, b: dict) -> bool:
    def same(x, y):
        if isinstance(x, float) and math.isnan(x):
            return isinstance(y, float) and math.isnan(y)
        return x == y

    return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)


@pytest.mark.parametrize("scenario", ["paper-mc", "remus100-mc"])
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("base", [None, "adrc"])
def test_check_env_passes_without_warnings(scenario, dtype, base):
    env = gymnasium.make(ag.ENV_ID, scenario=scenario, dtype=dtype, base=base)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    assert env.observation_space.dtype == dtype
    assert np.all(np.isfinite(env.observation_space.low))
    assert np.all(np.isfinite(env.observation_space.high))


def test_spaces_and_names_per_vehicle():
    wl2 = ag.TrackingEnv("paper")
    remus = ag.TrackingEnv("remus100-helix")
    assert wl2.action_names == ("tau_u", "tau_q", "tau_r")
    assert remus.action_names == ("delta_r", "delta_s", "n")
    assert remus.observation_names[: len(wl2.observation_names)] == wl2.observation_names
    assert remus.observation_names[len(wl2.observation_names) :] == (
        "phi",
        "p",
        "delta_r",
        "delta_s",
        "n",
    )
    assert wl2.observation_space.shape == (len(wl2.observation_names),)
    assert len(wl2.observation_docs) == len(wl2.observation_units) == len(wl2.observation_names)
    env = ag.TrackingEnv("paper", info_level="full")
    obs, info = env.reset(seed=0)
    raw = info["raw"]
    assert set(raw) == set(env.observation_names) and info["t"] == 0.0
    for name, scale, o in zip(env.observation_names, env.observation_scales, obs):
        expected = np.clip(raw[name] / scale, -env.observation_bound, env.observation_bound)
        assert o == np.float32(expected), name
    assert raw["kb"] > 0 and raw["xe_over_kb"] == pytest.approx(raw["xe"] / raw["kb"])
    vec = ag.TrackingVectorEnv("paper", num_envs=2, info_level="full")
    _, infos = vec.reset(seed=0)
    assert infos["raw"]["kb"].tolist() == [raw["kb"]] * 2


def test_a_scenario_is_a_name_a_file_path_or_a_scenario():
    path = Path(__file__).resolve().parents[2] / "scenarios" / "paper.toml"
    observations = [
        ag.TrackingEnv(sc).reset(seed=4)[0]
        for sc in ["paper", str(path), path, at.Scenario.builtin("paper")]
    ]
    for o in observations[1:]:
        assert np.array_equal(o, observations[0])


def test_import_without_gymnasium_names_the_extra():
    code = (
        "import sys; sys.modules['gymnasium'] = None\n"
        "import auvtrack\n"
        "try:\n"
        "    import auvtrack.gym\n"
        "except ImportError as e:\n"
        "    print('ImportError:', e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "ImportError:" in out.stdout and "auvtrack[gym]" in out.stdout, out.stdout + out.stderr


def rollout(env, seed, actions):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for a in actions:
        obs, r, term, trunc, _ = env.step(a)
        out.append((obs, r, term, trunc))
        if term or trunc:
            break
    return out


def test_same_seed_same_episode_bit_for_bit():
    sc = short("paper-mc", 1.0)
    rng = np.random.default_rng(3)
    actions = rng.uniform(-0.3, 0.3, (100, 3)).astype(np.float32)
    a = rollout(ag.TrackingEnv(sc), 7, actions)
    b = rollout(ag.TrackingEnv(sc), 7, actions)
    assert np.array_equal(bits(a[0]), bits(b[0]))
    for x, y in zip(a[1:], b[1:]):
        assert np.array_equal(bits(x[0]), bits(y[0]))
        assert x[1:] == y[1:]
    c = rollout(ag.TrackingEnv(sc), 8, actions)
    assert not np.array_equal(a[0], c[0]), "another seed, another draw"


def residual_episode(env, seed=None):
    """Zero residual actions to the end: the true states of every sample and
    the last info."""
    obs, _ = env.reset(seed=seed)
    states = [env.state]
    while True:
        obs, r, term, trunc, info = env.step(np.zeros(3, np.float32))
        if term or trunc:
            return states, info
        states.append(env.state)


@pytest.mark.parametrize("name", ["paper-mc", "remus100-mc"])
def test_zero_residual_reproduces_the_built_in_run_and_the_draw_rule(name):
    sc = short(name, 3.0, **{"simulation.decimation": 1})
    env = ag.TrackingEnv(sc, base="adrc", dtype=np.float64)
    # Before any seeded reset, seed 0; then reset(seed=s) is draw(s, 0) and
    # the j-th later reset draw(s, j).
    for seed, draw in [(None, (0, 0)), (5, (5, 0)), (None, (5, 1)), (None, (5, 2))]:
        states, info = residual_episode(env, seed)
        ref = at.run(sc.draw(*draw), controller="adrc")
        assert ref.end == "finished" and info["end"] == "finished"
        got = np.array(states)
        assert got.shape[0] == len(ref["t"])
        for i, s in enumerate(STATES):
            assert np.array_equal(bits(got[:, i]), bits(ref[s])), (draw, s)
        assert same_metrics(info["metrics"], ref.metrics), draw


def test_vector_env_is_n_single_envs_across_an_autoreset():
    sc = short("paper-mc", 0.2)
    n, seed = 4, 11
    for dtype in [np.float32, np.float64]:
        vec = gymnasium.make_vec(ag.ENV_ID, num_envs=n, scenario=sc, dtype=dtype)
        assert isinstance(vec, ag.TrackingVectorEnv)
        assert vec.metadata["autoreset_mode"] == gymnasium.vector.AutoresetMode.NEXT_STEP
        singles = [ag.TrackingEnv(sc, dtype=dtype) for _ in range(n)]
        obs, _ = vec.reset(seed=seed)
        for i, env in enumerate(singles):
            o, _ = env.reset(seed=seed + i)
            assert np.array_equal(bits(obs[i]), bits(o))
        rng = np.random.default_rng(0)
        ended = [False] * n
        autoresets = 0
        for _ in range(60):
            actions = rng.uniform(-1, 1, (n, 3)).astype(dtype)
            obs, rewards, term, trunc, infos = vec.step(actions)
            assert rewards.dtype == np.float64 and obs.dtype == dtype
            for i, env in enumerate(singles):
                if ended[i]:
                    o, _ = env.reset()
                    r, t1, t2, info = 0.0, False, False, {}
                    autoresets += 1
                else:
                    o, r, t1, t2, info = env.step(actions[i])
                ended[i] = t1 or t2
                assert np.array_equal(bits(obs[i]), bits(o)), i
                assert (rewards[i], term[i], trunc[i]) == (r, t1, t2), i
                if ended[i]:
                    assert infos["_metrics"][i]
                    assert infos["end"][i] == info["end"]
                    for k, v in info["metrics"].items():
                        got = infos["metrics"][k][i]
                        assert (math.isnan(got) and (v is None or math.isnan(v))) or got == v, k
                elif "_metrics" in infos:
                    assert not infos["_metrics"][i]
        assert autoresets >= n, autoresets


def test_vector_reset_takes_one_seed_per_env():
    # Gymnasium's vector reset takes a list of seeds: env i is then a single
    # env reset with seed[i], None continuing that env's own stream.
    sc = short("paper-mc", 0.2)
    vec = ag.TrackingVectorEnv(sc, num_envs=3)
    singles = [ag.TrackingEnv(sc) for _ in range(3)]
    for seeds in [[3, None, 5], [None, 7, None], (np.int64(2), None, None)]:
        obs, _ = vec.reset(seed=seeds)
        for env, s, got in zip(singles, seeds, obs):
            o, _ = env.reset(seed=None if s is None else int(s))
            assert np.array_equal(bits(got), bits(o))
    assert not np.array_equal(bits(obs[1]), bits(obs[2])), "other streams, other draws"
    with pytest.raises(ValueError, match="2 seeds for 3 environments"):
        vec.reset(seed=[1, 2])
    with pytest.raises(ValueError, match=r"seed\[1\] = 'a'"):
        vec.reset(seed=[1, "a", 2])
    with pytest.raises(ValueError, match="must be ≥ 0"):
        vec.reset(seed=[1, -2, 2])
    with pytest.raises(ValueError, match="a list of 3 seeds"):
        vec.reset(seed=1.5)


def test_bad_actions_are_refused_with_the_reason():
    env = ag.TrackingEnv("paper")
    env.reset(seed=0)
    for bad, what in [
        (np.zeros(2, np.float32), "shape"),
        (np.zeros((1, 3), np.float32), "shape"),
        (np.array([0.0, np.nan, 0.0], np.float32), "NaN"),
        (np.array([0.0, 1.5, 0.0], np.float32), "outside"),
    ]:
        with pytest.raises(ValueError, match=what) as e:
            env.step(bad)
        assert "action" in str(e.value)
    clipped = ag.TrackingEnv("paper", clip_actions=True)
    plain = ag.TrackingEnv("paper")
    clipped.reset(seed=0)
    plain.reset(seed=0)
    a = clipped.step(np.array([3.0, -2.0, 0.5]))
    b = plain.step(np.array([1.0, -1.0, 0.5]))
    assert np.array_equal(a[0], b[0]) and a[1] == b[1]
    vec = ag.TrackingVectorEnv("paper", num_envs=2)
    vec.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        vec.step(np.zeros((3, 3), np.float32))
    # A huge value is shown as Python would write it, not in 300 digits.
    with pytest.raises(ValueError, match=r"= 1e300 is outside") as e:
        plain.step(np.array([1e300, 0.0, 0.0]))
    assert len(str(e.value)) < 120


def test_reset_refuses_options_it_would_ignore():
    env = ag.TrackingEnv("paper")
    vec = ag.TrackingVectorEnv("paper", num_envs=2)
    for e in (env, vec):
        with pytest.raises(ValueError, match=r"takes no options, got \['horizon'\]"):
            e.reset(seed=0, options={"horizon": 10})
        e.reset(seed=0, options={})  # none given: accepted


def test_stepping_an_ended_episode_needs_a_reset():
    env = ag.TrackingEnv("paper", info_level="full")
    with pytest.raises(gymnasium.error.ResetNeeded):
        env.step(np.zeros(3, np.float32))
    env.reset(seed=0)
    while True:
        *_, term, trunc, info = env.step(np.full(3, -1.0, np.float32))
        if term or trunc:
            break
    assert term and info["end"] == "barrier_lost"
    # The sample where |e| reached kb (ideal sensors: the measured error is
    # the true one) ends the episode; the metrics are those of the samples
    # stepped before it.
    raw = info["raw"]
    assert math.hypot(raw["xe_over_kb"], raw["ye_over_kb"], raw["ze_over_kb"]) >= 1.0
    assert info["metrics"]["max_norm_over_kb"] < 1.0
    with pytest.raises(gymnasium.error.ResetNeeded):
        env.step(np.zeros(3, np.float32))
    env.reset()
    env.step(np.zeros(3, np.float32))


@pytest.mark.parametrize(
    "kwargs, what",
    [
        ({"scenario": "remus100-step"}, "open loop"),
        ({"scenario": "paper", "base": "pid"}, "base"),
        ({"scenario": "paper", "base": "adrc", "residual_scale": [1.0, 0.0, 1.0]}, "residual_scale"),
        ({"scenario": "paper", "base": "smc", "residual_scale": [1.0, math.nan, 1.0]}, "residual_scale"),
        ({"scenario": "paper", "base": "adrc", "residual_scale": [-1.0, 1.0, 1.0]}, "residual_scale"),
        ({"scenario": "paper", "dtype": np.int32}, "dtype"),
    ],
)
def test_bad_construction_is_refused_with_the_reason(kwargs, what):
    with pytest.raises(ValueError, match=what):
        ag.TrackingEnv(**kwargs)
    with pytest.raises(ValueError, match=what):
        ag.TrackingVectorEnv(num_envs=2, **kwargs)


def test_num_envs_below_one_is_refused():
    for n in [0, -3]:
        with pytest.raises(ValueError, match="num_envs"):
            ag.TrackingVectorEnv("paper", num_envs=n)


def test_remus_actuator_level_commands_replay_the_open_loop_schedule():
    sc = short("remus100-step", 60.0, **{"simulation.decimation": 1})
    rows = sc["controller.schedule"]
    ref = at.run(sc, controller="open_loop")
    sim = at.Simulation(sc)
    h = sim.h
    k = 0
    while not sim.done:
        t = k * h
        row = [r for r in rows if t >= r["t"]][-1]
        sim.step(inputs=(row["delta_r"], row["delta_s"], row["n"]))
        k += 1
    got = sim.result()
    for name in ref.columns:
        assert np.array_equal(bits(got[name]), bits(ref[name])), name
    with pytest.raises(ValueError, match="actuator-level"):
        at.Simulation("paper").step(inputs=(0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="at most one"):
        at.Simulation("remus100-helix", "adrc").step(offset=(0, 0, 0), inputs=(0, 0, 0))
    adrc = at.Simulation("remus100-helix", "adrc")
    adrc.step(input_offset=(0.0, 0.0, -50.0))
    assert adrc.result()["n_cmd"][0] == at.run(short("remus100-helix", 1.0), "adrc")["n_cmd"][0] - 50.0
