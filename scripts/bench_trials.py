#!/usr/bin/env python
"""Benchmark of the MuJoCo reach trials against bare physics on the same model, in one run.

Run: .venv/bin/python scripts/bench_trials.py [--solver S] [--repeats N] [--motion M] [--profile]
     .venv/bin/python scripts/bench_trials.py --old REF [--pairs K] [--repeats N]

For the paper's nine targets (one process, so per core) it prints trials per second, the
real-time factor (simulated time / trial time) and its ratio to that of a bare ``mj_step``
loop on the paper's scene, with where a trial's time goes: solving and planning (``_schedule``),
the control loop (``simulate``) and the rest. Times are CPU times of this process (the machine
is shared: wall-clock times include other programs' turns); the wall-clock ratio is printed
too. Bare stepping is measured between the trials, so both see the same machine. Physics steps
are reported twice: those a trial's result spans (``sim_time``, what the real-time factor
counts) and those MuJoCo simulated (stretches run past the point where a trial ends).

``--old REF`` compares the checkout with git ref ``REF`` instead: each tree's own copy of this
script runs in a process of its own (``REF`` exported with ``git archive``), the two alternated
``--pairs`` times, and the ratios each run measured against its own bare loop are tabulated.
"""

from __future__ import annotations

import sim  # isort: skip (first: it picks MuJoCo's headless GL backend before mujoco loads)

import argparse
import cProfile
import os
import platform
import pstats
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mujoco
import mujoco.rollout
import numpy as np

from bezier_ik import SOLVERS
from bezier_ik.scenes import PAPER_JOINTS, PAPER_TARGETS
from sim.pipeline import trial as trial_module
from sim.pipeline.scene import build_scene
from sim.pipeline.trial import arm_for, run_trial


class Clock:
    """CPU and wall time of named parts, summed."""

    def __init__(self) -> None:
        self.cpu: dict[str, float] = {}
        self.wall: dict[str, float] = {}

    def wrap(self, module: object, name: str) -> None:
        inner = getattr(module, name)

        def timed(*args: object, **kwargs: object) -> object:
            c, w = time.process_time(), time.perf_counter()
            try:
                return inner(*args, **kwargs)
            finally:
                self.cpu[name] = self.cpu.get(name, 0.0) + time.process_time() - c
                self.wall[name] = self.wall.get(name, 0.0) + time.perf_counter() - w

        setattr(module, name, timed)


class StepCounter:
    """Physics steps MuJoCo simulates for the trials: rolled-out stretches and single steps."""

    def __init__(self) -> None:
        self.steps = 0
        rollout, step = sim.Arm.rollout, sim.Arm.step

        def counted_rollout(arm: sim.Arm, setpoints: np.ndarray, steps: int) -> object:
            self.steps += len(setpoints) * steps
            return rollout(arm, setpoints, steps)

        def counted_step(arm: sim.Arm, n: int = 1) -> None:
            self.steps += n
            step(arm, n)

        sim.Arm.rollout, sim.Arm.step = counted_rollout, counted_step


