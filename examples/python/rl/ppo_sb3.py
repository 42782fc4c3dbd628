"""Optional: PPO from Stable-Baselines3 on `auvtrack/Tracking-v0` (not run
in CI: SB3 needs PyTorch, a very large download).

    pip install "./python[gym]" stable-baselines3
    python examples/python/rl/ppo_sb3.py [--scenario paper] [--base adrc] [--steps 200000]

SB3 takes Gymnasium environments as they are; its own vectorisation
(`make_vec_env`) runs one Python env per copy. The learned policy is then
run on runs 0 … 9 of a held-out campaign seed beside the base law.
"""

from __future__ import annotations

import argparse

import gymnasium
import numpy as np

import auvtrack.gym as ag


def evaluate(env, policy, seed, runs):
    rows = []
    for run in range(runs):
        obs, _ = env.reset(seed=seed) if run == 0 else env.reset()
        done = False
        while not done:
            obs, _, term, trunc, info = env.step(policy(obs))
            done = term or trunc
        rows.append((info["end"], info["metrics"]["rmse_norm"]))
    return rows


def main() -> None:
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    p = argparse.ArgumentParser()
    p.add_argument("--scenario", default="paper")
    p.add_argument("--base", default="adrc", help='"adrc", "smc" or "none" (direct mode)')
    p.add_argument("--steps", type=int, default=200_000)
    args = p.parse_args()
    base = None if args.base == "none" else args.base
    kwargs = dict(scenario=args.scenario, base=base)
    vec = make_vec_env(ag.ENV_ID, n_envs=4, env_kwargs=kwargs, seed=0)
    model = PPO("MlpPolicy", vec, verbose=1, seed=0)
    model.learn(total_timesteps=args.steps)

    env = gymnasium.make(ag.ENV_ID, **kwargs)
    learned = evaluate(env, lambda o: model.predict(o, deterministic=True)[0], 1000, 10)
    zero = np.zeros(3, np.float32)
    if base is not None:
        baseline = evaluate(env, lambda o: zero, 1000, 10)
        print(f"{base}: {baseline}")
    print(f"PPO: {learned}")


if __name__ == "__main__":
    main()
