"""The blend between the paper's parabola and the circular arc: one conic family, one weight.

Every curve here is a symmetric rational quadratic through base and target (see
:mod:`bezier_ik.conic`), parametrised by its mid-height ``m = C(1/2)_y``. The parabola of
mid-height ``m`` has ``w = 1, q = (D/2, 2m)`` (P1 at height ``h = 2m``); the circle through
base and target with mid-height ``m`` has ``w_c(m) = (1 - tau^2) / (1 + tau^2)``,
``tau = 2m / D``, and ``q_y = m (1 + w_c)`` (arc angle ``4 atan(tau)``: ``m = D/2`` is the
semicircle, larger ``m`` the major arcs). The blend of strength ``lam`` in [0, 1] is the conic

    w = (1 - lam) + lam * w_c(m),   q = (w D / 2, m (1 + w)),

so ``lam = 0`` is the parabola and ``lam = 1`` the circle, and ``w > -1`` for every ``m``.

The strength is a function of how close the paper's own pose is to losing its valid walk: the
margin ``nu`` of the parabola's walk at its solution (:func:`bezier_ik.conic.walk_margin`;
0 when a joint's crossing turns tangent, where the paper's curve stops holding the chain).
``lam = 0`` for ``nu >= BLEND_START``: the paper's pose, unchanged. ``lam = 1`` for
``nu <= BLEND_FULL``: the arc. In between ``lam`` rises smoothly (a cubic smoothstep), and the
mid-height ``m`` is solved for the tip fit between the parabola's and the circle's solutions.
"""

from __future__ import annotations

import math

from .carry import carried, last_step
from .conic import conic_point, conic_walk
from .frame import EPS as _EPS
from .frame import Candidate, frame
from .problem import Problem

__all__ = [
    "BLEND_FULL",
    "BLEND_START",
    "TALL_FULL",
    "TALL_START",
    "blend_candidate",
    "blend_conic",
    "blend_conic_slope",
    "blend_strength",
    "circle_weight",
]

BLEND_START = 0.35
"""Parabola walk margin below which the pose starts to blend toward the arc."""

BLEND_FULL = 0.1
"""Parabola walk margin at or below which the pose is the arc."""

TALL_START = 1.0
"""Parabola mid-height over distance (``h / 2D``) above which the pose blends toward the arc."""

TALL_FULL = 1.5
"""Parabola mid-height over distance at or above which the pose is the arc (hairpins)."""


def circle_weight(m: float, dist: float) -> float:
    """Weight of the circular arc through base and target with mid-height ``m`` [link units]."""
    tau = 2.0 * m / dist
    tau2 = tau * tau
    return (1.0 - tau2) / (1.0 + tau2)


def _smoothstep(x: float) -> float:
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    return x * x * (3.0 - 2.0 * x)


def blend_strength(margin: float, aspect: float) -> float:
    """Blend strength ``lam`` in [0, 1] of a parabola solution (smoothsteps).

    Args:
        margin: Its walk's margin.
        aspect: Its mid-height over the base-target distance, ``h / 2D``.
    """
    by_margin = _smoothstep((BLEND_START - margin) / (BLEND_START - BLEND_FULL))
    by_aspect = _smoothstep((aspect - TALL_START) / (TALL_FULL - TALL_START))
    return max(by_margin, by_aspect)


def blend_conic(m: float, dist: float, lam: float) -> tuple[float, float, float]:
    """Numerator control ``(q_x, q_y)`` and weight ``w`` of the blend at mid-height ``m``."""
    w = (1.0 - lam) + lam * circle_weight(m, dist)
    return 0.5 * w * dist, m * (1.0 + w), w


def blend_conic_slope(m: float, dist: float, lam: float) -> tuple[float, float, float]:
    """Derivatives ``(dq_x, dq_y, dw)`` of :func:`blend_conic` with respect to ``m``."""
    tau = 2.0 * m / dist
    dw = lam * -8.0 * tau / (dist * (1.0 + tau * tau) ** 2)
    w = (1.0 - lam) + lam * circle_weight(m, dist)
    return 0.5 * dist * dw, (1.0 + w) + m * dw, dw