def bare_steps(model: mujoco.MjModel, steps: int, setpoints: np.ndarray) -> tuple[float, float]:
    """CPU and wall seconds of ``steps`` bare ``mj_step`` calls holding ``setpoints``."""
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    data.ctrl[:] = setpoints
    c, w = time.process_time(), time.perf_counter()
    mujoco.mj_step(model, data, steps)
    return time.process_time() - c, time.perf_counter() - w


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--solver", default="bezier" if "bezier" in SOLVERS else "fabrik")
    parser.add_argument("--repeats", type=int, default=20)
    parser.add_argument("--motion", default="interpolate")
    parser.add_argument("--profile", action="store_true", help="print a cProfile of the trials")
    parser.add_argument("--old", help="git ref to compare with, alternated run by run")
    parser.add_argument("--pairs", type=int, default=3, help="old/new run pairs with --old")
    args = parser.parse_args()
    if args.old:
        compare(args)
        return

    plain = build_scene(PAPER_JOINTS)  # the paper's scene, no trial sensors, no obstacle slots
    trial_model = arm_for(np.asarray(PAPER_JOINTS, dtype=float), 0.05, 0).model
    run_trial(PAPER_TARGETS[0], solver=args.solver, motion=args.motion)  # warm up, build scene
    clock = Clock()
    simulated = StepCounter()
    # The control loop was trial._simulate before it moved to sim.pipeline.loop: measure either.
    loop = "simulate" if hasattr(trial_module, "simulate") else "_simulate"
    for name in ("_schedule", loop):
        clock.wrap(trial_module, name)
    clock.wrap(mujoco.rollout.Rollout, "rollout")  # the physics of the stretches
    results, cpu, wall = [], 0.0, 0.0
    bare = {"plain": [0.0, 0.0], "trial model": [0.0, 0.0]}
    profile = cProfile.Profile() if args.profile else None
    for _ in range(args.repeats):
        for target in PAPER_TARGETS:
            c, w = time.process_time(), time.perf_counter()
            if profile:
                profile.enable()
            result = run_trial(target, solver=args.solver, motion=args.motion)
            if profile:
                profile.disable()
            cpu += time.process_time() - c
            wall += time.perf_counter() - w
            results.append(result)
            steps = round(result.sim_time / plain.opt.timestep)
            for name, model in (("plain", plain), ("trial model", trial_model)):
                bc, bw = bare_steps(model, steps, result.setpoints)
                bare[name][0] += bc
                bare[name][1] += bw
    report(args, plain.opt.timestep, results, (cpu, wall), clock, loop, simulated.steps, bare)
    if profile:
        pstats.Stats(profile).sort_stats("tottime").print_stats(15)


def report(
    args: argparse.Namespace,
    timestep: float,
    results: list,
    times: tuple[float, float],
    clock: Clock,
    loop: str,
    simulated: int,
    bare: dict[str, list[float]],
) -> None:
    """Print the measurements of :func:`main`."""
    cpu, wall = times
    n = len(results)
    sim_time = sum(r.sim_time for r in results)
    steps = sim_time / timestep
    settle = [r.settle_time for r in results if r.settled]
    rollout = clock.cpu.get("rollout", 0.0)
    print(f"machine: {platform.machine()}, {os.cpu_count()} CPUs, Python "
          f"{platform.python_version()}, mujoco {mujoco.__version__}")  # fmt: skip
    print(f"settings: solver {args.solver}, motion {args.motion}, timestep "
          f"{timestep} s, {n} trials (9 paper targets x {args.repeats})")  # fmt: skip
    print(f"trials per second (one core, CPU time): {n / cpu:.0f}; wall clock: {n / wall:.0f}")
    ik = 1e3 * sum(r.ik_time for r in results) / n
    print(f"CPU time per trial: {1e3 * cpu / n:.2f} ms: solve + plan "
          f"{1e3 * clock.cpu['_schedule'] / n:.2f} ms (IK {ik:.2f} ms wall), control loop "
          f"{1e3 * clock.cpu[loop] / n:.2f} ms (of which mujoco.rollout {1e3 * rollout / n:.2f} "
          f"ms), rest {1e3 * (cpu - clock.cpu['_schedule'] - clock.cpu[loop]) / n:.2f} "
          "ms")  # fmt: skip
    print(f"simulated time to settle: median {statistics.median(settle):.3f} s, max "
          f"{max(settle):.3f} s; settled {len(settle)}/{n}")  # fmt: skip
    print(f"simulated time per trial: {sim_time / n:.3f} s ({steps / n:.0f} physics steps); "
          f"reach error max {max(r.reach_error for r in results):.2e} link units")  # fmt: skip
    print(f"physics steps simulated per trial: {simulated / n:.0f} "
          f"({simulated / steps:.2f} x those counted)")  # fmt: skip
    for name, (bc, _) in bare.items():
        print(f"bare mj_step ({name}): {1e6 * bc / steps:.2f} us/step CPU -> real-time factor "
              f"{sim_time / bc:.0f}x")  # fmt: skip
    if rollout:
        print(f"mujoco.rollout in the trials: {1e6 * rollout / simulated:.2f} us per step "
              "simulated (state and sensors recorded at every step)")  # fmt: skip
    bc, bw = bare["plain"]
    print(f"trial real-time factor: {sim_time / cpu:.0f}x CPU ({sim_time / wall:.0f}x wall)")
    print(f"ratio: trial RTF / bare RTF (paper scene) = {bc / cpu:.2f} CPU, {bw / wall:.2f} "
          f"wall; control loop alone {bc / clock.cpu[loop]:.2f}; without solve + plan "
          f"{bc / (cpu - clock.cpu['_schedule']):.2f}")  # fmt: skip


