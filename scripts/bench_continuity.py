#!/usr/bin/env python3
"""Benchmark how continuously a solver's pose follows a moving target, and the cost per solve.

Sweeps (all seeded, step 0.005 link units): the target moves along radial lines from just
outside the chain's inner disc to full reach (two outward, two inward) and around circles
of several radii spread over the reachable annulus, on six chains: the paper's (five unit
links standing up from the origin), uneven links, a dominant link, an offset base, 3 links and
8 links. Every solve is warm-started from the previous pose (tracking) with a fixed bend side
(``side="left"`` for ``bezier``; FABRIK has no side option and follows its previous pose).

Per chain and solver it prints the worst / p99 / median joint jump (the largest change of any
relative joint angle, ``bezier_ik.relative_angles``, between consecutive frames) [deg], the
worst jump off the workspace's edges (steps ending within one step of full reach or of a
dominant link's inner radius, where every exact pose moves like a square root), the worst tip
and link errors relative to the chain's length, and the share of frames REACHED. Then, per
chain, how near ``bezier`` stays to the paper's quadratic pose on the radial frames where that
curve holds the chain (share identical, largest and median difference elsewhere).

It also times ``bezier_ik.solve`` on 1000 seeded random reachable targets on the paper's arm;
with ``--baseline DIR`` the same timing (and the same sweeps) run against the package in DIR
(``/work/main``, say) in a child process of the same interpreter, interleaved with this tree's
runs, and the ratio is printed. ``--plot FILE.png`` draws the joint angles along a radial sweep
of the paper's arm (before and after when a baseline is given; needs matplotlib).

The sweeps and the jump measurement are the bench's own (:mod:`sim.problems` sweeps,
:func:`sim.studies.bench_moving.sweep_summary`): ``bezier-ik bench`` reports the same numbers
for every solver at default options; this script fixes ``bezier``'s bend side, adds the paper
deviation and the timing, and compares with a baseline.

Usage:

    .venv/bin/python scripts/bench_continuity.py [--baseline /work/main] [--plot out/c.png]
"""

from __future__ import annotations

import argparse
import functools
import json
import math
import os
import platform
import subprocess
import sys
import tempfile
import time

import numpy as np

from sim.problems import SWEEP_CHAINS, SWEEP_STEP, SweepChain, radial_sweep, sweep_paths
from sim.studies.bench_moving import PLANS, SweepPlan, sweep_summary, track, unwrapped_angles

STEP = SWEEP_STEP
"""Distance the target moves between frames [link units]."""

CHAINS = SWEEP_CHAINS
"""The six chains of the bench's moving-target section (:data:`sim.problems.SWEEP_CHAINS`)."""

FULL = PLANS["full"]
"""Paths per chain: the bench's full plan (four radial lines, four circles)."""


def joint_angles(poses: np.ndarray) -> np.ndarray:
    """Relative joint angles (k, m-1) [rad] of poses (k, m, 2), unwrapped along the sequence."""
    return unwrapped_angles(poses)


def sweep_chain(chain: SweepChain, solver_name: str, *, step: float = STEP, seed: int = 0) -> dict:
    """Track every path of the bench's full plan with one solver (bezier: ``side="left"``).

    The bench's own measurement (:func:`sim.studies.bench_moving.sweep_summary`), with the bend
    side fixed for ``bezier`` (the bench runs default options).
    """
    from bezier_ik import SOLVERS

    options = {"side": "left"} if solver_name == "bezier" else {}
    solver = functools.partial(SOLVERS[solver_name], **options)
    plan = SweepPlan(FULL.chains, step, FULL.radials, FULL.circles)
    return sweep_summary(solver, chain, plan, seed, lambda n: None)


