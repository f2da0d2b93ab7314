"""Obstacle avoidance for the Bezier solver: an automatic, bounded search over P1.

The paper (section III.G, Fig. 10) steers the arm around round obstacles by shifting P1
sideways and, when shifting fails, by reflecting it to the other side; its shifts were chosen
by hand. Here the search is automatic and deterministic. Every candidate is a full exact solve,
so whatever pose is returned reaches the target exactly.

Search order (the documented selection rule):

1. The default pose (P1 at ``p1_along``, bending to the chosen side) - returned if its
   clearance is at least ``min_clearance``.
2. On the same side, P1 shifted along the base->target line by ``+-step, +-2 step, ...`` up to
   ``max_shift`` (in units of the base->target distance); at each shift size the two
   directions are both tried and the freer pose (larger clearance) wins. Then the circular arc
   and the exact fold on that side. A direction stops once it has left the interval of P1
   positions where the parabola holds the chain.
3. The same on the reflected side (the paper's reflection), unless the side was fixed.

The first shift size that yields a collision-free pose decides: the collision-free pose
closest to the unobstructed one in P1's position, ties broken by larger clearance. With no
collision-free pose the status is ``BLOCKED`` and the pose is the least-penetrating candidate.
Targets or bases inside an obstacle are ``BLOCKED`` at once, with the reason in ``info``.
"""

from __future__ import annotations

from typing import Any

from .families import arc_candidate, candidate_result, fold_candidate, quadratic_candidate
from .obstacles import ClearanceFunction, Floor, point_segment_distance
from .problem import Problem
from .result import IKResult

__all__ = ["SHIFT_STEP", "MAX_SHIFT", "avoid_obstacles"]

SHIFT_STEP = 0.1
"""Step of P1's shift along the base->target line, as a fraction of the distance."""

MAX_SHIFT = 1.5
"""Largest shift of P1 from its default position, as a fraction of the distance."""


def _inside(problem: Problem) -> str | None:
    """Why no pose can be collision-free (base or target inside an obstacle), or None."""
    r = problem.link_radius
    for k, obstacle in enumerate(problem.obstacles):
        if isinstance(obstacle, Floor):
            if problem.target[1] - r < obstacle.height:
                return f"target is below the floor (obstacle {k}) by the link radius"
            continue
        for name, point in (("target", problem.target), ("base", problem.base)):
            gap = float(point_segment_distance(point, obstacle.a, obstacle.b)) - obstacle.radius - r
            if gap < 0.0:
                return f"{name} {tuple(point.tolist())} is inside obstacle {k} ({obstacle!r})"
    return None


def _attempt(cand: Any, gap: float, label: str) -> dict[str, Any]:
    return {
        "joints": cand.joints,
        "control_points": cand.control_points,
        "clearance": gap,
        "curve": cand.curve,
        "label": label,
    }


def avoid_obstacles(
    problem: Problem,
    default: Any,
    *,
    side: int,
    along: float,
    curve: str,
    max_iter: int,
    tol: float,
    min_clearance: float,
    solver: str,
    fixed_side: bool,
) -> IKResult:
    """Search P1 for an exact, collision-free pose (see the module doc for the rule)."""
    field = ClearanceFunction(problem.obstacles, problem.link_radius)
    attempts: list[dict[str, Any]] = []
    evaluations = default.evaluations
    gap = field(default.joints)
    best, best_gap = default, gap

    def result(cand: Any, *, blocked: bool = False, **extra: Any) -> IKResult:
        rejected = tuple(a for a in attempts if a["joints"] is not cand.joints)
        return candidate_result(
            problem,
            cand,
            solver=solver,
            tol=tol,
            min_clearance=min_clearance,
            evaluations=evaluations,
            blocked=blocked,
            extra={"attempts": rejected, "default_free": cand is default, **extra},
        )

    if gap >= min_clearance:
        return result(default)
    attempts.append(_attempt(default, gap, f"default side={side:+d} along={along:g}"))
    reason = _inside(problem)
    if reason is not None:
        return result(default, blocked=True, reason=reason)

    sides = (side,) if fixed_side else (side, -side)
    steps = round(MAX_SHIFT / SHIFT_STEP)
    for s in sides:
        # Groups of (label, family, P1 along, shift direction), in the order of the rule.
        groups: list[list[tuple[str, str, float, float]]] = []
        if curve in ("auto", "quadratic"):
            if s != side:
                groups.append([(f"reflected side={s:+d} along={along:g}", "q", along, 1.0)])
            for j in range(1, steps + 1):
                shifts = (along + j * SHIFT_STEP, along - j * SHIFT_STEP)
                groups.append(
                    [
                        (f"side={s:+d} along={a:g}", "q", a, d)
                        for a, d in zip(shifts, (1.0, -1.0), strict=True)
                    ]
                )
        if curve in ("auto", "arc"):
            groups.append([(f"arc side={s:+d}", "arc", along, 0.0)])
        if curve in ("auto", "fold"):
            groups.append([(f"fold side={s:+d}", "fold", along, 0.0)])
        # Nearby shifts have nearby solutions: each direction warm-starts from its last one.
        warm: dict[float, dict[str, Any]] = {1.0: {}, -1.0: {}}
        # The positions of P1 where the parabola holds the chain form an interval: once a
        # direction has left it (a failure after a success, or P1 beyond the family's
        # domain), that direction is closed.
        entered = {1.0: False, -1.0: False}
        closed = {1.0: False, -1.0: False}
        for group in groups:
            found = []
            for label, kind, value, direction in group:
                if kind == "q" and closed[direction]:
                    continue
                if kind == "q":
                    state = warm[direction]
                    cand = quadratic_candidate(problem, s, value, max_iter, warm=state)
                    if cand.joints is None or not cand.converged:
                        state.clear()  # a failed solve leaves no useful start behind
                        if entered[direction] or cand.evaluations == 0:
                            closed[direction] = True
                    else:
                        entered[direction] = True
                elif kind == "arc":
                    cand = arc_candidate(problem, s, max_iter)
                else:
                    cand = fold_candidate(problem, s)
                evaluations += cand.evaluations
                if cand.joints is None or not cand.converged:
                    continue
                g = field(cand.joints)
                if g >= min_clearance:
                    found.append((g, cand, label))
                else:
                    attempts.append(_attempt(cand, g, label))
                    if g > best_gap:
                        best, best_gap = cand, g
            if found:
                g, cand, label = max(found, key=lambda item: item[0])
                for other_g, other, other_label in found:
                    if other is not cand:
                        attempts.append(_attempt(other, other_g, other_label))
                return result(cand, chosen=label)
    return result(best, reason="no collision-free pose found by the P1 search")