ROOT = Path(__file__).resolve().parents[1]
_MEASURES = {
    "trial / bare RTF": r"bare RTF \(paper scene\) = ([0-9.]+) CPU",
    "control loop alone": r"control loop alone ([0-9.]+)",
    "without solve + plan": r"without solve \+ plan ([0-9.]+)",
    "CPU per trial [ms]": r"CPU time per trial: ([0-9.]+) ms",
    "solve + plan [ms]": r"solve \+ plan ([0-9.]+) ms",
    "bare mj_step [us/step]": r"bare mj_step \(plain\): ([0-9.]+) us/step",
}


def compare(args: argparse.Namespace) -> None:
    """Alternate this checkout's benchmark with ``args.old``'s, one process per run."""
    runs: dict[str, list[dict[str, float]]] = {"old": [], "new": []}
    with tempfile.TemporaryDirectory(prefix="bench-trials-") as folder:
        archive = subprocess.run(
            ["git", "-C", str(ROOT), "archive", args.old], capture_output=True, check=True
        ).stdout
        subprocess.run(["tar", "-x", "-C", folder], input=archive, check=True)
        trees = {"old": Path(folder), "new": ROOT}
        for k in range(args.pairs):
            for name in ("old", "new") if k % 2 == 0 else ("new", "old"):
                tree = trees[name]
                command = [sys.executable, str(tree / "scripts" / "bench_trials.py")]
                command += ["--solver", args.solver, "--motion", args.motion]
                command += ["--repeats", str(args.repeats)]
                env = {**os.environ, "PYTHONPATH": str(tree)}
                out = subprocess.run(
                    command, capture_output=True, text=True, env=env, cwd=tree, check=False
                )
                if out.returncode:
                    sys.exit(f"bench_trials: the {name} tree's run failed:\n{out.stderr[-2000:]}")
                runs[name].append(
                    {key: float(m.group(1)) for key, rx in _MEASURES.items()
                     if (m := re.search(rx, out.stdout))}  # fmt: skip
                )
                print(f"run {k + 1}/{args.pairs} {name}: " + ", ".join(
                    f"{key} {value:g}" for key, value in runs[name][-1].items()
                ), flush=True)  # fmt: skip
    print(f"\nold = {args.old}, new = this checkout; {args.pairs} alternated pairs, ranges:")
    print("| measure | old | new |\n|---|---|---|")
    for key in _MEASURES:
        cells = []
        for name in ("old", "new"):
            values = [run[key] for run in runs[name] if key in run]
            cells.append(f"{min(values):g}-{max(values):g}" if values else "-")
        print(f"| {key} | {cells[0]} | {cells[1]} |")
    key = "CPU per trial [ms]"
    pairs = zip(runs["old"], runs["new"], strict=True)
    ratios = sorted(a[key] / b[key] for a, b in pairs if key in a and key in b)
    if ratios:
        print(f"CPU per trial, old / new within each pair: {ratios[0]:.2f}-{ratios[-1]:.2f} "
              f"(median {statistics.median(ratios):.2f})")  # fmt: skip


if __name__ == "__main__":
    main()
