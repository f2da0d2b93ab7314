"""The chord walk on a symmetric rational quadratic (a conic), with an exact validity test.

In the base->target frame (base at the origin, target at ``(D, 0)``) the rational quadratic
Bezier with weights ``(1, w, 1)`` is written in homogeneous form with the numerator control
vector ``q = w * P1``::

    C(t) = N(t) / W(t),   N(t) = 2 t (1 - t) q + t^2 (D, 0),   W(t) = 1 - 2 (1 - w) t (1 - t),

regular on [0, 1] for ``w > -1`` (``W >= (1 + w) / 2 > 0`` there), and for ``w <= 1`` (every
curve used here) on the whole extended curve too (``W >= 1`` outside [0, 1]).
``w = 1`` is the paper's parabola with ``q = P1``; ``w = cos(theta / 2)`` with
``q = (D / 2) (cos(theta / 2), sin(theta / 2))`` is the circular arc of central angle
``theta``, through the semicircle (``w = 0``) into the major arcs (``w < 0``), where P1 itself
would be at infinity or below the chord: the homogeneous form has no such singularity.

**Validity, exactly.** From ``A = C(t)`` the squared distance to ``C(t + s)`` has derivative
``2 (C(t + s) - A) . C'(t + s)``. Both factors are polynomial up to positive powers of ``W``:
``C(t + s) - A = s F(s) / (W(t + s) W(t))`` with ``F`` linear and ``C' = G / W^2`` with ``G``
quadratic (the cubic terms of ``N' W - N W'`` cancel), so the distance grows exactly where the
cubic ``P(s) = F(s) . G(t + s)`` is positive, and ``P(0) = |G(t)|^2 > 0``. A crossing at
``s`` is *valid* when ``P > 0`` on ``(0, s]``: then the distance is strictly increasing up to
it, it is the first crossing, and it is transversal, so it moves smoothly with the curve
(implicit function theorem). The minimum of a cubic on an interval is at an end or at a root of
its derivative (a quadratic), so the test is closed-form. The walk's *margin* is the smallest
``P(s) / P(0)`` over all links' stretches: continuous in the curve, 1 for a straight walk and
0 when a crossing becomes tangent; on the parabola it is the paper-walk quantity
``(2 |B|^2 s^2 + 3 (v.B) s + |v|^2) / |v|^2`` of :mod:`bezier_ik.quadratic`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import NamedTuple

from .frame import EPS as _EPS

__all__ = ["Walk", "conic_point", "conic_walk", "walk_margin"]

_Gap = Callable[[float], tuple[float, float]]


class Walk(NamedTuple):
    """A chord walk along a conic.

    Attributes:
        t_tip: The tip's curve parameter (1 when it reaches the target; inf when the chain
            outruns the extended curve).
        valid: Whether every crossing is valid (see module doc).
        ts: Joint parameters, first 0.
        margin: The walk's margin (0 when invalid).
        slope: ``d t_tip`` along the family parameter given by ``dq`` (NaN without it).
        slopes: ``d t`` of every joint along it, first 0 (empty without ``dq``).
    """

    t_tip: float
    valid: bool
    ts: list[float]
    margin: float
    slope: float
    slopes: list[float]


class _Step(NamedTuple):
    """The polynomials of one step from ``C(t)``.

    ``F(s) = G(t) + e s`` (chord direction), ``G(t + s) = G(t) + h s + g2 s^2`` (tangent
    direction), ``P = F . G`` (validity cubic, coefficients ``p``).
    """

    t: float
    wt: float
    f0: tuple[float, float]
    e: tuple[float, float]
    h: tuple[float, float]
    p: tuple[float, float, float, float]


def conic_point(qx: float, qy: float, w: float, dist: float, t: float) -> tuple[float, float]:
    """Local point ``C(t)`` of the conic with numerator control ``q`` and weight ``w``."""
    b = 2.0 * t * (1.0 - t)
    den = 1.0 - (1.0 - w) * b
    return (b * qx + t * t * dist) / den, b * qy / den


def _cubic(p: tuple[float, float, float, float], x: float) -> float:
    return p[0] + x * (p[1] + x * (p[2] + x * p[3]))


def _critical(p: tuple[float, float, float, float]) -> list[float]:
    """The real roots of the cubic's derivative, ascending."""
    a, b, c = 3.0 * p[3], 2.0 * p[2], p[1]
    if a != 0.0:
        disc = b * b - 4.0 * a * c
        if disc < 0.0:
            return []
        root = math.sqrt(disc)
        x1, x2 = (-b - root) / (2.0 * a), (-b + root) / (2.0 * a)
        return [x2, x1] if x2 < x1 else [x1, x2]  # sorted()'s order, without its call
    return [-c / b] if b != 0.0 else []