def paper_deviation(chain: SweepChain, *, step: float = STEP, seed: int = 0) -> dict:
    """How far the pose is from the paper's quadratic pose, where that curve holds the chain.

    Along the radial paths of :func:`sweep_paths`, every frame where the paper's search (P1
    centred, ``quadratic_candidate``) finds an exact pose is compared with ``solve``.

    Returns:
        ``held`` frames where the parabola holds, ``same`` the share of them where ``solve``
        returns that very pose (within 1e-12 of the chain length), ``worst`` / ``median`` the
        largest joint-angle difference [deg] over the others.
    """
    from bezier_ik import solve
    from bezier_ik.families import quadratic_candidate
    from bezier_ik.problem import make_problem

    total = math.fsum(chain.lengths)
    held, same, diffs = 0, 0, []
    paths = sweep_paths(chain, step=step, seed=seed, radials=FULL.radials, circles=())
    for _, targets in paths:
        for target in targets:
            problem = make_problem(chain.start(), target)
            if problem.distance >= total * (1 - 1e-12):
                continue
            paper = quadratic_candidate(problem, 1, 0.5, 100)
            if paper.joints is None or not paper.converged:
                continue
            held += 1
            pose = np.array(solve(chain.start(), target, side="left").joints)
            if np.max(np.abs(pose - paper.joints)) <= 1e-12 * total:
                same += 1
            else:
                diff = joint_angles(np.array([paper.joints, pose]))
                diffs.append(math.degrees(float(np.max(np.abs(diff[1] - diff[0])))))
    return {
        "held": held,
        "same": same / held if held else 1.0,
        "worst": max(diffs, default=0.0),
        "median": float(np.median(diffs)) if diffs else 0.0,
    }


# --------------------------------------------------------------------------- timing


def random_targets(n: int, seed: int) -> np.ndarray:
    """``n`` seeded reachable targets of the paper's arm: forward kinematics of uniformly random
    joint angles (half) and uniformly random points of its reachable disc (half)."""
    from bezier_ik import forward_kinematics

    rng = np.random.default_rng(seed)
    half = n // 2
    angles = rng.uniform(-math.pi, math.pi, (half, 5))
    fk = [forward_kinematics((0.0, 0.0), np.ones(5), a)[-1] for a in angles]
    radius = 5.0 * np.sqrt(rng.uniform(0.0, 1.0, n - half))
    phi = rng.uniform(-math.pi, math.pi, n - half)
    disc = np.column_stack([radius * np.cos(phi), radius * np.sin(phi)])
    return np.vstack([np.array(fk), disc])


def time_solves(n: int, seed: int) -> np.ndarray:
    """CPU time of each ``bezier_ik.solve`` call on :func:`random_targets` [us] (n,)."""
    from bezier_ik import solve
    from bezier_ik.scenes import PAPER_JOINTS

    targets = random_targets(n, seed)
    for target in targets[:50]:  # warm up
        solve(PAPER_JOINTS, target)
    out = np.empty(len(targets))
    clock = time.process_time_ns  # CPU time: robust on a shared machine
    for i, target in enumerate(targets):
        t0 = clock()
        solve(PAPER_JOINTS, target)
        out[i] = (clock() - t0) / 1e3
    return out


def paper_radial_angles(step: float = STEP) -> dict[str, list]:
    """Distances and bezier joint angles [deg] along the paper arm's radial sweep at 0 deg."""
    chain = CHAINS[0]
    from bezier_ik import solve

    targets = radial_sweep(chain, 0.0, step=step)
    out = track(functools.partial(solve, side="left"), chain.start(), targets)
    return {
        "distance": np.hypot(*targets.T).tolist(),
        "angles": np.degrees(joint_angles(out["poses"])).tolist(),
        "curve": out["curve"].tolist(),
    }


# --------------------------------------------------------------------------- the report


def _worker(args: argparse.Namespace) -> int:
    """Child process for the baseline: JSON on stdout."""
    if args.worker == "time":
        times = time_solves(args.n, args.seed)
        json.dump({"times": times.tolist()}, sys.stdout)
    else:
        rows = {
            c.name: {s: sweep_chain(c, s, step=args.step, seed=args.seed) for s in ("bezier",)}
            for c in CHAINS
        }
        json.dump({"rows": rows, "plot": paper_radial_angles(args.step)}, sys.stdout)
    return 0


def _child(baseline: str, mode: str, args: argparse.Namespace) -> dict:
    """Run this script's worker on the solver library in ``baseline`` (JSON back).

    Only ``bezier_ik`` comes from the baseline (a folder holding a link to it goes first on
    ``PYTHONPATH``); the sweeps and the measurement are this tree's, so both sides are measured
    the same way even when the baseline predates them.
    """
    cmd = [
        sys.executable, __file__, "--worker", mode, "--n", str(args.n), "--seed",
        str(args.seed), "--step", str(args.step),
    ]  # fmt: skip
    with tempfile.TemporaryDirectory() as shim:
        os.symlink(os.path.join(os.path.abspath(baseline), "bezier_ik"), f"{shim}/bezier_ik")
        root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([shim, root]))
        done = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    return json.loads(done.stdout)