def blend_candidate(
    problem: Problem,
    side: int,
    lam: float,
    bracket: tuple[float, float],
    max_iter: int,
) -> Candidate:
    """Exact pose on the blend of strength ``lam``; the mid-height is found by Newton's method.

    The residual is ``t_tip - 1`` of the walk with every joint at its first crossing, and its
    derivative comes out of the same walk. The root moves from the parabola's solution
    (``lam = 0``) to the circle's (``lam = 1``): Newton starts in between, at the fraction
    ``lam^1.5`` of the way, and is kept inside the two (bisection when a step leaves them or a
    walk is invalid). A sign change at an invalid walk is a jump of the first crossings, not a
    root: the candidate is then not converged. Where Newton's last step lands within rounding
    (:func:`bezier_ik.carry.last_step`), the last walk's joints are carried to it instead of
    walked again (``info["margin"]`` is that walk's).

    Args:
        problem: The problem.
        side: +1 to bend left of base->target, -1 right.
        lam: Blend strength in (0, 1).
        bracket: Mid-heights ``(m_circle, m_parabola)`` [link units]: the circle's and the
            parabola's solutions, around the blend's.
        max_iter: Residual-evaluation budget.
    """
    fr = frame(problem, side)
    dist = fr.dist
    lengths = problem.lengths.tolist()
    guesses = [0.0] * len(lengths)
    m_circle, m_parabola = bracket
    lo, hi = min(bracket), max(bracket)  # f > 0 below the root (the curve too short), < 0 above
    m = m_parabola - lam**1.5 * (m_parabola - m_circle)
    walk = None
    count = 0
    last = None  # the last walk's mid-height and slopes, where it was valid
    while count < max_iter:
        count += 1
        qx, qy, w = blend_conic(m, dist, lam)
        walk = conic_walk(qx, qy, w, dist, lengths, guesses, blend_conic_slope(m, dist, lam))
        f = 1.0 if walk.t_tip == math.inf else walk.t_tip - 1.0
        measured = walk.valid and walk.t_tip != math.inf  # (a walk cut short has no slopes)
        gap, before = (abs(m - last[0]), last[1]) if last and measured else (0.0, [])
        last = (m, walk.slopes) if measured else None
        if f == 0.0 and walk.valid:
            break
        if f > 0.0:
            lo = m
        else:
            hi = m
        new = m - f / walk.slope if walk.valid and walk.slope < 0.0 else math.nan
        newton = lo < new < hi
        if not newton:
            new = 0.5 * (lo + hi)
        step = abs(new - m)
        if step <= 4.0 * _EPS * m or hi - lo <= 4.0 * _EPS * hi:
            break
        if newton and last_step(step, new, gap, walk.slopes, before):
            ts = carried(walk.ts, walk.slopes, new - m)  # the walk at ``new``, within rounding
            walk, m = walk._replace(t_tip=ts[-1], ts=ts), new
            break
        m = new
    if walk is None or not (walk.valid and abs(walk.t_tip - 1.0) <= 1e-12):
        return Candidate(None, "blend", evaluations=count, converged=False)
    qx, qy, w = blend_conic(m, dist, lam)
    joints = fr.points(conic_point(qx, qy, w, dist, t) for t in walk.ts)
    control = None
    if abs(w) > 1e-9:
        control = fr.points([(0.0, 0.0), (qx / w, qy / w), (dist, 0.0)])
    info = {
        "side": side,
        "blend": lam,
        "mid_height": m,
        "conic": {"q": fr.homogeneous(qx, qy, w), "weight": w},
        "margin": walk.margin,
    }
    return Candidate(joints, "blend", control, w, count, True, info)