def _cubic_min(p: tuple[float, float, float, float], s: float) -> float:
    """Minimum of the cubic ``p0 + p1 x + p2 x^2 + p3 x^3`` over ``[0, s]``.

    It is at an end or at a root of the derivative (a quadratic): closed form.
    """
    # min(a, b) is b only where b < a: written out (every link of every conic walk runs this).
    p0, p1, p2, p3 = p
    low = p0
    value = p0 + s * (p1 + s * (p2 + s * p3))  # _cubic(p, s), inlined
    if value < low:  # noqa: PLR1730
        low = value
    for x in _critical(p):
        if 0.0 < x < s:
            value = p0 + x * (p1 + x * (p2 + x * p3))
            if value < low:  # noqa: PLR1730
                low = value
    return low


def _turns(p: tuple[float, float, float, float]) -> list[float]:
    """Every ``x > 0`` where the cubic (``p0 > 0``) changes sign.

    Bisection on its monotone pieces (between the roots of its derivative) to the last bit.
    """
    marks = [0.0, *(x for x in _critical(p) if x > 0.0)]
    lead = p[3] if p[3] != 0.0 else p[2] if p[2] != 0.0 else p[1]
    roots = []
    for k, start in enumerate(marks):
        lo = start
        positive = _cubic(p, lo) > 0.0
        if k + 1 < len(marks):
            hi = marks[k + 1]
            if (_cubic(p, hi) > 0.0) == positive:
                continue
        else:  # the last piece runs to infinity, where the leading term decides
            if lead == 0.0 or (lead > 0.0) == positive:
                continue
            hi = max(2.0 * lo, 1.0)
            while (_cubic(p, hi) > 0.0) == positive:
                hi *= 2.0
        for _ in range(1100):
            mid = 0.5 * (lo + hi)
            if mid in (lo, hi):
                break
            if (_cubic(p, mid) > 0.0) == positive:
                lo = mid
            else:
                hi = mid
        roots.append(hi)
    return roots


def _coefficients(qx: float, qy: float, w: float, dist: float) -> tuple[float, ...]:
    """The polynomial coefficients ``(n1, n2, w2, g2)`` of the local conic.

    ``N(u) = n1 u + n2 u^2``, ``W(u) = 1 - w2 u (1 - u)`` and ``G(u) = N' W - N W' = n1 +
    2 n2 u + g2 u^2`` (its cubic terms cancel).
    """
    n2x, n2y, w2 = dist - 2.0 * qx, -2.0 * qy, 2.0 * (1.0 - w)
    return (2.0 * qx, 2.0 * qy, n2x, n2y, w2, -(n2x + 2.0 * qx) * w2, -(n2y + 2.0 * qy) * w2)


def _step(t: float, coef: tuple[float, ...]) -> _Step:
    """The step polynomials from ``C(t)`` (see :class:`_Step`)."""
    n1x, n1y, n2x, n2y, w2, g2x, g2y = coef
    wt = 1.0 - w2 * t * (1.0 - t)
    ntx, nty = t * (n1x + n2x * t), t * (n1y + n2y * t)
    ex, ey = n2x * wt - ntx * w2, n2y * wt - nty * w2
    fx, fy = n1x + t * (2.0 * n2x + g2x * t), n1y + t * (2.0 * n2y + g2y * t)
    hx, hy = 2.0 * (n2x + g2x * t), 2.0 * (n2y + g2y * t)
    p = (
        fx * fx + fy * fy,
        fx * hx + fy * hy + ex * fx + ey * fy,
        fx * g2x + fy * g2y + ex * hx + ey * hy,
        ex * g2x + ey * g2y,
    )
    return _Step(t, wt, (fx, fy), (ex, ey), (hx, hy), p)


def _gap(st: _Step, d: float, coef: tuple[float, ...]) -> _Gap:
    """``s -> (|C(t + s) - C(t)| - d, its derivative)`` for one step."""
    t, wt = st.t, st.wt
    (fx0, fy0), (ex, ey), (hx, hy) = st.f0, st.e, st.h
    w2, g2x, g2y = coef[4], coef[5], coef[6]

    def gap(s: float) -> tuple[float, float]:
        u = t + s
        wu = 1.0 - w2 * u * (1.0 - u)
        fx, fy = fx0 + ex * s, fy0 + ey * s
        fn = math.sqrt(fx * fx + fy * fy)  # the walk's chord length, as the walk computes it
        gx, gy = fx0 + s * (hx + g2x * s), fy0 + s * (hy + g2y * s)
        return s * fn / (wu * wt) - d, (fx * gx + fy * gy) / (wu * wu * fn) if fn else 0.0

    return gap


