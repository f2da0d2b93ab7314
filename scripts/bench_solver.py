#!/usr/bin/env python3
"""Benchmark the Bezier solver (exact and paper modes) against plain FABRIK, in one process.

Sets, all seeded, on the paper's arm (five unit links standing up from the origin):
  random     targets from forward kinematics of uniformly random joint angles;
  near-base  targets at a uniformly random distance below 1.5 from the base;
  obstacles  (with --obstacles) scenes of 1, 3 and 5 random capsules around the default pose.

Prints, per solver and set, the median / p95 / max solve time, iterations, the worst tip and
link errors and the success rate, and the ratio of each solver's median and p95 to FABRIK's
(tol 1e-10) measured in the same run, and to a *bare* FABRIK (:func:`bare_fabrik`: the same
iteration on Python floats at tol 1e-10, with no validation and no result object; the
per-call path's yardstick). The row "bezier: curve work" times only the family candidates
(``exact_candidates``: the root finding; no validation, no admissibility check, no result
object) inside ``solve`` calls on the same targets: the least the per-call path could cost.
Usage:

    .venv/bin/python scripts/bench_solver.py [--n 1000] [--seed 0] [--obstacles]
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import sys
import time
from collections.abc import Callable

import numpy as np

import bezier_ik.bezier as bezier_module
from bezier_ik import SOLVERS
from bezier_ik.scenes import PAPER_JOINTS
from sim.problems import annulus_points, capsule_scenes, fk_targets, stream


def bare_fabrik(joints, target, tol=1e-10, max_iter=10_000):
    """FABRIK on Python floats, nothing else: no validation, no status, no result object.

    Returns:
        ``(xs, ys, iterations)``: the joints' coordinates and the iterations spent.
    """
    rows = joints.tolist()
    xs, ys = [p[0] for p in rows], [p[1] for p in rows]
    tx, ty = float(target[0]), float(target[1])
    n = len(xs) - 1
    lengths = [math.hypot(xs[i + 1] - xs[i], ys[i + 1] - ys[i]) for i in range(n)]
    bx, by = xs[0], ys[0]
    dist = math.hypot(tx - bx, ty - by)
    if dist >= sum(lengths):  # stretched toward the target
        ux, uy = (tx - bx) / dist, (ty - by) / dist
        for i in range(n):
            xs[i + 1], ys[i + 1] = xs[i] + lengths[i] * ux, ys[i] + lengths[i] * uy
        return xs, ys, 0
    for k in range(1, max_iter + 1):
        xs[n], ys[n] = tx, ty
        for i in range(n - 1, -1, -1):  # forward: from the tip on the target
            dx, dy = xs[i] - xs[i + 1], ys[i] - ys[i + 1]
            scale = lengths[i] / math.hypot(dx, dy)
            xs[i], ys[i] = xs[i + 1] + dx * scale, ys[i + 1] + dy * scale
        xs[0], ys[0] = bx, by
        for i in range(n):  # backward: from the pinned base
            dx, dy = xs[i + 1] - xs[i], ys[i + 1] - ys[i]
            scale = lengths[i] / math.hypot(dx, dy)
            xs[i + 1], ys[i + 1] = xs[i] + dx * scale, ys[i] + dy * scale
        if math.hypot(xs[n] - tx, ys[n] - ty) <= tol:
            return xs, ys, k
    return xs, ys, max_iter


def run_bare(targets) -> dict:
    """Time :func:`bare_fabrik` per target (median / p95 / max [µs])."""
    times, iters = [], []
    for target in targets:
        t0 = time.perf_counter()
        _, _, k = bare_fabrik(PAPER_JOINTS, target)
        times.append(time.perf_counter() - t0)
        iters.append(k)
    return {**_timing(times, iters), "n": len(times)}


def _timing(times: list[float], iters: list[int]) -> dict:
    """Median / p95 / max of per-solve times [s] in µs, and the median iteration count."""
    t = np.array(times) * 1e6
    return {
        "median_us": float(np.median(t)),
        "p95_us": float(np.percentile(t, 95)),
        "max_us": float(t.max()),
        "iterations": float(np.median(iters)),
    }


def run(solver: Callable, targets, **options) -> dict:
    times, iters, errors, drifts, reached = [], [], [], [], 0
    for item in targets:
        target, obstacles = item if isinstance(item, tuple) else (item, ())
        t0 = time.perf_counter()
        result = solver(PAPER_JOINTS, target, obstacles=obstacles, **options)
        times.append(time.perf_counter() - t0)
        iters.append(result.iterations)
        errors.append(result.error)
        drifts.append(result.link_error)
        reached += result.reached
    return {
        **_timing(times, iters),
        "worst_error": float(max(errors)),
        "worst_link": float(max(drifts)),
        "success": reached / len(times),
        "n": len(times),
    }


def run_curve_work(targets) -> dict:
    """Time the Bezier solver's family candidates inside each :func:`bezier_ik.solve` call.

    The median / p95 / max [µs] of the time spent in ``exact_candidates`` per call (0 where a
    boundary target needs none), measured by wrapping it for the duration of the run.
    """
    spent = [0.0]
    inner = bezier_module.exact_candidates

    def timed(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return inner(*args, **kwargs)
        finally:
            spent[0] += time.perf_counter() - t0

    times, iters = [], []
    bezier_module.exact_candidates = timed
    try:
        for target in targets:
            spent[0] = 0.0
            iters.append(SOLVERS["bezier"](PAPER_JOINTS, target).iterations)
            times.append(spent[0])
    finally:
        bezier_module.exact_candidates = inner
    return {**_timing(times, iters), "n": len(times)}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1000, help="targets per set (default 1000)")
    parser.add_argument(
        "--n-linear",
        type=int,
        default=50,
        help="targets for the slow paper-linear mode (default 50)",
    )
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--obstacles", action="store_true", help="also time obstacle scenes")
    args = parser.parse_args()
    sets = {
        "random": fk_targets(stream(args.seed, "random"), args.n),
        "near-base": annulus_points(stream(args.seed, "near-base"), args.n, 0.0, 1.5),
    }
    print(
        f"# bench_solver: {platform.platform()}, {os.cpu_count()} CPUs, Python "
        f"{platform.python_version()}, numpy {np.__version__}, seed {args.seed}"
    )
    print(
        "| set | solver | n | median µs | p95 µs | max µs | iters (median) | worst tip err "
        "| worst link err | success | median / FABRIK | p95 / FABRIK | median / bare | p95 / bare |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name, targets in sets.items():
        bare = run_bare(targets)
        print(
            f"| {name} | bare FABRIK (tol 1e-10) | {bare['n']} | {bare['median_us']:.1f} | "
            f"{bare['p95_us']:.1f} | {bare['max_us']:.1f} | {bare['iterations']:.0f} | | | | | | "
            "1.00 | 1.00 |"
        )
        ref = run(SOLVERS["fabrik"], targets, tol=1e-10, max_iter=10_000)
        rows = {
            "fabrik (tol 1e-10)": ref,
            "bezier": run(SOLVERS["bezier"], targets),
            "bezier-paper-binary": run(SOLVERS["bezier-paper-binary"], targets),
            "bezier-paper-linear": run(SOLVERS["bezier-paper-linear"], targets[: args.n_linear]),
        }
        curve = run_curve_work(targets)
        for solver, r in rows.items():
            print(
                f"| {name} | {solver} | {r['n']} | {r['median_us']:.1f} | {r['p95_us']:.1f} | "
                f"{r['max_us']:.1f} | {r['iterations']:.0f} | {r['worst_error']:.2e} | "
                f"{r['worst_link']:.2e} | {r['success']:.1%} | "
                f"{r['median_us'] / ref['median_us']:.2f} | {r['p95_us'] / ref['p95_us']:.2f} | "
                f"{r['median_us'] / bare['median_us']:.2f} | {r['p95_us'] / bare['p95_us']:.2f} |"
            )
        c = curve
        print(
            f"| {name} | bezier: curve work | {c['n']} | {c['median_us']:.1f} | "
            f"{c['p95_us']:.1f} | {c['max_us']:.1f} | {c['iterations']:.0f} | | | | "
            f"{c['median_us'] / ref['median_us']:.2f} | {c['p95_us'] / ref['p95_us']:.2f} | "
            f"{c['median_us'] / bare['median_us']:.2f} | {c['p95_us'] / bare['p95_us']:.2f} |"
        )
        sys.stdout.flush()
    if args.obstacles:
        print("\n| capsules | scenes | median µs | p95 µs | solved (REACHED) | default pose free |")
        print("|---|---|---|---|---|---|")
        for count in (1, 3, 5):
            scenes = capsule_scenes(args.seed, max(50, args.n // 5), count, SOLVERS["bezier"])
            times, solved, free = [], 0, 0
            for case in scenes:
                t0 = time.perf_counter()
                r = SOLVERS["bezier"](
                    case.joints, case.target, obstacles=case.obstacles, link_radius=0.05
                )
                times.append(time.perf_counter() - t0)
                solved += r.reached
                free += bool(r.info.get("default_free"))
            t = np.array(times) * 1e6
            print(
                f"| {count} | {len(scenes)} | {np.median(t):.0f} | {np.percentile(t, 95):.0f} |"
                f" {solved / len(scenes):.1%} | {free / len(scenes):.1%} |"
            )
    return 0


if __name__ == "__main__":
    sys.exit(main())
