"""The bench's moving-target section: how continuously each solver's pose follows the target.

The target walks the sweeps of :func:`sim.problems.sweep_paths` (radial lines and circles, step
:data:`sim.problems.SWEEP_STEP`) on the chains of :data:`sim.problems.SWEEP_CHAINS`; every solve
is warm-started from the previous pose (the first from the chain standing straight up), with the
solver's default options. Per solver and chain it reports the worst / p99 / median **joint
jump** (the largest change of any relative joint angle, :func:`bezier_ik.relative_angles`,
between consecutive frames, compared modulo a full turn) [deg], the worst jump off the
workspace's edges (steps ending within 1.5 steps of full reach or of a dominant link's inner
radius, where every exact pose moves like a square root of the distance to the edge), the worst
tip and link errors relative to the chain's length, measured here from the poses, and the share
of frames REACHED. The joint angles along one radial sweep of the paper's arm are kept for the
plot. numpy only (mink and ikpy load MuJoCo when they run).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from bezier_ik.result import IKResult

from ..problems import (
    QUICK_SWEEP_CHAINS,
    SWEEP_CHAINS,
    SWEEP_STEP,
    SweepChain,
    radial_sweep,
    sweep_chain,
    sweep_paths,
)

__all__ = [
    "PLANS",
    "PLOT_SOLVERS",
    "REDUCED",
    "SweepPlan",
    "edge_steps",
    "joint_jumps",
    "plan_for",
    "run_moving_bench",
    "sweep_summary",
    "track",
    "unwrapped_angles",
]

Solver = Callable[..., IKResult]


@dataclass(frozen=True)
class SweepPlan:
    """Which sweeps a solver tracks.

    Attributes:
        chains: Names of :data:`sim.problems.SWEEP_CHAINS`.
        step: Distance between frames [link units].
        radials: Radial lines per chain.
        circles: Circle radii per chain, as fractions from the inner to the outer radius.
    """

    chains: tuple[str, ...]
    step: float
    radials: int
    circles: tuple[float, ...]


PLANS = {
    "full": SweepPlan(tuple(c.name for c in SWEEP_CHAINS), SWEEP_STEP, 4, (0.15, 0.4, 0.65, 0.9)),
    "quick": SweepPlan(QUICK_SWEEP_CHAINS, 0.04, 2, (0.4,)),
    "paper-radial": SweepPlan(("paper",), 0.02, 2, ()),
    "paper-radial-coarse": SweepPlan(("paper",), 0.1, 2, ()),
}
"""The sweep plans: every chain at :data:`sim.problems.SWEEP_STEP` (about 92 000 frames per
solver), a short run (two chains, two radial lines and one circle each at step 0.04: about
1 100), the paper arm's two radial lines (500) and coarser (100)."""

REDUCED = {
    "mink": (("quick", "paper-radial-coarse"), "a QP per step, about 4 ms per tracked solve"),
    "ikpy": (("paper-radial", "paper-radial-coarse"), "SciPy least squares, about 35 ms per solve"),
    "bezier-paper-linear": (
        ("paper-radial", "paper-radial-coarse"),
        "the paper's linear search, up to 12 ms per solve",
    ),
}
"""Solvers that sweep less, for time: their plans (full run, ``--quick``) and why. The full
sweeps would take mink about 6 minutes and ikpy about an hour."""

PLOT_SOLVERS = ("bezier", "fabrik", "ccd", "jacobian-dls", "mink")
"""Solvers drawn in the joint-angle plot, those of them that run (else the first that does)."""


def plan_for(name: str, quick: bool) -> tuple[SweepPlan, str]:
    """The plan of one solver (see :data:`PLANS` and :data:`REDUCED`) and its key."""
    plans = REDUCED[name][0] if name in REDUCED else ("full", "quick")
    key = plans[1] if quick else plans[0]
    return PLANS[key], key


def track(solver: Solver, start: np.ndarray, targets: np.ndarray) -> dict[str, np.ndarray]:
    """Solve every target in turn, each from the previous pose (the first from ``start``).

    Returns:
        ``poses`` (k, m, 2) [link units], ``reached`` (k,) bool, ``tip`` and ``link`` errors
        (k,) [link units] measured from the poses, ``curve`` (k,) the family that placed
        each pose (``"None"`` for solvers without one) and ``seconds`` (k,) per solve [s].
    """
    lengths = np.hypot(*np.diff(start, axis=0).T)
    pose = start
    poses, reached, tip, link, curve, seconds = [], [], [], [], [], []
    clock = time.perf_counter
    for target in targets:
        tic = clock()
        result = solver(pose, target)
        seconds.append(clock() - tic)
        pose = np.array(result.joints, dtype=float)
        poses.append(pose)
        reached.append(bool(result.reached))
        tip.append(float(np.hypot(*(pose[-1] - target))))
        link.append(float(np.max(np.abs(np.hypot(*np.diff(pose, axis=0).T) - lengths))))
        curve.append(str(result.curve))
    return {
        "poses": np.array(poses),
        "reached": np.array(reached, dtype=bool),
        "tip": np.array(tip),
        "link": np.array(link),
        "curve": np.array(curve),
        "seconds": np.array(seconds),
    }


