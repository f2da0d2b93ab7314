"""FABRIK with obstacle avoidance, in the manner of Tao, Tao & Yang (2021).

"Extending FABRIK with Obstacle Avoidance" (J. Robotics 5568702): after a link is placed in
either pass of :mod:`bezier_ik.fabrik`, if its capsule overlaps an obstacle it is rotated
about the joint it hangs from by the smallest angle that clears it. The rotation search runs
on Python floats, like the passes.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy.typing as npt

from .fabrik import at_or_beyond_reach, settings, solve_passes, stretched
from .obstacles import Capsule, Floor, Obstacle, _segment_distance
from .problem import BASELINE_TOL, Problem, make_problem, option, tolerance
from .result import IKResult, Status

__all__ = ["fabrik_obstacles"]

# Rotation search: coarse steps of 2 degrees up to half a turn either way, then bisection to
# ~1e-6 rad between the last blocked and the first clear angle.
_ROT_STEP = math.pi / 90.0
_ROT_STEPS = 90
_ROT_BISECT = 22


def _compile_obstacles(obstacles: Sequence[Obstacle]) -> list[tuple[float, ...]]:
    """Obstacles as float tuples: ``(0, ax, ay, bx, by, r)`` capsules, ``(1, h)`` floors."""
    out: list[tuple[float, ...]] = []
    for item in obstacles:
        if isinstance(item, Capsule):
            out.append((0.0, *map(float, item.a), *map(float, item.b), item.radius))
        elif isinstance(item, Floor):
            out.append((1.0, float(item.height)))
    return out


def _link_gap(  # noqa: PLR0917 (hot path: plain floats, no tuples)
    px: float,
    py: float,
    qx: float,
    qy: float,
    first: bool,
    avoid: Sequence[tuple[float, ...]],
    radius: float,
) -> float:
    """Smallest gap of link capsule p-q to the obstacles (the base link may touch the floor)."""
    gap = math.inf
    for ob in avoid:
        if ob[0] == 0.0:
            g = _segment_distance(px, py, qx, qy, ob[1], ob[2], ob[3], ob[4]) - ob[5] - radius
        else:
            low = qy if first else min(py, qy)
            g = low - radius - ob[1]
        gap = min(gap, g)
    return gap


def _clear_link(  # noqa: PLR0917 (hot path: plain floats, no tuples)
    xs: list[float],
    ys: list[float],
    pivot: int,
    moving: int,
    link: int,
    avoid: Sequence[tuple[float, ...]],
    radius: float,
    margin: float,
    signs: tuple[float, ...],
) -> int:
    """Rotate joint ``moving`` about ``pivot`` by the smallest angle that clears the link.

    ``signs`` are the rotation senses tried (+1 counter-clockwise, -1 clockwise).

    Returns 1 if the link was rotated, else 0 (already clear, or no clear angle exists).
    """
    first = link == 0
    cx, cy = xs[pivot], ys[pivot]
    # The base link's floor exemption holds for the base end, whichever end is the pivot.
    ends = (lambda x, y: (cx, cy, x, y)) if pivot < moving else (lambda x, y: (x, y, cx, cy))
    if _link_gap(*ends(xs[moving], ys[moving]), first, avoid, radius) >= margin:
        return 0
    vx = xs[moving] - cx
    vy = ys[moving] - cy

    def gap_at(angle: float) -> float:
        c = math.cos(angle)
        s = math.sin(angle)
        return _link_gap(*ends(cx + c * vx - s * vy, cy + s * vx + c * vy), first, avoid, radius)

    for k in range(1, _ROT_STEPS + 1):
        best = None
        for sign in signs:
            angle = sign * k * _ROT_STEP
            gap = gap_at(angle)
            if gap >= margin and (best is None or gap > best[1]):
                best = (angle, gap)
        if best is not None:
            lo = best[0] - math.copysign(_ROT_STEP, best[0])
            hi = best[0]
            for _ in range(_ROT_BISECT):
                mid = 0.5 * (lo + hi)
                if gap_at(mid) >= margin:
                    hi = mid
                else:
                    lo = mid
            c = math.cos(hi)
            s = math.sin(hi)
            xs[moving] = cx + c * vx - s * vy
            ys[moving] = cy + s * vx + c * vy
            return 1
    return 0


def fabrik_obstacles(
    joints: npt.ArrayLike,
    target: npt.ArrayLike,
    *,
    obstacles: Iterable[object] | None = (),
    link_radius: float = 0.0,
    tol: float | None = None,
    max_iter: int = 2000,
    margin: float = 1e-3,
    joint_limits: Any = None,
    base_angle: float = math.pi / 2,
    **options: Any,
) -> IKResult:
    """FABRIK with obstacle avoidance in the manner of Tao, Tao & Yang (2021).

    Each pass places a link as plain FABRIK does; if the link's capsule then comes closer than
    ``margin`` to an obstacle (a capsule or the floor), the link is rotated about the joint it
    hangs from (the joint placed before it in that pass) by the smallest angle, either way,
    that clears it. The search is bounded: 2-degree steps up to half a turn each way, then 22
    bisection steps; a link that no angle clears is left where FABRIK put it.

    The nearest escape can lead the chain into a dead end on the wrong side of an obstacle
    (the paper's Fig. 10 scene, from the straight start pose); when a solve ends unreached
    with obstacles present, it is repeated from the start pose passing every obstacle
    counter-clockwise, then clockwise: at most three attempts of ``max_iter`` iterations (an
    attempt also stops once 50 iterations cut its error by less than 10 %). The
    best attempt is returned (reached, else collision-free, else closest); its status is
    honest: a reached pose that still collides (or crosses itself) is ``BLOCKED``.

    Args:
        joints: Start pose (m, 2) [link units]; row 0 is the fixed base.
        target: Target (2,) [link units].
        obstacles: Capsules and floors to avoid.
        link_radius: Radius of the link capsules [link units].
        tol: Tip-to-target tolerance [link units]; default 2e-7 times the chain's length
            (1e-6 on the paper's arm).
        max_iter: Most iterations per attempt (forward plus backward pass, with rotations);
            ``iterations`` in the result counts all attempts. Near obstacles the rotations
            fight the reaching passes; 2000 (as plain FABRIK, whose near-boundary targets
            need it) bounds an attempt to ~10 ms on five links.
        margin: Clearance a rotated link keeps from obstacles [link units]; > 0 so that the
            next pass's small moves do not put it straight back into contact.
        joint_limits: ``[(low, high), ...]`` per link on the relative angles [rad], or None:
            the passes are clamped as in :func:`fabrik`; a rotation that clears an obstacle
            may still leave a limit, which the status then reports (``BLOCKED``).
        base_angle: Direction of the first link at relative angle 0 [rad].
        **options: None other; unknown names raise.

    Returns:
        The result, with ``info["rotations"]`` (link rotations of the returned attempt),
        ``info["stalled"]``, ``info["attempts"]`` (attempts run) and ``info["side"]`` (the
        returned attempt's rule: ``"nearest"``, ``"ccw"`` or ``"cw"``).

    Raises:
        BezierIKError: Bad joints, target, obstacles or options.
    """
    name = "fabrik-obstacles"
    tol, max_iter = settings(name, tol, max_iter, options, ("margin", "max_iter", "tol"))
    margin = option(name, "margin", margin, float, low=0.0)
    problem = make_problem(
        joints, target, obstacles, link_radius, joint_limits=joint_limits, base_angle=base_angle
    )
    tol = tolerance(name, tol, problem, BASELINE_TOL)
    if at_or_beyond_reach(problem):
        return stretched(problem, name, tol)
    return _attempts(problem, name, tol, max_iter, margin)


def _attempts(problem: Problem, name: str, tol: float, max_iter: int, margin: float) -> IKResult:
    """Up to three attempts (nearest escape, then counter-clockwise, then clockwise); the best."""
    avoid = _compile_obstacles(problem.obstacles)
    best: IKResult | None = None
    chosen = _SIDES[0][0]
    spent = 0
    attempt = 0
    for number, (side, signs) in enumerate(_SIDES, start=1):
        attempt = number
        clear = (
            functools.partial(
                _clear_link, avoid=avoid, radius=problem.link_radius, margin=margin, signs=signs
            )
            if avoid
            else None
        )
        result = solve_passes(problem, solver=name, tol=tol, max_iter=max_iter, clear=clear)
        spent += result.iterations
        if best is None or _better(result, best):
            best = result
            chosen = side
        if result.reached or result.status is Status.UNREACHABLE or not avoid:
            break
    assert best is not None
    info = {"rotations": 0, **best.info, "attempts": attempt, "side": chosen}
    return dataclasses.replace(best, iterations=spent, info=info)


# Rotation senses tried, in order: Tao et al.'s nearest escape, then always counter-clockwise,
# then always clockwise (passing an obstacle on one fixed side, which the nearest rule can miss
# when the nearest side leads into a dead end).
_SIDES = (("nearest", (1.0, -1.0)), ("ccw", (1.0,)), ("cw", (-1.0,)))


def _better(a: IKResult, b: IKResult) -> bool:
    """Whether pose ``a`` beats ``b``: reached first, then collision-free, then closer."""
    return (not a.reached, a.clearance < 0.0, a.error) < (not b.reached, b.clearance < 0.0, b.error)
