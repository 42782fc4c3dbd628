"""Learn a tracking controller with evolution strategies, NumPy only, on
`auvtrack.gym` (pip install "./python[gym]").

The policy is linear, a = clip(W obs + b, -1, 1), started at W = 0, b = 0.
By default it learns from scratch in direct mode on `paper-mc` (the action
is WL-II's (tau_u, tau_q, tau_r) over the env's ranges; zero thrust loses
the barrier within a second); with `--base adrc` it learns a residual
correction on the ADRC (the action times the env's residual scale is added
to its command; REMUS 100: to the allocated fin angles and propeller speed),
starting at the ADRC itself, e.g. `--scenario remus100-mc --base adrc`
(where the ADRC finishes 99.8 % of 1000 draws: little is left to win but
RMSE). Each iteration evaluates antithetic
perturbations theta +- sigma eps on the same draws of the campaign
(common random numbers: a vector env of `--draws` vehicles reset with the
same seed for every perturbation), and moves theta along the rank-weighted
sum of the eps (OpenAI-style ES). The mean return of theta on the training
draws is printed every iteration.

Then the learned policy is run on held-out draws (runs 0 … K-1 of a
campaign with another seed: one env reset with that seed, then reset() for
the next run) and compared with the ADRC and the SMC of that campaign
(`at.mc`, the same draws) on the campaign's metrics, whichever wins.

    python examples/python/rl/train_es.py [--quick] [--scenario paper-mc]
        [--base none|adrc|smc] [--iterations 150] [--pairs 8] [--draws 8]
        [--duration 60] [--eval-runs 20]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import auvtrack as at
import auvtrack.gym as ag


def shorter(name: str, duration: float) -> at.Scenario:
    sc = at.Scenario.builtin(name)
    windows = ("metrics.steady_after", "metrics.observer_after")
    return sc.with_values(
        {"simulation.duration": duration, **{k: min(sc[k], duration / 2) for k in windows}}
    )


def returns(envs: ag.TrackingVectorEnv, seed: int, params: np.ndarray) -> np.ndarray:
    """Episode return of each env's first episode, env i driven by the linear
    policy params[i] = [W | b] (3 x (d + 1))."""
    obs, _ = envs.reset(seed=seed)
    n = envs.num_envs
    total = np.zeros(n)
    alive = np.ones(n, bool)
    w, b = params[:, :, :-1], params[:, :, -1]
    while alive.any():
        actions = np.clip(np.einsum("nad,nd->na", w, obs) + b, -1.0, 1.0).astype(np.float32)
        obs, reward, term, trunc, _ = envs.step(actions)
        total += np.where(alive, reward, 0.0)
        alive &= ~(term | trunc)
    return total


def evaluate(scenario, seed, runs, base, theta):
    """Runs 0 … runs-1 of the campaign seeded `seed` with the policy theta:
    per run (end, metrics), the metrics under the campaign's names."""
    env = ag.TrackingEnv(scenario, base=base)
    h = scenario["simulation.step"]
    out = []
    for run in range(runs):
        obs, _ = env.reset(seed=seed) if run == 0 else env.reset()
        done, steps = False, 0
        while not done:
            a = np.clip(theta[:, :-1] @ obs + theta[:, -1], -1.0, 1.0).astype(np.float32)
            obs, _, term, trunc, info = env.step(a)
            done, steps = term or trunc, steps + 1
        out.append((info["end"], {**info["metrics"], "end_time": (steps - 1) * h}))
    return out


def campaign(scenario, seed, runs, controller):
    """The same runs of the built-in `controller` from the campaign itself."""
    r = at.mc(scenario, runs=runs, seed=seed).runs
    rows = np.flatnonzero(r["controller"] == controller)
    names = ("rmse_norm", "max_norm_over_kb", "barrier_violated", "end_time")
    return [(r["end"][i], {k: r[k][i] for k in names}) for i in rows]


