"""The curve families of the exact Bezier solver, the exact fold, and how a pose is chosen.

See :mod:`bezier_ik.bezier` for the method. Every family returns a :class:`Candidate` whose
joints keep every link length exactly (to rounding); ``joints is None`` when the family cannot
hold the chain, and ``converged`` says whether its root finder met machine precision.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from .arc import arc_candidate
from .chain import stretched_pose
from .continuous import continuous_candidate
from .frame import Candidate, Frame, bend_side, frame
from .problem import Problem, finish
from .quadratic import quadratic_candidate
from .result import IKResult

__all__ = [
    "Candidate",
    "Frame",
    "arc_candidate",
    "bend_side",
    "candidate_result",
    "exact_candidates",
    "fold_candidate",
    "folded_candidate",
    "frame",
    "quadratic_candidate",
    "straight_candidate",
]


# --------------------------------------------------------------------------- exact fold


def _reach(lengths: Sequence[float]) -> tuple[float, float]:
    total = math.fsum(lengths)
    return max(0.0, 2.0 * max(lengths) - total), total


def fold_candidate(problem: Problem, side: int) -> Candidate:
    """Exact pose by successive circle-circle intersections (no curve); always succeeds.

    Joint ``i + 1`` is placed at distance ``d_i`` from joint ``i`` and at a distance ``rho`` from
    the target that the rest of the chain can span, ``rho`` chosen proportionally to the rest's
    share of the chain and clamped to the feasible interval; each joint goes to the ``side`` of
    the line from the previous joint to the target.
    """
    lengths = problem.lengths.tolist()
    f = frame(problem, side)
    tx, ty = problem.target.tolist()
    px, py = f.ox, f.oy
    joints = [(px, py)]
    for i in range(len(lengths) - 1):
        d = lengths[i]
        r_lo, r_hi = _reach(lengths[i + 1 :])
        dist = math.hypot(tx - px, ty - py)
        lo, hi = max(r_lo, abs(dist - d)), min(r_hi, dist + d)
        # Keep rho off the ends of its interval when it has room: there the two circles only
        # touch, and the intersection would amplify rounding to sqrt(eps).
        inset = 0.1 * (hi - lo) if hi > lo else 0.0
        rho = (
            min(max(dist * r_hi / (r_hi + d), lo + inset), hi - inset)
            if lo <= hi
            else 0.5 * (lo + hi)
        )
        if dist > 1e-15 * problem.total:
            ex, ey = (tx - px) / dist, (ty - py) / dist
            along = (d * d - rho * rho + dist * dist) / (2.0 * dist)
        else:
            ex, ey, along = f.ux, f.uy, 0.0
        off = math.sqrt(max(0.0, (d - along) * (d + along)))
        px, py = px + along * ex - side * off * ey, py + along * ey + side * off * ex
        joints.append((px, py))
    dist = math.hypot(tx - px, ty - py)
    ex, ey = ((tx - px) / dist, (ty - py) / dist) if dist > 0 else (f.ux, f.uy)
    joints.append((px + lengths[-1] * ex, py + lengths[-1] * ey))
    return Candidate(np.array(joints), "fold", info={"side": side})


# --------------------------------------------------------------------------- boundary poses


def straight_candidate(problem: Problem) -> Candidate:
    """The chain stretched toward the target (on or beyond the outer boundary)."""
    f = frame(problem, 1)
    return Candidate(
        stretched_pose(problem.base, problem.lengths, np.array([f.ux, f.uy])), "straight"
    )


def folded_candidate(problem: Problem) -> Candidate:
    """The chain folded flat toward the target: the closest pose inside the inner disc."""
    f = frame(problem, 1)
    lengths = problem.lengths
    signs = -np.ones(len(lengths))
    signs[int(np.argmax(lengths))] = 1.0
    offsets = np.concatenate([[0.0], np.cumsum(signs * lengths)])
    return Candidate(problem.base + offsets[:, None] * np.array([f.ux, f.uy]), "folded")


# --------------------------------------------------------------------------- selection


def exact_candidates(
    problem: Problem, *, side: int, along: float, curve: str, max_iter: int
) -> tuple[Candidate, list[Candidate]]:
    """The default exact pose for one side and P1 position, and the families tried before it."""
    tried: list[Candidate] = []
    if curve == "auto" and along == 0.5:
        cand, tried = continuous_candidate(problem, side, max_iter)
        if cand.joints is not None and cand.converged:
            return cand, tried
        tried.append(cand)
        families: tuple[str, ...] = ("fold",)
    else:
        families = ("quadratic", "arc", "fold") if curve == "auto" else (curve,)
    for family in families:
        if family == "quadratic":
            cand = quadratic_candidate(problem, side, along, max_iter)
        elif family == "arc":
            cand = arc_candidate(problem, side, max_iter)
        else:
            cand = fold_candidate(problem, side)
        if cand.joints is not None and cand.converged:
            return cand, tried
        tried.append(cand)
    return Candidate(None, curve, evaluations=sum(c.evaluations for c in tried)), tried


def candidate_result(
    problem: Problem,
    cand: Candidate,
    *,
    solver: str,
    tol: float,
    min_clearance: float,
    evaluations: int,
    tried: Iterable[str] = (),
    extra: dict[str, Any] | None = None,
    blocked: bool = False,
) -> IKResult:
    """Measure a candidate pose and wrap it as an :class:`IKResult`."""
    joints = np.array(cand.joints)
    joints[0] = problem.base  # the base is fixed exactly, whatever rounding the curve did
    info: dict[str, Any] = dict(cand.info or {})
    info["weights"] = (1.0, cand.weight, 1.0)
    info["families_tried"] = tuple(tried)
    if extra:
        info.update(extra)
    return finish(
        problem,
        joints,
        solver=solver,
        iterations=evaluations,
        tol=tol,
        converged=cand.converged,
        min_clearance=min_clearance,
        blocked=blocked,
        control_points=cand.control_points,
        curve=cand.curve,
        info=info,
    )
