"""The bench's in-limit section: targets that have a pose within the joint limits, by construction.

Two sets on the paper's arm (:func:`sim.problems.limit_targets`: tips of forward kinematics of
angles drawn uniformly within the limits): ``arm5``, the ranges of the harness's arm model
(:func:`sim.pipeline.params.joint_ranges`: base +-100 deg, the others +-170 deg), and
``sixty``, +-60 deg on every joint. Every solver runs with ``joint_limits`` (one ``(low, high)``
pair per link on :func:`bezier_ik.relative_angles`; mink and ikpy take the same pairs and put
them into their model's joint ranges). **Success is measured here**, from the returned pose:
status REACHED, tip within :data:`sim.studies.bench.BENCH_TOL` of the target, every link within
it of its length, and every relative angle within its limits to
:data:`bezier_ik.limits.LIMIT_TOL`. A REACHED pose that fails the measurement is a *false
REACHED*. numpy only.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from bezier_ik.chain import link_lengths, max_link_error
from bezier_ik.limits import LIMIT_TOL, JointLimits, link_angles
from bezier_ik.result import IKResult, Status
from bezier_ik.scenes import PAPER_JOINTS

from ..pipeline.params import joint_ranges
from ..problems import limit_targets, stream

__all__ = ["LIMIT_SETS", "LIMIT_SET_NOTES", "limit_sets", "measure_limits", "run_limits_bench"]

Solver = Callable[..., IKResult]

LIMIT_SET_NOTES = {
    "arm5": "the arm model's ranges: base +-100 deg, the others +-170 deg",
    "sixty": "+-60 deg on every joint",
}
"""One line per in-limit set, for reports."""

LIMIT_SETS = tuple(LIMIT_SET_NOTES)
"""The in-limit sets, in table order."""


def limit_sets(n_links: int = 5) -> dict[str, np.ndarray]:
    """The limits of each set (n_links, 2) [rad]."""
    return {
        "arm5": joint_ranges(n_links),
        "sixty": np.tile(np.radians([-60.0, 60.0]), (n_links, 1)),
    }


def measure_limits(
    result: IKResult, target: np.ndarray, limits: np.ndarray, tol: float
) -> dict[str, Any]:
    """The bench's own verdict on one pose: reached, within limits, the worst excess.

    Args:
        result: What the solver returned.
        target: The target (2,) [link units].
        limits: One ``(low, high)`` pair per link (n, 2) [rad].
        tol: Tip and link tolerance [link units].

    Returns:
        ``status``, ``reached`` (the solver's REACHED), ``exact`` (tip and links within
        ``tol``), ``within`` (every angle within its limits), ``success`` (all three) and
        ``excess`` (the largest amount an angle leaves its limits, negative inside) [rad].
    """
    joints = np.asarray(result.joints, dtype=float)
    drift = max_link_error(joints, link_lengths(PAPER_JOINTS))
    bounds = JointLimits(tuple(limits[:, 0].tolist()), tuple(limits[:, 1].tolist()))
    excess, _ = bounds.excess(link_angles(joints.tolist(), math.pi / 2))
    exact = math.dist(joints[-1], target) <= tol and drift <= tol
    reached = result.status is Status.REACHED
    within = excess <= LIMIT_TOL
    return {
        "status": result.status.value,
        "reached": reached,
        "exact": exact,
        "within": within,
        "success": reached and exact and within,
        "excess": float(excess),
    }


def _row(name: str, set_name: str, samples: list[dict[str, Any]], raised: int) -> dict[str, Any]:
    n = len(samples) + raised
    count = {k: sum(bool(s[k]) for s in samples) for k in ("success", "reached", "within")}
    false = sum(s["reached"] and not s["success"] for s in samples)
    times = [s["time"] for s in samples]
    statuses: dict[str, int] = {}
    for s in samples:
        statuses[s["status"]] = statuses.get(s["status"], 0) + 1
    excess = [s["excess"] for s in samples]
    return {
        "solver": name,
        "set": set_name,
        "n": n,
        "raised": raised,
        "success": count["success"] / n,
        "reached": count["reached"] / n,
        "within": count["within"] / n,
        "false_reached": false / n,
        "excess_max_deg": math.degrees(max(excess)) if excess else math.nan,
        "t_median_ms": 1e3 * float(np.median(times)) if times else math.nan,
        "statuses": statuses,
    }


def run_limits_bench(
    solvers: Mapping[str, Solver],
    n: int,
    *,
    seed: int = 0,
    tol: float,
    tick: Callable[[int], None] = lambda k: None,
    errors: dict[str, str] | None = None,
) -> dict[str, Any]:
    """Every solver on both in-limit sets, with the limits given; one row per solver and set.

    Args:
        solvers: Name -> solver.
        n: Targets per set.
        seed: Seed of the sets.
        tol: Tip and link tolerance of success [link units].
        tick: Progress callback, called once per solve.
        errors: Where to record the first exception per solver and set
            (``"name / limits sixty"``); a solve that raises counts as a failure.

    Returns:
        ``settings`` (sets, their limits [deg], notes) and ``rows``: ``success`` (REACHED,
        exact and within the limits, measured here), ``reached`` (the solver's REACHED),
        ``within`` (the pose within the limits, whatever its status), ``false_reached``
        (REACHED but not a success), ``excess_max_deg`` (the largest excess over every pose,
        negative when all lie strictly inside), ``t_median_ms``, ``statuses``; shares of ``n``.
    """
    errors = {} if errors is None else errors
    sets = limit_sets(len(PAPER_JOINTS) - 1)
    targets = {
        name: limit_targets(stream(seed, f"limits-{name}"), n, limits)[0]
        for name, limits in sets.items()
    }
    rows = []
    for name, solver in solvers.items():
        for set_name, limits in sets.items():
            pairs = limits.tolist()
            samples, raised = [], 0
            for target in targets[set_name]:
                tic = time.perf_counter()
                try:
                    result = solver(PAPER_JOINTS, target, joint_limits=pairs)
                except Exception as exc:  # noqa: BLE001 (a failing solver is a result)
                    raised += 1
                    errors.setdefault(
                        f"{name} / limits {set_name}", f"{type(exc).__name__}: {exc}"
                    )
                    tick(1)
                    continue
                seconds = time.perf_counter() - tic
                samples.append(measure_limits(result, target, limits, tol) | {"time": seconds})
                tick(1)
            rows.append(_row(name, set_name, samples, raised))
    return {
        "settings": {
            "n_per_set": n,
            "sets": {
                k: {"note": LIMIT_SET_NOTES[k], "limits_deg": np.degrees(v).tolist()}
                for k, v in sets.items()
            },
            "limit_tol_rad": LIMIT_TOL,
        },
        "rows": rows,
    }
