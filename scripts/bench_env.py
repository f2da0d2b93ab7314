#!/usr/bin/env python
"""Environment steps per second of BezierIK/PlanarArmReach-v0: single, sync and async vector.

Every variant steps the registered environment (default settings, 3 obstacle slots) with
seeded uniformly random setpoints; episodes that end are reset (vector envs autoreset), so the
rate includes resets. Ratios are against the single unwrapped env, measured in the same run.

    .venv/bin/python scripts/bench_env.py [--steps 3000] [--envs 2] [--repeats 3]
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import gymnasium
import mujoco
import numpy as np

import sim


def _single(env: gymnasium.Env, steps: int, seed: int) -> tuple[float, int]:
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(steps)]
    resets = 0
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
            resets += 1
    return steps / (time.perf_counter() - start), resets


def _vector(mode: str, n: int, steps: int, seed: int, kwargs: dict) -> tuple[float, int]:
    envs = gymnasium.make_vec(sim.ENV_ID, num_envs=n, vectorization_mode=mode, vector_kwargs=kwargs)
    try:
        envs.reset(seed=seed)
        envs.action_space.seed(seed)
        batches = max(1, steps // n)
        actions = [envs.action_space.sample() for _ in range(batches)]
        envs.step(actions[0])  # the first step pays for worker start-up in async mode
        resets = 0
        start = time.perf_counter()
        for action in actions:
            _, _, terminated, truncated, _ = envs.step(action)
            resets += int(np.sum(terminated | truncated))
        return batches * n / (time.perf_counter() - start), resets
    finally:
        envs.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000, help="env steps per measurement")
    parser.add_argument("--envs", type=int, default=2, help="sub-environments of vector envs")
    parser.add_argument("--repeats", type=int, default=3, help="measurements; best is kept")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    unwrapped = sim.PlanarArmReachEnv()
    made = gymnasium.make(sim.ENV_ID)
    variants = {
        "single (unwrapped)": lambda: _single(unwrapped, args.steps, args.seed),
        "single (gymnasium.make)": lambda: _single(made, args.steps, args.seed),
        f"sync x{args.envs}": lambda: _vector("sync", args.envs, args.steps, args.seed, {}),
        f"async x{args.envs} (spawn)": lambda: _vector(
            "async", args.envs, args.steps, args.seed, {"context": "spawn"}
        ),
    }
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
        f"{platform.platform()}; Python {platform.python_version()}, MuJoCo {mujoco.__version__}, "
        f"gymnasium {gymnasium.__version__}"
    )
    print(
        f"settings: {args.steps} steps per measurement, best of {args.repeats}; "
        f"dt = {unwrapped.dt} s ({unwrapped.frame_skip} physics steps of "
        f"{unwrapped.model.opt.timestep} s), {unwrapped.obstacle_slots} obstacle slots, "
        "random setpoints"
    )
    rates = {}
    for name, measure in variants.items():
        runs = [measure() for _ in range(args.repeats)]
        best = max(runs)
        rates[name] = best
    base = rates["single (unwrapped)"][0]
    print(f"{'variant':<28} {'steps/s':>10} {'x single':>9} {'sim RTF':>8} {'resets':>7}")
    for name, (rate, resets) in rates.items():
        print(
            f"{name:<28} {rate:>10.0f} {rate / base:>9.2f} {rate * unwrapped.dt:>8.1f} {resets:>7}"
        )
    made.close()
    unwrapped.close()


if __name__ == "__main__":
    main()
