#!/usr/bin/env python3
"""Benchmark admissible poses: self-collision, the floor near the base, joint limits, cost.

Every figure is measured here from the returned joints (numpy segment distances over every
link pair, the floor height, ``bezier_ik.relative_angles``), not read from the result, so the
same script measures any checkout, including one whose solvers know nothing of
self-collision or limits. Sets, all seeded:

  self       random reachable targets (forward kinematics of uniform angles) on four chains,
             no obstacles: the share of reaching poses that cross themselves (segments meet)
             or touch (capsules of radius 0.05 overlap), per solver;
  near-base  the paper's arm (five unit links up from (0, 0)) with the harness's link radius
             0.05 and floor at y = -0.1, targets uniform in the disc of radius 1.0 (and the
             annulus 0.3-1.5) above the floor: the share reached collision-free (REACHED and
             measured free of the floor and of itself) and the false REACHED;
  limits     targets by forward kinematics of random in-limit angles (a solution exists by
             construction), the harness's ranges (base +-100 deg, others +-170 deg) and
             +-60 deg on every joint: the share REACHED within the limits and the false
             REACHED (REACHED but outside), per solver; a checkout whose solvers refuse
             ``joint_limits`` is solved without them and its in-limit poses counted;
  cost       per-call time of ``bezier`` (and of the self-clearance check alone), and with
             ``--baseline`` the same rounds timed by another interpreter/checkout in a child
             process, alternating round by round; the best round of each side and the ratio.

Usage:

    .venv/bin/python scripts/bench_limits.py [--n 400] [--seed 0]
        [--sets self,near-base,limits,cost] [--repeats 15]
        [--baseline "PYTHONPATH=/work/main /work/main/.venv/bin/python"]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import shlex
import subprocess
import sys
import time

import numpy as np

import bezier_ik
from bezier_ik import SOLVERS, Floor, forward_kinematics, relative_angles
from bezier_ik.obstacles import segment_distances

PAPER = forward_kinematics((0.0, 0.0), np.ones(5), np.zeros(5))
CHAINS = {
    "paper 5x1": np.ones(5),
    "uneven": np.array([1.6, 0.4, 1.2, 0.7, 1.1]),
    "dominant": np.array([2.5, 0.6, 0.8, 0.5]),
    "8 links": np.full(8, 0.625),
}
LINK_RADIUS = 0.05
FLOOR = -0.1
ARM5 = np.radians([[-100.0, 100.0]] + [[-170.0, 170.0]] * 4)
SIXTY = np.radians([[-60.0, 60.0]] * 5)
LIMIT_TOL = 1e-9  # [rad]
PAPER_FAST = {"n": 1001, "k": 200}  # paper modes at reduced n, k: the same rule, 10x faster


# --------------------------------------------------------------------------- measurements


def self_distance(joints: np.ndarray) -> float:
    """Smallest distance between non-adjacent link segments (inf below three links)."""
    n = len(joints) - 1
    pairs = [(i, j) for i in range(n) for j in range(i + 2, n)]
    if not pairs:
        return math.inf
    i, j = np.array(pairs).T
    return float(segment_distances(joints[i], joints[i + 1], joints[j], joints[j + 1]).min())


def floor_gap(joints: np.ndarray) -> float:
    return float(joints[1:, 1].min()) - LINK_RADIUS - FLOOR


def relative(joints: np.ndarray) -> np.ndarray:
    """``bezier_ik.relative_angles`` without its validation (a failed pose may be degenerate)."""
    delta = np.diff(joints, axis=0)
    absolute = np.arctan2(delta[:, 1], delta[:, 0])
    wrapped = (np.diff(np.concatenate([[math.pi / 2], absolute])) + math.pi) % (2 * math.pi)
    wrapped -= math.pi
    return np.where(wrapped <= -math.pi, wrapped + 2 * math.pi, wrapped)


def limit_excess(joints: np.ndarray, limits: np.ndarray) -> float:
    angles = relative(joints)
    return float(np.max(np.maximum(limits[:, 0] - angles, angles - limits[:, 1])))


def _check_relative() -> None:
    pose = forward_kinematics((0.0, 0.0), np.ones(5), [0.3, -2.0, 3.1, -3.1, 1.0])
    assert np.allclose(relative(pose), relative_angles(pose))


def takes_limits(name: str) -> bool:
    try:
        SOLVERS[name](PAPER, (3.0, 2.0), joint_limits=ARM5.tolist())
    except bezier_ik.BezierIKError:
        return False
    return True


def options_for(name: str) -> dict:
    return dict(PAPER_FAST) if name.startswith("bezier-paper") else {}


# --------------------------------------------------------------------------- target sets


def fk_targets(rng, lengths, n, limits=None):
    low, high = (-np.pi, np.pi) if limits is None else (limits[:, 0], limits[:, 1])
    angles = rng.uniform(low, high, (n, len(lengths)))
    return [forward_kinematics((0.0, 0.0), lengths, a)[-1] for a in angles]


def near_base_targets(rng, n, r_lo, r_hi):
    out = []
    while len(out) < n:
        p = rng.uniform(-r_hi, r_hi, 2)
        if r_lo <= math.hypot(*p) <= r_hi and p[1] - LINK_RADIUS > FLOOR:
            out.append(p)
    return out


# --------------------------------------------------------------------------- sets


def bench_self(args) -> None:
    print("\n## self: reaching poses that cross or touch themselves (no obstacles)")
    print(f"{args.n} targets per chain, chains: {', '.join(CHAINS)}; touching = capsules of")
    print(f"radius {LINK_RADIUS} overlap; 'reaching' = tip and links within 1e-6 (paper modes")
    print("1e-2, their accuracy) whatever the status\n")
    print("| solver | REACHED | reaching | crossing (of reaching) | touching (of reaching) |")
    print("|---|---:|---:|---:|---:|")
    rng = np.random.default_rng(args.seed)
    sets = {c: fk_targets(rng, lengths, args.n) for c, lengths in CHAINS.items()}
    for name in SOLVERS:
        reached = reaching = crossing = touching = total = 0
        for chain, lengths in CHAINS.items():
            start = forward_kinematics((0.0, 0.0), lengths, np.zeros(len(lengths)))
            for target in sets[chain]:
                r = SOLVERS[name](start, target, **options_for(name))
                total += 1
                reached += r.status.value == "reached"
                tol = 1e-2 if name.startswith("bezier-paper") else 1e-6
                if math.dist(r.joints[-1], target) > tol or r.link_error > tol:
                    continue
                reaching += 1
                d = self_distance(np.asarray(r.joints))
                crossing += d == 0.0
                touching += d < 2.0 * LINK_RADIUS
        print(
            f"| {name} | {reached / total:.1%} | {reaching / total:.1%} | "
            f"{crossing / max(reaching, 1):.2%} | {touching / max(reaching, 1):.2%} |"
        )


def bench_near_base(args) -> None:
    print("\n## near-base: the paper's arm over the floor (y = -0.1, link radius 0.05)")
    print("collision-free = REACHED and, measured here, floor gap >= 0 and no overlapping")
    print("non-adjacent capsules; false REACHED = REACHED but not collision-free\n")
    print("| targets | n | bezier collision-free | bezier false REACHED | BLOCKED | other |")
    print("|---|---:|---:|---:|---:|---:|")
    for r_lo, r_hi in ((0.0, 1.0), (0.3, 1.5)):
        rng = np.random.default_rng(args.seed + 1)
        targets = near_base_targets(rng, args.n, r_lo, r_hi)
        free = false = blocked = other = 0
        for t in targets:
            r = SOLVERS["bezier"](PAPER, t, obstacles=[Floor(FLOOR)], link_radius=LINK_RADIUS)
            j = np.asarray(r.joints)
            ok = floor_gap(j) >= 0.0 and self_distance(j) - 2 * LINK_RADIUS > 0.0
            status = r.status.value
            free += status == "reached" and ok
            false += status == "reached" and not ok
            blocked += status == "blocked"
            other += status not in ("reached", "blocked")
        n = len(targets)
        print(
            f"| {r_lo}-{r_hi} from the base | {n} | {free / n:.1%} | {false / n:.1%} | "
            f"{blocked / n:.1%} | {other / n:.1%} |"
        )


def bench_limits(args) -> None:
    print("\n## limits: targets from random in-limit angles (a solution exists)")
    print("within = REACHED and every relative angle within its limits (measured here)\n")
    print("| solver | limits | given to solver | within | false REACHED | REACHED | median [us] |")
    print("|---|---|---|---:|---:|---:|---:|")
    for label, limits in (("arm5 +-100/170", ARM5), ("+-60 all", SIXTY)):
        rng = np.random.default_rng(args.seed + 2)
        targets = fk_targets(rng, np.ones(5), args.n, limits)
        for name in SOLVERS:
            given = takes_limits(name)
            opts = options_for(name)
            if given:
                opts["joint_limits"] = limits.tolist()
            within = false = reached = 0
            times = []
            for t in targets:
                t0 = time.perf_counter()
                r = SOLVERS[name](PAPER, t, **opts)
                times.append(time.perf_counter() - t0)
                ok = limit_excess(np.asarray(r.joints), limits) <= LIMIT_TOL
                is_reached = r.status.value == "reached"
                reached += is_reached
                within += is_reached and ok
                false += is_reached and not ok
            n = len(targets)
            print(
                f"| {name} | {label} | {'yes' if given else 'no'} | {within / n:.1%} | "
                f"{false / n:.1%} | {reached / n:.1%} | {np.median(times) * 1e6:.0f} |"
            )


# --------------------------------------------------------------------------- cost


def cost_workloads(n: int, seed: int) -> dict[str, list]:
    """(target, obstacles, options) per workload; limits only where the checkout takes them."""
    rng = np.random.default_rng(seed + 3)
    floor = (Floor(FLOOR),)
    limits = {"joint_limits": ARM5.tolist()} if takes_limits("bezier") else {}
    return {
        "free space": [(t, (), {}) for t in fk_targets(rng, np.ones(5), n)],
        "free space + floor": [(t, floor, {}) for t in fk_targets(rng, np.ones(5), n)],
        "near base + floor": [(t, floor, {}) for t in near_base_targets(rng, n, 0.0, 1.0)],
        "arm5 in-limit targets (+ limits if taken)": [
            (t, (), limits) for t in fk_targets(rng, np.ones(5), n, ARM5)
        ],
    }


def time_round(items: list) -> float:
    """One round: every target of a workload once; mean time per call [s]."""
    t0 = time.perf_counter()
    for target, obstacles, options in items:
        SOLVERS["bezier"](PAPER, target, obstacles=obstacles, link_radius=LINK_RADIUS, **options)
    return (time.perf_counter() - t0) / len(items)


def serve(n: int, seed: int) -> None:
    """Time one round of the named workload per line on stdin (the baseline's side)."""
    work = cost_workloads(n, seed)
    print("ready", flush=True)
    for line in sys.stdin:
        print(json.dumps(time_round(work[line.strip()])), flush=True)


def self_check_cost() -> None:
    """Cost of the self-clearance measure alone, on bezier's poses of random targets."""
    try:
        from bezier_ik.self_collision import closest_pair  # noqa: PLC0415 (absent before)
    except ImportError:
        print("self-clearance check: not in this checkout\n")
        return
    rng = np.random.default_rng(5)
    for label, lengths in (("paper 5x1", np.ones(5)), ("8 links", np.full(8, 0.625))):
        start = forward_kinematics((0.0, 0.0), lengths, np.zeros(len(lengths)))
        rows = [SOLVERS["bezier"](start, t).joints.tolist() for t in fk_targets(rng, lengths, 200)]
        best = math.inf
        for _ in range(5):
            t0 = time.perf_counter()
            for r in rows:
                closest_pair(r)
            best = min(best, (time.perf_counter() - t0) / len(rows))
        print(f"self-clearance check, {label}: {best * 1e6:.1f} us per pose (best of 5 rounds)")
    print()


def bench_cost(args) -> None:
    print("\n## cost: bezier per call (paper arm, link radius 0.05)")
    rounds = args.repeats
    print(f"{args.n} targets per workload; {rounds} rounds each, this checkout and the baseline")
    print("alternating round by round (the baseline in a child process); best round each\n")
    self_check_cost()
    work = cost_workloads(args.n, args.seed)
    child = None
    if args.baseline:
        cmd = shlex.split(args.baseline)
        env = dict(os.environ)
        while cmd and "=" in cmd[0]:
            key, value = cmd.pop(0).split("=", 1)
            env[key] = value
        child = subprocess.Popen(
            [*cmd, os.path.abspath(__file__), "--serve", "--n", str(args.n), "--seed",
             str(args.seed)],
            env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
        )  # fmt: skip
        assert child.stdout.readline().strip() == "ready"
    print("| workload | this [us] | baseline [us] | ratio this / baseline |")
    print("|---|---:|---:|---:|")
    for name, items in work.items():
        mine, base = [], []
        for _ in range(rounds):
            mine.append(time_round(items))
            if child is not None:
                child.stdin.write(name + "\n")
                child.stdin.flush()
                base.append(json.loads(child.stdout.readline()))
        this = min(mine)
        if base:
            other = min(base)
            print(f"| {name} | {this * 1e6:.1f} | {other * 1e6:.1f} | {this / other:.2f} |")
        else:
            print(f"| {name} | {this * 1e6:.1f} | - | - |")
    if child is not None:
        child.stdin.close()
        child.wait()


# --------------------------------------------------------------------------- main


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--n", type=int, default=400, help="targets per set")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--sets", default="self,near-base,limits,cost")
    parser.add_argument("--baseline", default="", help="interpreter command for the ratio")
    parser.add_argument("--repeats", type=int, default=15, help="alternating timing rounds")
    parser.add_argument("--serve", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.serve:
        serve(args.n, args.seed)
        return
    try:
        rev = subprocess.run(
            ["git", "-C", os.path.dirname(bezier_ik.__file__), "rev-parse", "--short", "HEAD"],
            capture_output=True, text=True, check=False,
        ).stdout.strip()  # fmt: skip
    except OSError:
        rev = "?"
    print("# bench_limits")
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, load {os.getloadavg()[0]:.1f}")  # fmt: skip
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, bezier_ik from "
          f"{os.path.dirname(bezier_ik.__file__)} ({rev})")  # fmt: skip
    print(f"settings: n={args.n} per set, seed={args.seed}, sets={args.sets}, "
          f"paper modes at n={PAPER_FAST['n']}, k={PAPER_FAST['k']}")  # fmt: skip
    _check_relative()
    sets = args.sets.split(",")
    for key, bench in (
        ("self", bench_self),
        ("near-base", bench_near_base),
        ("limits", bench_limits),
        ("cost", bench_cost),
    ):
        if key in sets:
            bench(args)


if __name__ == "__main__":
    main()
