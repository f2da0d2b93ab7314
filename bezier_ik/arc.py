"""The whole-workspace extension: the circular arc through base and target.

The arc is the rational quadratic Bezier on the same three control points as the paper's curve,
with weight ``cos(theta / 2)`` on P1 (negative for a major arc). Its chord equation is smooth
in the arc angle and is solved by Brent's bracketing method.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np

from .frame import EPS as _EPS
from .frame import Candidate, control_polygon, frame
from .problem import Problem

__all__ = ["ArcSolution", "arc_candidate", "arc_solution"]


def _brent(f: Any, a: float, b: float, fa: float, fb: float, xtol: float, max_iter: int):
    """Brent's method on a bracket with ``fa * fb <= 0``; returns (x, fx, evaluations, ok)."""
    if fa == 0.0:
        return a, fa, 0, True
    if fb == 0.0:
        return b, fb, 0, True
    c, fc = a, fa
    d = e = b - a
    for k in range(1, max_iter + 1):
        if (fb > 0) == (fc > 0):
            c, fc = a, fa
            d = e = b - a
        if abs(fc) < abs(fb):
            a, b, c = b, c, b
            fa, fb, fc = fb, fc, fb
        tol1 = 2.0 * _EPS * abs(b) + 0.5 * xtol
        xm = 0.5 * (c - b)
        if abs(xm) <= tol1 or fb == 0.0:
            return b, fb, k - 1, True
        if abs(e) >= tol1 and abs(fa) > abs(fb):
            s = fb / fa
            if a == c:
                p, q = 2.0 * xm * s, 1.0 - s
            else:
                q, r = fa / fc, fb / fc
                p = s * (2.0 * xm * q * (q - r) - (b - a) * (r - 1.0))
                q = (q - 1.0) * (r - 1.0) * (s - 1.0)
            if p > 0:
                q = -q
            p = abs(p)
            if 2.0 * p < min(3.0 * xm * q - abs(tol1 * q), abs(e * q)):
                e, d = d, p / q
            else:
                d = e = xm
        else:
            d = e = xm
        a, fa = b, fb
        b += d if abs(d) > tol1 else math.copysign(tol1, xm)
        fb = f(b)
    return b, fb, max_iter, False


class ArcSolution(NamedTuple):
    """The arc that holds the chain: its angle, each link's chord angle, its radius.

    Attributes:
        theta: Arc angle from base to target [rad], in ``(0, 2 pi)``.
        steps: Chord angle of each link [rad].
        radius: Radius [link units].
        evaluations: Residual evaluations spent.
        converged: Whether the root finder met its tolerance within the budget.
    """

    theta: float
    steps: list[float]
    radius: float
    evaluations: int
    converged: bool


def _by_arc_angle(lengths: list[float], dist: float, total: float, max_iter: int) -> ArcSolution:
    """``D >= d_max``: the unknown is the arc angle ``theta`` over ``(0, 2 pi)``."""
    ratios = [d / dist for d in lengths]
    count = 0
    asin = math.asin

    def excess(theta: float) -> float:  # (chord angles - theta) / theta
        nonlocal count
        count += 1
        if theta <= 0.0:
            return total / dist - 1.0
        half_sin = math.sin(0.5 * theta)
        acc = 0.0
        for r in ratios:
            y = r * half_sin
            acc += asin(y if y < 1.0 else 1.0)  # min(1.0, y), without the call
        return (2.0 * acc - theta) / theta

    theta, _, _, ok = _brent(excess, 0.0, 2.0 * math.pi, total / dist - 1.0, -1.0, 1e-15, max_iter)
    half_sin = math.sin(0.5 * theta)
    steps = [2.0 * asin(min(1.0, r * half_sin)) for r in ratios]
    return ArcSolution(theta, steps, dist / (2.0 * half_sin), count, ok)