def _newton(gap: _Gap, s: float, cap: float = math.inf, floor: float = 0.0) -> float:
    """Root of ``gap`` on ``(floor, cap)`` by Newton's method kept in a bracket; -1 if none."""
    lo, hi = floor, cap
    for _ in range(100):
        g, slope = gap(s)
        if g < 0.0:
            lo = s
        elif g > 0.0:
            hi = s
        else:
            return s
        if slope > 0.0:
            step = g / slope
            if abs(step) <= 4.0 * _EPS * s:
                return s
            new = s - step
        else:
            new = -1.0
        if not lo < new < hi:
            if hi < math.inf:
                new = 0.5 * (lo + hi)
                if new in (lo, hi):
                    return s if hi < cap else -1.0
            else:
                new = 2.0 * max(s, lo)
                if new > 1e12:
                    return -1.0  # the distance stays below d along the whole extended curve
        s = new
    return -1.0


def _first_crossing(gap: _Gap, p: tuple[float, float, float, float]) -> float | None:
    """The first ``s > 0`` where the distance reaches ``d``, or ``None``.

    The distance rises from 0, and falls and rises in turn between the sign changes of the
    validity cubic ``p``: the first crossing is on the first rising piece whose end is at
    least ``d`` away (the last piece may stay short of ``d`` for ever).
    """
    lo = 0.0
    for k, hi in enumerate([*_turns(p), math.inf]):
        if k % 2 == 0:  # a rising piece
            if hi == math.inf:
                s = _newton(gap, 2.0 * lo if lo > 0.0 else 1.0, math.inf, lo)
                return s if s > 0.0 else None
            if gap(hi)[0] >= 0.0:
                s = _newton(gap, 0.5 * (lo + hi), hi, lo)
                return s if s > 0.0 else hi
        lo = hi
    return None


