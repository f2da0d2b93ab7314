"""Anchored poses: the first link turned to a chosen angle, the rest of the chain on a curve.

Near the base every exact curve through base and target bulges around the base: with a floor
under the arm the arc and the fold dip below it, and the paper's parabola cannot hold the
chain at all. Turning the first link away from the floor and laying the other links on an
exact curve from its end to the target gives poses that stand on the floor's side of the
base instead: with the curve bulging away from the base, the chain is the first link plus
a convex polygon beyond it, which crosses neither itself nor the floor below the base.

The sub-chain (links 1..n-1, from joint 1 to the target) is solved by the exact families in
their usual order (:func:`~bezier_ik.families.exact_candidates`), on either side, so an
anchored pose is as exact as any other; it is one more kind of candidate for the pose search
in :mod:`bezier_ik.avoid`, whose grid of angles is documented there.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .families import exact_candidates
from .frame import Candidate
from .problem import Problem

if TYPE_CHECKING:
    from .avoid import Search

__all__ = ["ANCHOR_STEP", "anchor_stage", "anchored_candidate", "first_link_angle"]

ANCHOR_STEP = math.radians(10.0)
"""Step of the first link's direction in the anchored stage [rad] (36 directions a turn)."""


def first_link_angle(joints: np.ndarray) -> float:
    """Direction of a pose's first link [rad]."""
    (x0, y0), (x1, y1) = joints[:2].tolist()
    return math.atan2(y1 - y0, x1 - x0)


def _sub_problem(problem: Problem, joint: tuple[float, float], angle: float) -> Problem | None:
    """The problem of links 1.. from ``joint`` to the target, or None if it cannot reach."""
    lengths = problem.lengths[1:]
    values = lengths.tolist()
    total = math.fsum(values)
    r_min = max(0.0, 2.0 * max(values) - total)
    tx, ty = problem.target.tolist()
    dist = math.hypot(tx - joint[0], ty - joint[1])
    # Strictly inside the sub-chain's annulus: on its edges the rest would lie flat.
    if not r_min < dist < total:
        return None
    direction = np.array([math.cos(angle), math.sin(angle)])
    offsets = np.concatenate([[0.0], np.cumsum(lengths)])
    start = np.asarray(joint) + offsets[:, None] * direction  # only frames a target on joint 1
    start.setflags(write=False)
    return Problem(start, problem.target, lengths, total, r_min, (), problem.link_radius)


def anchored_candidate(
    problem: Problem, angle: float, side: int, *, along: float, curve: str, max_iter: int
) -> Candidate:
    """The exact pose with link 0 at direction ``angle`` [rad] and the rest on a curve.

    The rest bends to ``side`` of the line from joint 1 to the target; the curve family is
    the first of the exact families (or the forced ``curve``) that holds the sub-chain.
    ``joints`` is ``None`` when the rest cannot reach the target from joint 1 or no family
    holds it.
    """
    bx, by = problem.base.tolist()
    d0 = float(problem.lengths[0])
    joint = (bx + d0 * math.cos(angle), by + d0 * math.sin(angle))
    sub = _sub_problem(problem, joint, angle) if problem.n_links >= 2 else None
    if sub is None:
        return Candidate(None, "anchored")
    cand, tried = exact_candidates(sub, side=side, along=along, curve=curve, max_iter=max_iter)
    evaluations = cand.evaluations + sum(c.evaluations for c in tried)
    if cand.joints is None:
        return Candidate(None, "anchored", evaluations=evaluations, converged=False)
    joints = np.vstack([problem.base, cand.joints])
    info = dict(cand.info or {})
    info["anchor"] = {
        "angle": math.remainder(angle, 2.0 * math.pi),
        "side": side,
        "curve": cand.curve,
    }
    return Candidate(
        joints,
        cand.curve,
        cand.control_points,
        cand.weight,
        evaluations,
        cand.converged,
        info,
    )


def anchor_stage(
    search: Search, sides: tuple[int, ...], *, along: float, curve: str, max_iter: int
) -> tuple[Candidate, str] | None:
    """Turn the first link from the default's direction: 0, +step, -step, +2 step, ...

    A direction whose first link alone is not admissible is skipped at once. Otherwise the
    rest of the chain is laid on a curve bending away from the base first (the pose is then
    the first link plus a convex polygon beyond it), then to the other side, unless the side
    is fixed; the first admissible pose is taken. Rejected anchored poses are counted, not
    listed (there can be many).
    """
    problem = search.problem
    check = search.check
    start = first_link_angle(search.default.joints)
    steps = round(math.pi / ANCHOR_STEP)
    bx, by = problem.base.tolist()
    tx, ty = problem.target.tolist()
    d0 = float(problem.lengths[0])
    for k in range(2 * steps):
        angle = start + (k + 1) // 2 * ANCHOR_STEP * (1 if k % 2 else -1)
        jx, jy = bx + d0 * math.cos(angle), by + d0 * math.sin(angle)
        if not check.first_link_ok(jx, jy):
            continue
        # The side of the line joint 1 -> target away from the base.
        away = -1 if (tx - jx) * (by - jy) - (ty - jy) * (bx - jx) > 0.0 else 1
        for s in sorted(sides, key=lambda s: s != away):
            cand = anchored_candidate(
                problem, angle, s, along=along, curve=curve, max_iter=max_iter
            )
            m = search.measure(cand)
            if m is None:
                continue
            degrees = math.degrees(math.remainder(angle, 2.0 * math.pi))
            label = f"anchored angle={degrees:.1f}deg side={s:+d}"
            if m.admissible:
                return cand, label
            search.reject(cand, m, label, record=False)
    return None