def _by_longest_chord(lengths: list[float], dist: float, max_iter: int) -> ArcSolution | None:
    """``D < d_max``: major arcs, the unknown ``y = asin(d_max / 2R)`` in ``(0, pi / 2]``.

    Half the longest link's chord angle: in ``y`` the chord equation stays well conditioned up
    to ``y = pi / 2`` (that link a diameter), where ``asin(d_max x)`` in ``x = 1 / 2R`` would be
    vertical. ``None`` when no arc holds the chain (``D < D_af``).
    """
    d_max = max(lengths)
    k = lengths.index(d_max)
    others = [d / d_max for i, d in enumerate(lengths) if i != k]
    ratio = dist / d_max
    count = 0
    asin = math.asin
    two_pi = 2.0 * math.pi

    def major(y: float) -> float:
        nonlocal count
        count += 1
        sin_y = math.sin(y)
        acc = y + asin(min(1.0, ratio * sin_y))
        for r in others:
            z = r * sin_y
            acc += asin(z if z < 1.0 else 1.0)  # min(1.0, z), without the call
        return 2.0 * acc - two_pi

    g_top = major(0.5 * math.pi)
    if g_top < 0.0:
        return None
    y, _, _, ok = _brent(major, 0.0, 0.5 * math.pi, -two_pi, g_top, 1e-16, max_iter)
    if y <= 0.0:
        return ArcSolution(math.nan, [], math.nan, count, False)
    x = math.sin(y) / d_max
    steps = [2.0 * y if i == k else 2.0 * asin(min(1.0, d * x)) for i, d in enumerate(lengths)]
    return ArcSolution(two_pi - 2.0 * asin(min(1.0, dist * x)), steps, 0.5 / x, count, ok)


def arc_solution(problem: Problem, max_iter: int) -> ArcSolution | None:
    """The arc through base and target that holds the chain, or ``None`` when none does.

    Chord ``d_i`` of a circle of radius ``R`` subtends ``2 asin(d_i / 2R)``; the joints fit when
    these angles add up to the arc angle ``theta`` from base to target. When the target is at
    least as far as the longest link, the unknown is ``theta`` itself, over ``(0, 2 pi)``: minor
    arcs, the semicircle, then major arcs, one continuous family with
    ``R = D / (2 sin(theta / 2))``. Closer targets leave a gap of radii that the longest link
    cannot span; there the unknown is ``y = asin(d_max / 2R)`` on the major arcs, up to the
    longest link as a diameter (``y = pi / 2``, the target at ``D_af`` of
    :mod:`bezier_ik.bridge`).
    """
    lengths = problem.lengths_list
    dist = problem.distance
    if dist >= max(lengths):
        return _by_arc_angle(lengths, dist, problem.total, max_iter)
    return _by_longest_chord(lengths, dist, max_iter)


def arc_candidate(
    problem: Problem, side: int, max_iter: int, solution: ArcSolution | None = None
) -> Candidate:
    """Exact pose on the circular arc through base and target (a rational quadratic Bezier).

    Args:
        problem: The problem.
        side: +1 to bend left of base->target, -1 right.
        max_iter: Residual-evaluation budget.
        solution: The arc, when already solved (:func:`arc_solution`).
    """
    sol = arc_solution(problem, max_iter) if solution is None else solution
    if sol is None:
        return Candidate(None, "arc")
    if not sol.steps:
        return Candidate(None, "arc", evaluations=sol.evaluations, converged=False)
    f = frame(problem, side)
    dist, theta, radius = f.dist, sol.theta, sol.radius
    half = 0.5 * dist
    cy = -radius * math.cos(0.5 * theta)  # centre below the chord for minor arcs, above for major
    start = math.atan2(-cy, -half)
    angles = [start]
    for step in sol.steps:
        angles.append(angles[-1] - step)  # clockwise in the local frame: over the bulge
    joints = f.points((half + radius * math.cos(a), cy + radius * math.sin(a)) for a in angles)
    weight = math.cos(0.5 * theta)
    control = None
    if dist > 0.0 and abs(weight) > 1e-9:
        control = control_polygon(problem, f, half, half * math.tan(0.5 * theta))
    # World angles: the local frame is the world frame rotated by atan2(u), reflected if side < 0.
    base_angle = math.atan2(f.uy, f.ux)
    info = {
        "arc": {
            "center": np.array(f.world(half, cy)),
            "radius": radius,
            "start": base_angle + side * start,
            "sweep": side * (angles[-1] - angles[0]),
        },
        "side": side,
        "arc_angle": theta,
    }
    return Candidate(joints, "arc", control, weight, sol.evaluations, sol.converged, info)
