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

from .admissible import Admissible, Measure
from .arc import arc_candidate
from .continuous import continuous_candidate
from .frame import EPS as _EPS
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


# Series of asin(y) - y = y^3 / 6 + 3 y^5 / 40 + 5 y^7 / 112 + 35 y^9 / 1152 + O(y^11).
_C3, _C5, _C7, _C9 = 1.0 / 6.0, 3.0 / 40.0, 5.0 / 112.0, 35.0 / 1152.0


def _cyclic_steps(lengths: Sequence[float], dist: float) -> tuple[list[float], list[float], float]:
    """Signed central angles of the links of the convex cyclic polygon closed by ``dist``.

    Every polygon whose longest side is shorter than the sum of the others has a unique
    circumscribed circle (radius ``R = 1 / 2x``). If the circle's centre lies inside the
    polygon, the central angles ``2 asin(s x)`` of all sides add up to 2 pi; otherwise the
    longest side's angle equals the sum of the others', and a link that is the longest side
    steps backwards along the circle. ``x`` is the one root on ``(0, 1 / s_max]``, found by
    the Illinois method (at most 100 evaluations; the fold has its own budget, never the
    caller's). Its precision only shapes the polygon: the fold places joints exactly anyway.

    Returns:
        The signed central angle of each link (clockwise positive), each link's sign (-1 for
        a link that steps backwards) and the sign of the sum of the steps (kept where the
        steps vanish, in the flat limits of the straight chain and the inner boundary).
    """
    sides = [*lengths, dist]
    k_max = max(range(len(sides)), key=sides.__getitem__)
    x_top = 1.0 / sides[k_max]
    asin = math.asin
    two_pi = 2.0 * math.pi
    inside = sum(2.0 * asin(min(1.0, s * x_top)) for s in sides) >= two_pi
    signs = [1.0] * len(sides)
    if not inside:
        signs[k_max] = -1.0

    signed_sum = math.fsum(g * s for g, s in zip(signs, sides, strict=True))

    def residual(x: float) -> float:
        # Centre inside: angles minus 2 pi, rising from -2 pi. Outside: (others - longest) / x,
        # falling from twice the signed sum of the sides (> 0 off the flat limits) to below 0;
        # written as 2 * signed sum + sum of (2 asin(s x) - 2 s x) / x so that the cancellation
        # of the sides happens once, exactly (fsum), and not again at every x.
        if inside:
            total = 0.0
            for s in sides:
                total += asin(min(1.0, s * x))
            return 2.0 * total - two_pi
        total = 0.0
        for g, s in zip(signs, sides, strict=True):
            y = s * x
            if y < 0.01:  # asin(y) - y by its series: the difference cancels below 0.01
                y2 = y * y
                total += g * y * y2 * (_C3 + y2 * (_C5 + y2 * (_C7 + y2 * _C9)))
            else:
                total += g * (asin(min(1.0, y)) - y)
        return 2.0 * signed_sum + 2.0 * total / x if x > 0.0 else 2.0 * signed_sum

    a, b = 0.0, x_top
    fa, fb = residual(a), residual(b)
    x = b if fb == 0.0 else a
    if fa * fb < 0.0:
        for _ in range(100):
            x = b - fb * (b - a) / (fb - fa)
            fx = residual(x)
            if fx * fb < 0.0:
                a, fa = b, fb
            else:
                fa *= 0.5  # Illinois: halve the stale end so that the secant does not stall
            step = abs(x - b)
            b, fb = x, fx
            if fx == 0.0 or step <= 4.0 * _EPS * x:
                break
    link_signs = signs[:-1]
    steps = [g * 2.0 * asin(min(1.0, s * x)) for g, s in zip(link_signs, lengths, strict=True)]
    # The tip's angle is minus the sum of the steps: negative when a link is the longest side
    # of a polygon whose centre lies outside it.
    chord_sign = -1.0 if not inside and k_max < len(lengths) else 1.0
    return steps, link_signs, chord_sign


def fold_candidate(problem: Problem, side: int) -> Candidate:
    """Exact convex pose: the chain on the convex polygon it forms with the base-target chord.

    The joints are the vertices of the convex cyclic polygon with the links and the chord as
    sides (see :func:`_cyclic_steps`); a convex polygon's sides meet only at shared vertices,
    so the pose never crosses itself, whatever the link lengths (with a dominant link the
    circle's centre lies outside the polygon, where the circular arc family has no pose).
    The polygon lies on the ``side`` of the base->target line. Each link's direction comes
    from the inscribed-angle theorem (relative to the chord, well conditioned even where the
    polygon is nearly flat and its radius huge); the last interior joint is the intersection
    of the circle around the joint before it with the circle of the last link's length around
    the target, and the last link points at the target, so the pose reaches exactly to
    rounding. Always succeeds for a reachable target; on the inner boundary the polygon is flat.
    """
    lengths = problem.lengths.tolist()
    n = len(lengths)
    f = frame(problem, side)
    tx, ty = problem.target.tolist()
    steps, signs, chord_sign = _cyclic_steps(lengths, f.dist)
    # Walking clockwise by the signed steps from angle 0, a link from a_k to a_k - step has the
    # direction a_k - step / 2 - sign * pi / 2, and the chord from the base to the tip
    # a_n / 2 - chord_sign * pi / 2: the polygon then lies left of base->target.
    half_pi = 0.5 * math.pi
    a = 0.0
    directions = []
    for step, sign in zip(steps, signs, strict=True):
        directions.append(a - 0.5 * step - sign * half_pi)
        a -= step
    chord = 0.5 * a - chord_sign * half_pi
    u_angle = math.atan2(f.uy, f.ux)
    px, py = f.ox, f.oy
    joints = [(px, py)]
    for i in range(n - 2):
        psi = u_angle + side * (directions[i] - chord)
        px, py = px + lengths[i] * math.cos(psi), py + lengths[i] * math.sin(psi)
        joints.append((px, py))
    if n >= 2:
        # The last interior joint closes the chain exactly: one link from the joint before,
        # the last link's length from the target, on the polygon's side.
        d, rho = lengths[n - 2], lengths[n - 1]
        dist = math.hypot(tx - px, ty - py)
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
    """The chain stretched toward the target (on or beyond the outer boundary).

    :func:`~bezier_ik.chain.stretched_pose` in Python floats (the same operations: offsets
    summed link by link, each joint ``base + offset * u``), cheaper on a chain's few rows.
    """
    f = frame(problem, 1)
    (bx, by), ux, uy = problem.base_xy, f.ux, f.uy
    offset = 0.0
    rows = [(bx + offset * ux, by + offset * uy)]
    for length in problem.lengths_list:
        offset += length
        rows.append((bx + offset * ux, by + offset * uy))
    return Candidate(np.array(rows), "straight")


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
    check: Admissible,
    evaluations: int,
    tried: Iterable[str] = (),
    extra: dict[str, Any] | None = None,
    blocked: bool = False,
    measure: Measure | None = None,
) -> IKResult:
    """Measure a candidate pose and wrap it as an :class:`IKResult` (status by ``check``).

    ``measure`` is ``check``'s measure of ``cand.joints``, if the caller has it: it is reused
    when the curve put the base exactly where it belongs (the joints are then the same).
    """
    joints = np.array(cand.joints)
    if measure is not None and tuple(joints[0].tolist()) != problem.base_xy:
        measure = None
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
        check=check,
        measure=measure,
        blocked=blocked,
        control_points=cand.control_points,
        curve=cand.curve,
        info=info,
    )