def unwrapped_angles(poses: np.ndarray, base_angle: float = math.pi / 2) -> np.ndarray:
    """Relative joint angles (k, m-1) [rad] of poses (k, m, 2), unwrapped along the sequence.

    As :func:`bezier_ik.relative_angles` (the first from ``base_angle``), frame by frame, then
    :func:`numpy.unwrap` along the frames, so that a turn through +-pi reads as continuous.
    """
    delta = np.diff(poses, axis=1)
    absolute = np.arctan2(delta[..., 1], delta[..., 0])
    first = np.full((len(poses), 1), base_angle)
    relative = np.diff(np.concatenate([first, absolute], axis=1), axis=1)
    relative = (relative + math.pi) % (2.0 * math.pi) - math.pi
    return np.unwrap(relative, axis=0)


def joint_jumps(poses: np.ndarray) -> np.ndarray:
    """Per frame-to-frame step, the largest change of any relative joint angle (k-1,) [deg].

    Angles are compared modulo a full turn, so a wrap at +-180 deg is no jump.
    """
    if len(poses) < 2:
        return np.zeros(0)
    return np.degrees(np.abs(np.diff(unwrapped_angles(poses), axis=0)).max(axis=1))


def edge_steps(chain: SweepChain, targets: np.ndarray, step: float) -> np.ndarray:
    """Which frame-to-frame steps touch the workspace's edges (k-1,) bool.

    A step that starts or ends within 1.5 steps of full reach or (for a dominant link) of the
    inner radius: there every exact pose moves like the square root of the distance to the
    edge (:mod:`bezier_ik.bezier`), so no fixed step bounds the jump.
    """
    r_min, total = chain.reach
    dist = np.hypot(*(targets - np.array(chain.base)).T)
    near = dist >= total - 1.5 * step
    if r_min > 0.0:
        near |= dist <= r_min + 1.5 * step
    return near[1:] | near[:-1]


def sweep_summary(
    solver: Solver, chain: SweepChain, plan: SweepPlan, seed: int, tick: Callable[[int], None]
) -> dict[str, Any]:
    """Track every path of one chain with one solver; the summary statistics.

    Args:
        solver: The solver, bound to its options.
        chain: The chain.
        plan: Step and paths.
        seed: Seed of the paths' directions.
        tick: Called with the number of frames of each path once it is tracked.

    Returns:
        ``frames``, ``worst`` / ``p99`` / ``median`` joint jump [deg] over every step,
        ``inner`` the worst off the workspace's edges, ``tip`` and ``link`` the worst errors
        relative to the chain's length, ``reached`` the share of frames REACHED,
        ``t_median_ms`` the median time per solve [ms], ``worst_at``
        (path, jump [deg], base-target distance [link units]) and ``curves`` (frames per
        family).
    """
    jumps, inner, tips, links, reached, seconds = [], [], [], [], [], []
    worst_at: dict[str, Any] = {"path": "", "jump": 0.0, "distance": math.nan}
    curves: dict[str, int] = {}
    total = math.fsum(chain.lengths)
    paths = sweep_paths(
        chain, step=plan.step, seed=seed, radials=plan.radials, circles=plan.circles
    )
    for label, targets in paths:
        out = track(solver, chain.start(), targets)
        j = joint_jumps(out["poses"])
        if j.size and j.max() > worst_at["jump"]:
            k = int(np.argmax(j))
            distance = float(np.hypot(*(targets[k + 1] - np.array(chain.base))))
            worst_at = {"path": label, "jump": float(j.max()), "distance": distance}
        inner.append(j[~edge_steps(chain, targets, plan.step)])
        jumps.append(j)
        tips.append(out["tip"] / total)
        links.append(out["link"] / total)
        reached.append(out["reached"])
        seconds.append(out["seconds"])
        for name in out["curve"].tolist():
            curves[name] = curves.get(name, 0) + 1
        tick(len(targets))
    j, off_edges = np.concatenate(jumps), np.concatenate(inner)
    return {
        "frames": int(sum(len(r) for r in reached)),
        "worst": float(j.max()),
        "inner": float(off_edges.max()) if off_edges.size else 0.0,
        "p99": float(np.percentile(j, 99)),
        "median": float(np.median(j)),
        "tip": float(np.concatenate(tips).max()),
        "link": float(np.concatenate(links).max()),
        "reached": float(np.concatenate(reached).mean()),
        "t_median_ms": 1e3 * float(np.median(np.concatenate(seconds))),
        "worst_at": worst_at,
        "curves": curves,
    }


