#!/usr/bin/env python
"""BezierIK/PlanarArmReach-v0 beside Gymnasium's Reacher-v5: steps, resets, renders per second.

Both envs are measured in the same run, alternating, ``--repeats`` times (the table shows the
median and the range). For each: the bare physics floor (``mj_step`` x frame_skip on the env's
own model, with a fresh ``MjData`` and random controls), the unwrapped env's ``step`` under
seeded random actions (episodes that end are reset outside the timing), ``reset``, and
headless ``rgb_array`` renders at 480x480 (ours with its fast render settings, and with the
model's own settings for comparison: ``fast_render=False``).

    .venv/bin/python scripts/bench_env.py [--steps 3000] [--repeats 3]
    .venv/bin/python scripts/bench_env.py --vector 2       # + sync and async (spawn) vector envs
    .venv/bin/python scripts/bench_env.py --returns 100    # + returns of the scripted policies
"""

from __future__ import annotations

import sim  # isort: skip (first: it picks MuJoCo's headless GL backend before mujoco loads)

import argparse
import os
import platform
import statistics
import time
from collections.abc import Callable

import gymnasium
import mujoco
import numpy as np

from sim.gym.baselines import CrashIntoFloor, HoldStill, rollouts
from sim.gym.policy import SolverPolicy
from sim.gym.vector import make_vec

REACHER = "Reacher-v5"
IDS = {"PlanarArmReach-v0": sim.ENV_ID, REACHER: REACHER}
SIZE = 480


def physics_floor(env: gymnasium.Env, steps: int, seed: int) -> float:
    """Env steps per second that bare ``mj_step(nstep=frame_skip)`` allows on the env's model."""
    model = env.unwrapped.model
    data = mujoco.MjData(model)
    low, high = model.actuator_ctrlrange.T
    controls = np.random.default_rng(seed).uniform(low, high, size=(steps, model.nu))
    frame_skip = env.unwrapped.frame_skip
    start = time.perf_counter()
    for control in controls:
        data.ctrl[:] = control
        mujoco.mj_step(model, data, nstep=frame_skip)
    return steps / (time.perf_counter() - start)


def step_rate(env: gymnasium.Env, steps: int, seed: int, limit: int) -> float:
    """``env.step`` calls per second (resets excluded) under seeded random actions.

    Episodes end where the env ends them or after ``limit`` steps (its ``max_episode_steps``).
    """
    env.reset(seed=seed)
    env.action_space.seed(seed)
    actions = [env.action_space.sample() for _ in range(steps)]
    spent, length = 0.0, 0
    for action in actions:
        start = time.perf_counter()
        _, _, terminated, truncated, _ = env.step(action)
        spent += time.perf_counter() - start
        length += 1
        if terminated or truncated or length >= limit:
            env.reset()
            length = 0
    return steps / spent


def reset_rate(env: gymnasium.Env, resets: int, seed: int) -> float:
    """``env.reset(seed=...)`` calls per second."""
    start = time.perf_counter()
    for i in range(resets):
        env.reset(seed=seed + i)
    return resets / (time.perf_counter() - start)


def render_rate(env: gymnasium.Env, frames: int, seed: int) -> float:
    """``rgb_array`` frames per second (the first, which creates the GL context, not counted).

    A random step (not timed) comes between frames; each frame starts a new episode.
    """
    env.action_space.seed(seed)
    env.reset(seed=seed)
    env.render()
    spent = 0.0
    for i in range(frames):
        env.reset(seed=seed + i)
        env.step(env.action_space.sample())
        start = time.perf_counter()
        env.render()
        spent += time.perf_counter() - start
    return frames / spent


