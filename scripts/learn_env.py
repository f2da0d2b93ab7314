#!/usr/bin/env python
"""A learning check: CMA-ES trains a linear policy on BezierIK/PlanarArmReach-v0.

The policy is ``action = W f`` with seven features of the target and the tip error, read from
the observation's documented blocks (``sim.gym.env.observation_slices``; ``LinearPolicy``):
``W = 0`` holds the arm straight up, so training starts from the "hold still" baseline. CMA-ES
(the ``cma`` package, ``pip install -e '.[learn]'``) proposes ``W``; every candidate of a
generation is scored on the same fresh episodes (common random numbers); after every generation the
distribution's mean is scored on fixed held-out episodes. The curve (PNG) and the numbers
(JSON) go to ``--out``; the held-out returns of holding still and of
``SolverPolicy("bezier", "plan")`` are drawn as references.

    .venv/bin/python scripts/learn_env.py [--generations 30] [--out out/learn]
"""

from __future__ import annotations

import sim  # isort: skip (first: it picks MuJoCo's headless GL backend before mujoco loads)

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path

import gymnasium
import numpy as np

from sim.gym.baselines import HoldStill, rollouts
from sim.gym.env import observation_slices
from sim.gym.policy import SolverPolicy


class LinearPolicy:
    """``action = W f(obs)``: setpoints linear in features of the target and the tip error.

    ``f = (target / reach, polar angle of the target from straight up / pi, distance / reach,
    tip - target, 1)``, all read from the observation's documented blocks. ``W = 0`` holds the
    home pose (all setpoints 0: straight up), the "hold still" baseline of the default start.
    """

    FEATURES = 7

    def __init__(self, params: np.ndarray, n: int, slots: int, reach: float) -> None:
        self.layout = observation_slices(n, slots)
        self.weights = np.asarray(params, dtype=float).reshape(n, self.FEATURES)
        self.reach = reach

    @classmethod
    def size(cls, n: int) -> int:
        """Number of parameters for ``n`` joints."""
        return n * cls.FEATURES

    def __call__(self, obs: np.ndarray, info: object) -> np.ndarray:
        """Setpoints for the next step [rad]."""
        del info
        x, y = obs[self.layout["target"]]
        angle = math.atan2(-x, y) / math.pi  # counter-clockwise from straight up, as joint 1
        features = np.concatenate(
            [
                (x / self.reach, y / self.reach, angle, math.hypot(x, y) / self.reach),
                obs[self.layout["tip_to_target"]],
                (1.0,),
            ]
        )
        return (self.weights @ features).astype(np.float32)


def mean_return(env: gymnasium.Env, policy: object, seeds: range | list[int]) -> float:
    """Mean return of ``policy`` over the seeded episodes."""
    return statistics.fmean(r.episode_return for r in rollouts(env, policy, list(seeds)))