def _plot_path(quick: bool) -> tuple[SweepChain, np.ndarray]:
    """The sweep of the plot: the paper's arm, the radial line along +x, outward.

    At the step of the ``full`` or the ``quick`` plan.
    """
    chain = sweep_chain("paper")
    return chain, radial_sweep(chain, 0.0, step=PLANS["quick" if quick else "full"].step)


def frames_of(names: list[str], quick: bool, seed: int) -> int:
    """How many solves the section will make (for a progress bar)."""
    total = 0
    for name in names:
        plan, _ = plan_for(name, quick)
        for chain in plan.chains:
            paths = sweep_paths(
                sweep_chain(chain), step=plan.step, seed=seed, radials=plan.radials,
                circles=plan.circles,
            )  # fmt: skip
            total += sum(len(t) for _, t in paths)
    total += len(_plot_names(names)) * len(_plot_path(quick)[1])
    return total


def run_moving_bench(
    solvers: Mapping[str, Solver],
    *,
    quick: bool = False,
    seed: int = 0,
    tick: Callable[[int], None] = lambda n: None,
    errors: dict[str, str] | None = None,
) -> dict[str, Any]:
    """Track the sweeps with every solver; one row per solver and chain, and the plot's data.

    Args:
        solvers: Name -> solver (the bench's chosen ones, default options).
        quick: Short plans (:data:`PLANS`).
        seed: Seed of the sweep directions.
        tick: Progress callback, called with a number of frames done.
        errors: Where to record the first exception per solver (``"name / moving"``); a solver
            that raises on a chain gets no row for that chain.

    Returns:
        ``settings`` (the plans used, by key, with which solvers used them), ``rows`` (solver,
        chain, plan, step and :func:`sweep_summary`) and ``plot`` (the paper arm's radial line
        along +x: base-target ``distance`` [link units] and per solver the relative joint
        ``angles`` [deg], unwrapped).
    """
    errors = {} if errors is None else errors
    rows: list[dict[str, Any]] = []
    used: dict[str, list[str]] = {}
    for name, solver in solvers.items():
        plan, key = plan_for(name, quick)
        used.setdefault(key, []).append(name)
        for chain_name in plan.chains:
            try:
                summary = sweep_summary(solver, sweep_chain(chain_name), plan, seed, tick)
            except Exception as exc:  # noqa: BLE001 (a failing solver is a result)
                errors.setdefault(f"{name} / moving", f"{type(exc).__name__}: {exc}")
                continue
            rows.append({"solver": name, "chain": chain_name, "plan": key, "step": plan.step}
                        | summary)  # fmt: skip
    return {
        "settings": {
            "plans": {key: asdict(PLANS[key]) | {"solvers": names} for key, names in used.items()},
            "reduced": {k: v[1] for k, v in REDUCED.items() if k in solvers},
            "chains": {c.name: {"base": list(c.base), "lengths": list(c.lengths)}
                       for c in SWEEP_CHAINS},  # fmt: skip
        },
        "rows": rows,
        "plot": _plot_data(solvers, quick, tick, errors),
    }


def _plot_names(names: list[str]) -> list[str]:
    return [n for n in PLOT_SOLVERS if n in names] or names[:1]


def _plot_data(
    solvers: Mapping[str, Solver],
    quick: bool,
    tick: Callable[[int], None],
    errors: dict[str, str],
) -> dict[str, Any]:
    chain, targets = _plot_path(quick)
    names = _plot_names(list(solvers))
    angles: dict[str, list[list[float]]] = {}
    for name in names:
        try:
            poses = track(solvers[name], chain.start(), targets)["poses"]
        except Exception as exc:  # noqa: BLE001
            errors.setdefault(f"{name} / moving", f"{type(exc).__name__}: {exc}")
            continue
        finally:
            tick(len(targets))
        angles[name] = np.degrees(unwrapped_angles(poses)).tolist()
    return {
        "chain": chain.name,
        "path": "radial out 0 deg",
        "distance": np.hypot(*(targets - np.array(chain.base)).T).tolist(),
        "angles": angles,
    }