def speed_table(args: argparse.Namespace) -> None:
    """Measure both envs, alternating, and print the markdown table."""
    envs = {
        "PlanarArmReach-v0": gymnasium.make(sim.ENV_ID).unwrapped,
        REACHER: gymnasium.make(REACHER).unwrapped,
    }
    renderers = {
        "PlanarArmReach-v0": sim.PlanarArmReachEnv(
            render_mode="rgb_array", width=SIZE, height=SIZE
        ),
        "PlanarArmReach-v0 (fast_render=False)": sim.PlanarArmReachEnv(
            render_mode="rgb_array", width=SIZE, height=SIZE, fast_render=False
        ),
        REACHER: gymnasium.make(
            REACHER, render_mode="rgb_array", width=SIZE, height=SIZE
        ).unwrapped,
    }
    runs: dict[tuple[str, str], list[float]] = {}
    for repeat in range(args.repeats):
        seed = args.seed + repeat
        for name, env in envs.items():
            runs.setdefault((name, "floor"), []).append(physics_floor(env, args.steps, seed))
            limit = gymnasium.spec(IDS[name]).max_episode_steps
            runs.setdefault((name, "step"), []).append(step_rate(env, args.steps, seed, limit))
            runs.setdefault((name, "reset"), []).append(reset_rate(env, args.resets, seed))
        for name, env in renderers.items():
            runs.setdefault((name, "render"), []).append(render_rate(env, args.frames, seed))

    def cell(name: str, what: str) -> str:
        values = runs.get((name, what))
        if not values:
            return "—"
        return f"{statistics.median(values):,.0f} ({min(values):,.0f}–{max(values):,.0f})"

    print(
        "| env | physics floor [steps/s] | env step [steps/s] | floor / step | "
        "reset [1/s] | rgb_array 480x480 [fps] |"
    )
    print("|---|---|---|---|---|---|")
    for name in [*envs, "PlanarArmReach-v0 (fast_render=False)"]:
        ratios = [
            f / s
            for f, s in zip(
                runs.get((name, "floor"), []), runs.get((name, "step"), []), strict=True
            )
        ]
        ratio = (
            f"{statistics.median(ratios):.2f}× ({min(ratios):.2f}–{max(ratios):.2f})"
            if ratios
            else "—"
        )
        print(
            f"| {name} | {cell(name, 'floor')} | {cell(name, 'step')} | {ratio} | "
            f"{cell(name, 'reset')} | {cell(name, 'render')} |"
        )
    ours, reacher = envs["PlanarArmReach-v0"], envs[REACHER]
    print(
        f"\nours: dt = {ours.dt} s = {ours.frame_skip} x {ours.model.opt.timestep} s, "
        f"{ours.obstacle_slots} obstacle slots, {ours.model.ngeom} geoms; Reacher-v5: dt = "
        f"{reacher.dt} s = {reacher.frame_skip} x {reacher.model.opt.timestep} s. "
        f"{args.steps} steps, {args.resets} resets, {args.frames} frames per measurement, "
        f"{args.repeats} repeats (median (min–max)). Fast render settings: "
        "shadows off (light castshadow, shadowsize 0, mjRND_SHADOW), no multisampling "
        "(offsamples 0), skybox and reflections off (mjRND_SKYBOX, mjRND_REFLECTION)."
    )
    for env in [*envs.values(), *renderers.values()]:
        env.close()


def vector_table(args: argparse.Namespace) -> None:
    """Steps per second of sync and async (spawned) vector envs against the single env."""
    rates: dict[str, float] = {}
    for mode in ("sync", "async"):
        envs = make_vec(args.vector, mode)
        try:
            envs.reset(seed=args.seed)
            envs.action_space.seed(args.seed)
            batches = max(1, args.steps // args.vector)
            actions = [envs.action_space.sample() for _ in range(batches)]
            envs.step(actions[0])  # the first step pays for worker start-up in async mode
            start = time.perf_counter()
            for action in actions:
                envs.step(action)
            rates[f"{mode} x{args.vector}"] = batches * args.vector / (time.perf_counter() - start)
        finally:
            envs.close()
    single = step_rate(gymnasium.make(sim.ENV_ID), args.steps, args.seed, args.steps)
    print(
        "\n| vector env | steps/s (autoreset included) | "
        f"x single env, resets excluded ({single:,.0f}) |"
    )
    print("|---|---|---|")
    for name, rate in rates.items():
        print(f"| {name} | {rate:,.0f} | {rate / single:.2f} |")


def returns_table(args: argparse.Namespace) -> None:
    """Mean return (and range, collisions, settled) of the scripted policies on seeded episodes."""
    env = gymnasium.make(sim.ENV_ID)
    policies: dict[str, Callable] = {
        "crash (base joint into the floor)": CrashIntoFloor(env.action_space.high),
        "hold still": HoldStill(),
        'SolverPolicy("bezier", "plan", env=env)': SolverPolicy("bezier", "plan", env=env),
    }
    seeds = range(args.seed, args.seed + args.returns)
    print(
        f"\n| policy ({args.returns} seeds from {args.seed}) | mean return | median | min | max | "
        "collided | settled | mean steps |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for name, policy in policies.items():
        scored = rollouts(env, policy, seeds)
        values = [r.episode_return for r in scored]
        print(
            f"| {name} | {statistics.fmean(values):.1f} | {statistics.median(values):.1f} | "
            f"{min(values):.1f} | {max(values):.1f} | "
            f"{sum(r.collided for r in scored)} | {sum(r.settled for r in scored)} | "
            f"{statistics.fmean(r.steps for r in scored):.1f} |"
        )
    print(f"reward_threshold = {env.spec.reward_threshold}")
    env.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=3000, help="steps per measurement")
    parser.add_argument("--resets", type=int, default=300, help="resets per measurement")
    parser.add_argument("--frames", type=int, default=60, help="frames per measurement")
    parser.add_argument("--repeats", type=int, default=3, help="measurements of each")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--vector", type=int, default=0, help="also vector envs of N copies")
    parser.add_argument("--returns", type=int, default=0, help="also returns over N seeds")
    parser.add_argument("--no-speed", action="store_true", help="skip the speed table")
    args = parser.parse_args()
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
        f"{platform.platform()}; Python {platform.python_version()}, MuJoCo {mujoco.__version__}, "
        f"gymnasium {gymnasium.__version__}, MUJOCO_GL={os.environ.get('MUJOCO_GL')}\n"
    )
    if not args.no_speed:
        speed_table(args)
    if args.vector:
        vector_table(args)
    if args.returns:
        returns_table(args)


if __name__ == "__main__":
    main()