def conic_walk(
    qx: float,
    qy: float,
    w: float,
    dist: float,
    lengths: Sequence[float],
    guesses: list[float] | None = None,
    dq: tuple[float, float, float] | None = None,
) -> Walk:
    """Walk the chain along the local conic from the base, each joint at the first crossing.

    Each step solves ``|C(t + s) - C(t)| = d`` by Newton's method on the distance, kept in a
    bracket. A step that the validity cubic does not certify (no crossing found, or one past
    a turn of the distance) is redone exactly: the first crossing on the distance's monotone
    pieces. An invalid walk goes on from first crossings, so that its tip still tells on which
    side of the target it ends; when the extended curve stays closer than a link (the chain
    outruns the curve) the walk stops there with ``t_tip`` inf.

    Args:
        qx: Numerator control ``q = w * P1``, local x [link units].
        qy: Its local y [link units].
        w: Weight of P1 (> -1).
        dist: Base-target distance ``D`` [link units].
        lengths: Link lengths [link units].
        guesses: Optional previous steps (warm start), updated in place.
        dq: Optional derivatives ``(dq_x, dq_y, dw)`` of the curve along a family parameter:
            the walk then also returns ``d t_tip`` along it (implicit differentiation of each
            crossing; meaningful on valid walks).
    """
    coef = _coefficients(qx, qy, w, dist)
    n1x, n1y, n2x, n2y, w2, g2x, g2y = coef
    t, ts, valid, margin = 0.0, [0.0], True, 1.0
    slope_t = 0.0  # d t_i along the family
    slopes = [slope_t] if dq is not None else []
    point = (0.0, 0.0, n1x, n1y, 0.0, 0.0)  # C, C' and dC along the family, at t_i
    sqrt = math.sqrt
    for i, d in enumerate(lengths):
        # The step polynomials (see _Step), inlined: this is the hot loop.
        wt = 1.0 - w2 * t * (1.0 - t)
        ntx, nty = t * (n1x + n2x * t), t * (n1y + n2y * t)
        ex, ey = n2x * wt - ntx * w2, n2y * wt - nty * w2
        fx0, fy0 = n1x + t * (2.0 * n2x + g2x * t), n1y + t * (2.0 * n2y + g2y * t)
        hx, hy = 2.0 * (n2x + g2x * t), 2.0 * (n2y + g2y * t)
        p = (
            fx0 * fx0 + fy0 * fy0,
            fx0 * hx + fy0 * hy + ex * fx0 + ey * fy0,
            fx0 * g2x + fy0 * g2y + ex * hx + ey * hy,
            ex * g2x + ey * g2y,
        )
        s = guesses[i] if guesses is not None and guesses[i] > 0.0 else 0.0
        s = s or d * wt * wt / math.sqrt(p[0])
        lo, hi = 0.0, math.inf
        for _ in range(60):  # Newton on the distance, in a bracket
            u = t + s
            wu = 1.0 - w2 * u * (1.0 - u)
            fx, fy = fx0 + ex * s, fy0 + ey * s
            fn = sqrt(fx * fx + fy * fy)  # not hypot: no overflow here, and half the cost in numpy
            g = s * fn / (wu * wt) - d
            if g < 0.0:
                lo = s
            elif g > 0.0:
                hi = s
            else:
                break
            gx, gy = fx0 + s * (hx + g2x * s), fy0 + s * (hy + g2y * s)
            slope = (fx * gx + fy * gy) / (wu * wu * fn) if fn > 0.0 else 0.0
            new = s - g / slope if slope > 0.0 else -1.0
            if slope > 0.0 and abs(new - s) <= 4.0 * _EPS * s:
                break
            if not lo < new < hi:
                new = 0.5 * (lo + hi) if hi < math.inf else 2.0 * max(s, lo)
                if new > 1e12 or new in (lo, hi):
                    s = -1.0
                    break
            s = new
        else:
            s = -1.0
        low = _cubic_min(p, s) / p[0] if s > 0.0 else -1.0
        if low <= 0.0:
            # No crossing found, or one past a turn of the distance: the exact first crossing.
            st = _Step(t, wt, (fx0, fy0), (ex, ey), (hx, hy), p)
            s = _first_crossing(_gap(st, d, coef), p)
            if s is None:
                return Walk(math.inf, valid, ts, margin, math.nan, [])  # d is never reached
            low = _cubic_min(p, s) / p[0]
            if low <= 0.0:
                valid, low = False, 0.0
        if guesses is not None:
            guesses[i] = s
        margin = min(margin, low)
        if dq is not None:
            slope_t, point = _step_derivative(t + s, slope_t, point, coef, dq)
            slopes.append(slope_t)
        t += s
        ts.append(t)
    return Walk(t, valid, ts, margin, slope_t if dq is not None else math.nan, slopes)


def _step_derivative(
    u: float,
    slope_t: float,
    point: tuple[float, ...],
    coef: tuple[float, ...],
    dq: tuple[float, float, float],
) -> tuple[float, tuple[float, ...]]:
    """``d u`` along the family for the crossing at ``u`` from the previous joint ``point``.

    Differentiating ``|C(u) - C(t)|^2 = d^2``: ``c . (C'(u) du + C_p(u) - C'(t) dt - C_p(t))
    = 0`` with the chord ``c`` and ``C_p = 2 t (1 - t) (dq - C dw) / W``.
    """
    n1x, n1y, n2x, n2y, w2, g2x, g2y = coef
    ctx, cty, vtx, vty, mtx, mty = point
    wu = 1.0 - w2 * u * (1.0 - u)
    cux, cuy = u * (n1x + n2x * u) / wu, u * (n1y + n2y * u) / wu
    wu2 = wu * wu
    vux, vuy = (n1x + u * (2.0 * n2x + g2x * u)) / wu2, (n1y + u * (2.0 * n2y + g2y * u)) / wu2
    b = 2.0 * u * (1.0 - u) / wu
    mux, muy = b * (dq[0] - cux * dq[2]), b * (dq[1] - cuy * dq[2])
    chx, chy = cux - ctx, cuy - cty
    den = chx * vux + chy * vuy
    if not den > 0.0:
        return math.nan, (cux, cuy, vux, vuy, mux, muy)
    num = (chx * vtx + chy * vty) * slope_t + chx * (mtx - mux) + chy * (mty - muy)
    return num / den, (cux, cuy, vux, vuy, mux, muy)


def walk_margin(qx: float, qy: float, w: float, dist: float, ts: Sequence[float]) -> float:
    """The margin (see module doc) of an already placed walk with joint parameters ``ts``."""
    coef = _coefficients(qx, qy, w, dist)
    margin = 1.0
    for t, t_next in zip(ts[:-1], ts[1:], strict=True):
        st = _step(t, coef)
        margin = min(margin, _cubic_min(st.p, t_next - t) / st.p[0])
    return margin