def _plot(path: str, before: dict | None, after: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = (
        [("before (baseline)", before), ("after (this tree)", after)]
        if before
        else [("this tree", after)]
    )
    fig, axes = plt.subplots(
        1, len(panels), figsize=(6 * len(panels), 4), sharey=True, squeeze=False
    )
    for ax, (title, data) in zip(axes[0], panels, strict=True):
        angles = np.array(data["angles"])
        for j in range(angles.shape[1]):
            ax.plot(data["distance"], angles[:, j], label=f"joint {j + 1}")
        ax.set_title(f"paper arm, radial sweep, bezier: {title}")
        ax.set_xlabel("base-target distance [link units]")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("relative joint angle [deg]")
    axes[0][0].legend(fontsize=8)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    os.replace(tmp, path)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--step", type=float, default=STEP)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--n", type=int, default=1000, help="timed targets (default 1000)")
    parser.add_argument("--reps", type=int, default=3, help="interleaved timing runs")
    parser.add_argument("--baseline", help="package root to compare with (e.g. /work/main)")
    parser.add_argument("--plot", help="PNG of joint angles along the paper arm's radial sweep")
    parser.add_argument("--no-fabrik", action="store_true", help="skip the FABRIK reference")
    parser.add_argument("--worker", choices=("time", "sweep"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        return _worker(args)
    import bezier_ik

    print(
        f"# bench_continuity: {platform.platform()}, {os.cpu_count()} CPUs, "
        f"{platform.processor() or platform.machine()}, Python {platform.python_version()}, "
        f"numpy {np.__version__}"
    )
    print(
        f"# this tree: {os.path.dirname(bezier_ik.__file__)}; baseline: {args.baseline}; "
        f"step {args.step}, seed {args.seed}, timed targets {args.n} x {args.reps} runs"
    )
    before = _child(args.baseline, "sweep", args) if args.baseline else None
    print(
        "\n| chain | solver | frames | worst jump [deg] | worst off the edges | p99 | median "
        "| worst at | worst tip / L | worst link / L | reached | families (frames) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    solvers = ("bezier",) if args.no_fabrik else ("bezier", "fabrik")
    for chain in CHAINS:
        rows = []
        if before:
            rows.append(("bezier (before)", before["rows"][chain.name]["bezier"]))
        for s in solvers:
            rows.append((s, sweep_chain(chain, s, step=args.step, seed=args.seed)))
        for name, r in rows:
            label, dist = r["worst_at"]["path"], r["worst_at"]["distance"]
            fams = ", ".join(f"{k} {v}" for k, v in sorted(r["curves"].items()))
            print(
                f"| {chain.name} | {name} | {r['frames']} | {r['worst']:.2f} | {r['inner']:.2f} "
                f"| {r['p99']:.2f} | {r['median']:.3f} | {label} D={dist:.3f} | {r['tip']:.1e} | "
                f"{r['link']:.1e} | {r['reached']:.2%} | {fams} |"
            )
        sys.stdout.flush()
    print(
        "\n| chain | radial frames the paper's parabola holds | same pose as the paper's "
        "| worst difference elsewhere [deg] | median difference elsewhere [deg] |"
    )
    print("|---|---|---|---|---|")
    for chain in CHAINS:
        dev = paper_deviation(chain, step=args.step, seed=args.seed)
        print(
            f"| {chain.name} | {dev['held']} | {dev['same']:.1%} | {dev['worst']:.1f} "
            f"| {dev['median']:.1f} |"
        )
    sys.stdout.flush()
    # Timing: interleave baseline and this tree so that drift of the machine hits both.
    after_t, before_t = [], []
    for _ in range(args.reps):
        if args.baseline:
            before_t.append(np.array(_child(args.baseline, "time", args)["times"]))
        after_t.append(time_solves(args.n, args.seed))
    a = np.concatenate(after_t)
    print("\n| bezier_ik.solve, paper arm | calls | median [us] | p95 [us] |")
    print("|---|---|---|---|")
    print(f"| this tree | {a.size} | {np.median(a):.1f} | {np.percentile(a, 95):.1f} |")
    if before_t:
        b = np.concatenate(before_t)
        print(f"| baseline | {b.size} | {np.median(b):.1f} | {np.percentile(b, 95):.1f} |")
        print(
            f"| ratio (this / baseline) | | {np.median(a) / np.median(b):.2f} | "
            f"{np.percentile(a, 95) / np.percentile(b, 95):.2f} |"
        )
    if args.plot:
        _plot(args.plot, before["plot"] if before else None, paper_radial_angles(args.step))
        print(f"\nplot: {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