def summary(label, rows):
    """`finished`: reached the duration; `violated`: |e| reached kb (an
    episode ends there; the SMC's own runs go on); the medians over the
    finished runs."""
    done = [m for end, m in rows if end == "finished"]
    violated = sum(bool(m["barrier_violated"]) or end == "barrier_lost" for end, m in rows)

    def median(key, scale=1.0):
        return f"{np.median([m[key] for m in done]) * scale:8.3f}" if done else "       -"

    ended = np.mean([m["end_time"] for _, m in rows])
    print(
        f"{label:16s} finished {len(done):3d}/{len(rows)}  |e| reached kb {violated:3d}"
        f"  mean end time {ended:6.2f} s"
        f"  median rmse_norm {median('rmse_norm', 1000)} mm  median max |e|/kb {median('max_norm_over_kb')}"
    )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="paper-mc")
    p.add_argument("--base", default="none", help='"none" (direct mode), "adrc" or "smc"')
    p.add_argument("--iterations", type=int, default=150)
    p.add_argument("--pairs", type=int, default=8, help="antithetic pairs per iteration")
    p.add_argument("--draws", type=int, default=8, help="training draws per evaluation")
    p.add_argument("--duration", type=float, default=60.0, help="episode length [s]")
    p.add_argument("--eval-runs", type=int, default=20)
    p.add_argument("--sigma", type=float, default=0.1)
    p.add_argument("--lr", type=float, default=0.05)
    p.add_argument("--seed", type=int, default=1, help="training campaign seed")
    p.add_argument("--eval-seed", type=int, default=1000, help="held-out campaign seed")
    p.add_argument("--quick", action="store_true", help="a small run for CI (well under 60 s)")
    args = p.parse_args()
    if args.quick:
        args.iterations, args.pairs, args.draws = 80, 8, 4
        args.duration, args.eval_runs = 10.0, 4
    started = time.perf_counter()
    scenario = shorter(args.scenario, args.duration)
    base = None if args.base == "none" else args.base
    envs = ag.TrackingVectorEnv(scenario, num_envs=args.draws, base=base)
    d = envs.single_observation_space.shape[0]
    rng = np.random.default_rng(0)
    theta = np.zeros((3, d + 1))
    mode = "from scratch (direct mode)" if base is None else f"residual on the {base.upper()}"
    print(f"{args.scenario}, {args.duration:g} s episodes, {mode}, linear policy of {theta.size} parameters, {args.pairs} antithetic pairs x {args.draws} draws")

    def score(t):
        return returns(envs, args.seed, np.broadcast_to(t, (args.draws, *t.shape))).mean()

    history = [score(theta)]
    print(f"iteration  0  mean return {history[0]:10.2f}  (zero actions)")
    for it in range(1, args.iterations + 1):
        eps = rng.standard_normal((args.pairs, *theta.shape))
        fitness = np.array(
            [[score(theta + s * args.sigma * e) for s in (1.0, -1.0)] for e in eps]
        )
        # Centred ranks of all 2 x pairs returns, antithetic differences.
        ranks = fitness.ravel().argsort().argsort().reshape(fitness.shape)
        centred = ranks / (ranks.size - 1) - 0.5
        step = np.einsum("p,pij->ij", centred[:, 0] - centred[:, 1], eps) / (2 * args.pairs)
        theta = theta + args.lr / args.sigma * step
        history.append(score(theta))
        print(f"iteration {it:2d}  mean return {history[-1]:10.2f}"
              f"  (perturbations {fitness.min():.2f} … {fitness.max():.2f})")
    print(f"training return: {history[0]:.2f} -> {history[-1]:.2f} (best {max(history):.2f})")

    print(f"\nheld-out draws: runs 0-{args.eval_runs - 1} of campaign seed {args.eval_seed}")
    summary("learned policy", evaluate(scenario, args.eval_seed, args.eval_runs, base, theta))
    for controller in ("adrc", "smc"):
        summary(controller.upper(), campaign(scenario, args.eval_seed, args.eval_runs, controller))
    print(f"\n{time.perf_counter() - started:.1f} s in all")


if __name__ == "__main__":
    main()
