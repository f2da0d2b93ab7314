#!/usr/bin/env python
"""Benchmark of joint-space planning on the seeded random scenes, old against new in one run.

Run: .venv/bin/python scripts/bench_plan.py [--scenes N] [--seed S] [--old REF] [--repeats R]

For each of the scenes of ``bezier-ik trials --scene random:N`` it makes the inputs a trial gives
:func:`sim.pipeline.plan.plan_path` (the start pose, the bound bezier solver's goal in the scene
with the floor, the model's joint limits, :func:`~sim.pipeline.plan.end_margin`), then times
``plan_path`` with this tree's planner and with ``REF``'s (its ``sim/pipeline/clearance.py`` and
``plan.py`` read from git into a temporary package; default ``HEAD``), alternating the two on
each scene so both see the same machine. It prints median / p95 / max milliseconds and clearance
evaluations per plan for the scenes that need a searched path ("planned": the straight ramp is
not certified) and for the rest (the straight-ramp certificate every trial pays), the ratios old
/ new, and whether both planners give the same outcome per scene. Times are CPU times of this
process (the machine is shared: wall-clock times include other programs' turns); repeat and
report ranges.
"""

from __future__ import annotations

import argparse
import importlib
import math
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from bezier_ik import SOLVERS
from bezier_ik.obstacles import Floor
from sim.pipeline import plan as new_plan
from sim.pipeline.params import floor_height
from sim.pipeline.setpoints import joint_angles
from sim.pipeline.track import BoundSolver
from sim.pipeline.trial import arm_for
from sim.problems import trial_scenes

ROOT = Path(__file__).resolve().parents[1]


def old_planner(ref: str, folder: Path) -> object:
    """``REF``'s ``sim/pipeline/plan.py`` (with its ``clearance.py``, ``gaps.py``) as a module."""
    package = folder / "bench_plan_old"
    package.mkdir()
    (package / "__init__.py").write_text("")
    for name in ("gaps.py", "clearance.py", "plan.py"):
        shown = subprocess.run(
            ["git", "-C", str(ROOT), "show", f"{ref}:sim/pipeline/{name}"],
            capture_output=True, text=True, check=False,
        )  # fmt: skip
        if shown.returncode and name == "gaps.py":
            continue  # before the segment distances had their own module
        shown.check_returncode()
        (package / name).write_text(shown.stdout)
    sys.path.insert(0, str(folder))
    return importlib.import_module("bench_plan_old.plan")


def cases(seed: int, count: int) -> list[dict[str, object]]:
    """The plan inputs of each scene, as :func:`sim.pipeline.trial.run_trial` makes them."""
    out = []
    for case in trial_scenes(seed, count):
        radius = case.link_radius
        arm = arm_for(case.joints, radius, len(case.obstacles))
        scene = (*case.obstacles, Floor(floor_height(radius)))
        solver = BoundSolver("bezier", SOLVERS["bezier"], scene, radius, {}, arm.joint_limits)
        ik = solver(case.joints, case.target)
        out.append({
            "lengths": np.hypot(*np.diff(case.joints, axis=0).T),
            "base": case.joints[0], "scene": scene, "radius": radius,
            "limits": arm.joint_limits, "start": joint_angles(case.joints),
            "goal": joint_angles(ik.joints),
        })  # fmt: skip
    return out


def run(module: object, case: dict[str, object]) -> tuple[float, object]:
    """CPU seconds of one plan with ``module``'s planner, and its path."""
    checker = module.PathChecker(
        case["lengths"], case["base"], case["scene"], case["radius"], limits=case["limits"]
    )
    tic = time.process_time()
    margin = module.end_margin(checker, case["start"], case["goal"], module.PLAN_MARGIN)
    path = module.plan_path(case["start"], case["goal"], checker, margin=margin)
    return time.process_time() - tic, path


def outcome(path: object) -> str:
    if path.reason:
        return "no_free_path"
    return "planned" if path.planned else "straight"


def describe(label: str, values: list[float], unit: str, scale: float = 1.0) -> str:
    v = np.asarray(values, dtype=float) * scale
    if not len(v):
        return f"{label}: none"
    p50, p95, top = np.median(v), np.percentile(v, 95), v.max()
    ratio = p95 / p50 if p50 > 0 else math.inf
    spread = f"p95 {p95:.3g}, max {top:.3g} (p95/median {ratio:.2g})"
    return f"{label}: median {p50:.3g} {unit}, {spread}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=300, help="random scenes (default 300)")
    parser.add_argument("--seed", type=int, default=0, help="their seed (default 0)")
    parser.add_argument("--old", default="HEAD", help="git ref of the old planner (default HEAD)")
    parser.add_argument("--repeats", type=int, default=1, help="plans per scene and planner")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        old = old_planner(args.old, Path(folder))
        inputs = cases(args.seed, args.scenes)
        times = {"old": [], "new": []}
        paths = {"old": [], "new": []}
        for case in inputs:
            for name, module in (("old", old), ("new", new_plan)):
                runs = [run(module, case) for _ in range(max(1, args.repeats))]
                times[name].append(min(seconds for seconds, _ in runs))
                paths[name].append(runs[-1][1])  # plans are deterministic: any run's path
    print(
        f"bench_plan: {args.scenes} scenes (seed {args.seed}), old = {args.old}, best of "
        f"{args.repeats}; Python {platform.python_version()}, {platform.machine()}, "
        f"{os.cpu_count()} CPUs (shared: CPU time of this process)"
    )
    kinds = {name: [outcome(p) for p in paths[name]] for name in paths}
    for name in ("old", "new"):
        counts = {k: kinds[name].count(k) for k in ("straight", "planned", "no_free_path")}
        print(f"{name}: outcomes {counts}")
    same = sum(a == b for a, b in zip(kinds["old"], kinds["new"], strict=True))
    equal = sum(
        a.waypoints.shape == b.waypoints.shape and bool(np.all(a.waypoints == b.waypoints))
        for a, b in zip(paths["old"], paths["new"], strict=True)
    )
    print(f"same outcome on {same} of {len(inputs)} scenes, the same path on {equal}")
    for group in ("planned", "straight"):
        # Grouped by the old planner's outcome so both columns hold the same scenes.
        straight = group == "straight"
        chosen = [k for k, o in enumerate(kinds["old"]) if (o == "straight") == straight]
        print(f"\n{group} (by the old planner; {len(chosen)} scenes):")
        for name in ("old", "new"):
            ms = [times[name][k] for k in chosen]
            checks = [paths[name][k].checks for k in chosen]
            print("  " + describe(f"{name} time", ms, "ms", 1e3))
            print("  " + describe(f"{name} checks", checks, "evaluations"))
        if chosen:
            ratio = np.array([times["old"][k] / times["new"][k] for k in chosen])
            total = sum(times["old"][k] for k in chosen) / sum(times["new"][k] for k in chosen)
            print(
                f"  old/new time per scene: median {np.median(ratio):.2f}, "
                f"min {ratio.min():.2f}, max {ratio.max():.2f}; total {total:.2f}"
            )


if __name__ == "__main__":
    main()