def train(args: argparse.Namespace) -> dict:
    """Run CMA-ES for the fixed budget and return the curve and the references."""
    try:
        import cma
    except ImportError:
        sys.exit("learn_env.py needs the cma package: pip install -e '.[learn]'")
    count = (0, args.obstacles)
    env = gymnasium.make(
        sim.ENV_ID, max_episode_steps=args.steps, horizon=args.steps, obstacle_count=count
    )
    base = env.unwrapped
    n, slots = base.action_space.shape[0], base.obstacle_slots
    held_out = range(10_000, 10_000 + args.eval_episodes)
    references = {"hold still": mean_return(env, HoldStill(), held_out)}
    if not args.no_plan:
        references['SolverPolicy("bezier", "plan", env=env)'] = mean_return(
            env, SolverPolicy("bezier", "plan", env=env), held_out
        )
    strategy = cma.CMAEvolutionStrategy(
        np.zeros(LinearPolicy.size(n)),
        args.sigma,
        {"popsize": args.popsize, "seed": args.seed + 1, "verbose": -9},
    )
    # Generation 0: the initial mean, W = 0 (the arm held straight up).
    initial = mean_return(env, LinearPolicy(strategy.mean, n, slots, base.reach), held_out)
    curve = [{"generation": 0, "episodes": 0, "held_out_mean_policy": initial, "wall_time": 0.0}]
    start = time.perf_counter()
    for generation in range(args.generations):
        seeds = range(args.seed + generation * 1000, args.seed + generation * 1000 + args.episodes)
        candidates = strategy.ask()
        returns = [
            mean_return(env, LinearPolicy(c, n, slots, base.reach), seeds) for c in candidates
        ]
        strategy.tell(candidates, [-r for r in returns])  # cma minimises
        mean_policy = LinearPolicy(strategy.mean, n, slots, base.reach)
        curve.append(
            {
                "generation": generation + 1,
                "episodes": (generation + 1) * args.popsize * args.episodes,
                "candidates_mean": statistics.fmean(returns),
                "candidates_best": max(returns),
                "held_out_mean_policy": mean_return(env, mean_policy, held_out),
                "wall_time": time.perf_counter() - start,
            }
        )
        row = curve[-1]
        print(
            f"generation {row['generation']:3d}: candidates mean {row['candidates_mean']:9.1f}, "
            f"best {row['candidates_best']:9.1f}; held-out mean policy "
            f"{row['held_out_mean_policy']:9.1f}  ({row['wall_time']:.0f} s)",
            flush=True,
        )
    env.close()
    return {
        "settings": {k: v for k, v in vars(args).items() if k != "out"},
        "policy": LinearPolicy.__doc__.split("\n")[0],
        "references": references,
        "curve": curve,
    }


def plot(result: dict, path: Path) -> None:
    """The learning curve with the references, as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    curve = result["curve"]
    x = [row["episodes"] for row in curve]
    fig, ax = plt.subplots(figsize=(7, 4.2))
    ax.plot(x, [r["held_out_mean_policy"] for r in curve], "o-", label="CMA-ES mean, held out")
    trained = [r for r in curve if "candidates_mean" in r]
    xt = [r["episodes"] for r in trained]
    ax.plot(xt, [r["candidates_mean"] for r in trained], ".", alpha=0.6, label="candidates, mean")
    ax.plot(xt, [r["candidates_best"] for r in trained], "^", alpha=0.6, label="candidates, best")
    for (name, value), style in zip(result["references"].items(), ("--", ":"), strict=False):
        ax.axhline(value, color="grey", linestyle=style, label=f"{name} (held out)")
    settings = result["settings"]
    ax.set_xlabel("training episodes")
    ax.set_ylabel(f"mean return ({settings['eval_episodes']} held-out episodes)")
    ax.set_title(
        f"BezierIK/PlanarArmReach-v0 (<= {settings['obstacles']} obstacles, "
        f"{settings['steps']} steps): CMA-ES, linear policy",
        fontsize=10,
    )
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    tmp = path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    tmp.replace(path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=30)
    parser.add_argument("--popsize", type=int, default=12)
    parser.add_argument("--episodes", type=int, default=8, help="episodes per candidate")
    parser.add_argument("--eval-episodes", type=int, default=30, help="held-out episodes")
    parser.add_argument("--steps", type=int, default=100, help="max_episode_steps (= horizon)")
    parser.add_argument(
        "--obstacles", type=int, default=0, help="at most this many obstacles per episode (0..3)"
    )
    parser.add_argument("--sigma", type=float, default=0.2, help="initial CMA-ES step size")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-plan", action="store_true", help="skip the planner reference")
    parser.add_argument("--out", type=Path, default=Path("out/learn"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    try:
        result = train(args)
    except KeyboardInterrupt:
        sys.exit("interrupted")
    data = args.out / "learn_env.json"
    tmp = data.with_suffix(".tmp")
    tmp.write_text(json.dumps(result, indent=2))
    tmp.replace(data)
    plot(result, args.out / "learn_env.png")
    first, last = result["curve"][0], result["curve"][-1]
    print(
        f"held-out mean return: {first['held_out_mean_policy']:.1f} at the start (W = 0), "
        f"{last['held_out_mean_policy']:.1f} after {last['generation']}; references "
        + ", ".join(f"{k} {v:.1f}" for k, v in result["references"].items())
        + f"\nwrote {data} and {args.out / 'learn_env.png'}"
    )


if __name__ == "__main__":
    main()
