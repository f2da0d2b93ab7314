#!/usr/bin/env python
"""Benchmark of the MuJoCo reach trials: trials per second per core, time to settle, real-time
factor, for the paper's nine targets (one process, so per core).

Run: .venv/bin/python scripts/bench_trials.py [--solver S] [--repeats N] [--motion M]

Prints, from the same run, the bare physics rate (mj_step on the paper's arm at rest) as the
baseline the trial rate is measured against.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import mujoco

from bezier_ik import SOLVERS
from bezier_ik.scenes import PAPER_JOINTS, PAPER_TARGETS
from sim.pipeline.scene import build_scene
from sim.pipeline.trial import run_trial


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--solver", default="bezier" if "bezier" in SOLVERS else "fabrik")
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--motion", default="interpolate")
    args = parser.parse_args()

    # Warm up: build the cached scene and import the solver.
    run_trial(PAPER_TARGETS[0], solver=args.solver, motion=args.motion)

    results = []
    tic = time.perf_counter()
    for _ in range(args.repeats):
        for target in PAPER_TARGETS:
            results.append(run_trial(target, solver=args.solver, motion=args.motion))
    wall = time.perf_counter() - tic

    model = build_scene(PAPER_JOINTS)
    data = mujoco.MjData(model)
    steps = 20000
    t0 = time.perf_counter()
    mujoco.mj_step(model, data, steps)
    step_wall = (time.perf_counter() - t0) / steps

    sim_time = sum(r.sim_time for r in results)
    physics_steps = sim_time / model.opt.timestep
    settle = [r.settle_time for r in results if r.settled]
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} CPUs, Python "
        f"{platform.python_version()}, mujoco {mujoco.__version__}"
    )
    print(
        f"settings: solver {args.solver}, motion {args.motion}, timestep "
        f"{model.opt.timestep} s, {len(results)} trials (9 paper targets x {args.repeats})"
    )
    print(f"trials per second (one core): {len(results) / wall:.0f}")
    print(
        f"wall time per trial: {1e3 * wall / len(results):.2f} ms "
        f"(of which IK {1e3 * sum(r.ik_time for r in results) / len(results):.3f} ms)"
    )
    print(
        f"simulated time to settle: median {statistics.median(settle):.3f} s, max "
        f"{max(settle):.3f} s; settled {len(settle)}/{len(results)}"
    )
    print(
        f"simulated time per trial: {sim_time / len(results):.3f} s; real-time factor "
        f"{sim_time / wall:.0f}x"
    )
    print(f"reach error: max {max(r.reach_error for r in results):.2e} link units")
    print(
        f"baseline: bare mj_step {1e6 * step_wall:.2f} us/step -> real-time factor "
        f"{model.opt.timestep / step_wall:.0f}x; trial loop costs "
        f"{wall / physics_steps / step_wall:.2f}x bare stepping per physics step"
    )
    print(
        f"ratio: trial RTF / bare RTF = {(sim_time / wall) / (model.opt.timestep / step_wall):.2f}"
    )


if __name__ == "__main__":
    main()
