"""The paper's parabola in the base->target frame: its chord walk, its length, its valid heights.

The local parabola runs from P0 = (0, 0) through P1 = (px, py) to P2 = (D, 0). Each joint goes
to the crossing of the curve with the circle of link-length radius around the previous joint,
found by safeguarded Newton on the distance; the walk also differentiates the tip's curve
parameter with respect to P1's height (implicit differentiation along the walk) and says
whether every crossing was the first one on a strictly increasing stretch of distance (see
:mod:`bezier_ik.bezier`). The solve of P1's height is in :mod:`bezier_ik.quadratic`.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence

from .frame import EPS as _EPS

__all__ = [
    "chord_newton",
    "chord_walk",
    "finish_steps",
    "first_crossing_before",
    "first_crossing_walk",
    "height_for_length",
    "parabola_length",
    "parabola_margin",
    "valid_height_interval",
]


@functools.lru_cache(maxsize=256)
def valid_height_interval(a: float) -> tuple[float, float] | None:
    """Heights ``h / D`` for which every chord crossing on the parabola is unique.

    Cached: it depends on ``a`` alone, and every solve asks for ``a = 0.5``.

    With ``x = (h / D)^2`` the condition at ``t = 0`` reads
    ``4 x^2 - (8 + 4a - 8a^2) x + a^2 (1 - 2a)^2 < 0`` (or ``v.B >= 0``).
    """
    b = 8.0 + 4.0 * a - 8.0 * a * a
    c = a * a * (1.0 - 2.0 * a) ** 2
    disc = b * b - 16.0 * c
    if disc <= 0:
        return None
    root = math.sqrt(disc)
    x_hi = (b + root) / 8.0
    x_lo = max(0.0, (b - root) / 8.0)
    if 0.0 <= a <= 0.5:
        x_lo = 0.0  # there v.B >= 0 for small h as well: the whole [0, x_hi) is safe
    margin = 1e-9
    return math.sqrt(x_lo) * (1.0 + margin), math.sqrt(x_hi) * (1.0 - margin)


_TOL = 4.0 * _EPS
"""A Newton correction below ``_TOL * s`` is rounding: the step has converged."""


def chord_newton(
    s: float, vv: float, vb: float, bb: float, d: float, lo: float, hi: float, steps: int
) -> float:
    """The step ``s`` with ``|s v + s^2 B| = d``: bracketed Newton on the distance.

    ``vv = v.v``, ``vb = v.B``, ``bb = B.B`` (``v`` the tangent at the walk's joint), from
    ``s`` inside ``(lo, hi)``, at most ``steps`` steps. One link of :func:`chord_walk`, and the
    last rows of the vectorised walk (:mod:`bezier_ik.batch_parabola`), which must end on the
    same bits: a negative squared distance (rounding) gives NaN, as numpy's square root does.
    """
    sqrt, inf = math.sqrt, math.inf
    for _ in range(steps):
        # w = s v + s^2 B; |w|^2 = s^2 vv + 2 s^3 vb + s^4 bb
        s2 = s * s
        q = s2 * (vv + 2.0 * s * vb + s2 * bb)
        dist = sqrt(q) if q >= 0.0 else math.nan
        g = dist - d
        if g < 0.0:
            lo = s
        elif g > 0.0:
            hi = s
        else:
            break
        slope = s * (vv + 3.0 * s * vb + 2.0 * s2 * bb) / dist if dist > 0.0 else 0.0
        if slope > 0.0:
            step = g / slope
            if abs(step) <= _TOL * s:
                break  # converged: the correction is below rounding
            new = s - step
        else:
            new = -1.0
        if not (lo < new < hi):
            new = 0.5 * (lo + hi) if hi < inf else 2.0 * max(s, lo)
        s = new
    return s


def chord_walk(
    px: float,
    py: float,
    tx: float,
    lengths: Sequence[float],
    guesses: list[float],
    *,
    stop_invalid: bool = False,
    first: int = 0,
    start: float = 0.0,
    taus: list[float] | None = None,
) -> tuple[float, float, bool, list[float]]:
    """Walk the chain along the local-frame parabola P0=(0,0), P1=(px,py), P2=(tx,0).

    Each step solves ``|C(t + s) - C(t)| = d`` for ``s > 0`` by Newton on the distance, kept
    inside a bracket; ``guesses`` holds the previous call's steps (warm start) and is updated.
    A step that lands past a turn of the distance is redone before it where the distance
    reaches ``d`` there (:func:`first_crossing_before`): from any guesses Newton converges
    from, whether the walk is valid does not depend on them.

    Args:
        px: P1's local x [link units].
        py: P1's height [link units].
        tx: The target's local x, the distance ``D`` [link units].
        lengths: Link lengths [link units].
        guesses: Each link's step of the previous walk (0 for none), updated in place.
        stop_invalid: Return at the first crossing that is not valid (``valid`` False, ``ts``
            up to that joint): a caller that drops invalid walks need not place the rest.
            :func:`finish_steps` places them later, with the same bits, if it needs their
            steps as the next walk's guesses.
        first: The link to start from (with ``start``: the rest of an earlier walk).
        start: The curve parameter of joint ``first``.
        taus: If given, each placed joint's ``d t / d py`` is appended to it (``start``'s, 0,
            first), the derivatives that carry the joints to a nearby height.

    Returns:
        ``(t_tip, dt_tip/dpy, valid, ts)``: the tip's curve parameter, its derivative with
        respect to P1's height (implicit differentiation along the walk), whether every
        crossing was the first one on a strictly increasing stretch of distance (so that the
        walk is continuous in ``py``), and the joint parameters (m values, first 0).
    """
    bx, by = tx - 2.0 * px, -2.0 * py  # B = P0 - 2 P1 + P2 (P0 at the origin)
    bb = bx * bx + by * by
    sqrt, inf = math.sqrt, math.inf  # locals: this loop is the hot path
    t = start
    tau = 0.0  # dt/dpy
    valid = True
    ts = [start]
    if taus is not None:
        taus.append(tau)
    for i in range(first, len(lengths)):
        d = lengths[i]
        # Tangent C'(t) = 2 P1 + 2 t B.
        vx, vy = 2.0 * (px + t * bx), 2.0 * (py + t * by)
        vv = vx * vx + vy * vy
        vb = vx * bx + vy * by
        s = guesses[i]
        if s <= 0.0:
            if vv > 0.0:
                s = d / sqrt(vv)
                s *= max(0.5, 1.0 - s * vb / vv)  # second order: |s v + s^2 B| ~ d
            else:
                s = sqrt(d / sqrt(bb))
        s = chord_newton(s, vv, vb, bb, d, 0.0, inf, 60)
        # Distance from C(t) grows along the curve while 2 bb s^2 + 3 vb s + vv > 0.
        if vb < 0.0 and bb > 0.0:
            disc = 9.0 * vb * vb - 8.0 * bb * vv
            if disc >= 0.0:
                turn = (-3.0 * vb - math.sqrt(disc)) / (4.0 * bb)
                if s >= turn:
                    s = first_crossing_before(s, turn, vv, vb, bb, d)
                    if s >= turn:
                        valid = False
        guesses[i] = s
        # Implicit derivative of the crossing with respect to py (F = |w|^2 - d^2 = 0).
        t2 = t + s
        s2, s_twice = s * s, 2.0 * s
        wx, wy = s * vx + s2 * bx, s * vy + s2 * by
        v2x, v2y = vx + s_twice * bx, vy + s_twice * by  # C'(t + s)
        f_s = wx * v2x + wy * v2y
        f_t = wx * (v2x - vx) + wy * (v2y - vy)
        f_h = wy * (2.0 * t2 * (1.0 - t2) - 2.0 * t * (1.0 - t))
        if f_s <= 0.0:
            valid = False
            f_s = max(f_s, 1e-300)
        tau += -(f_t * tau + f_h) / f_s
        t = t2
        ts.append(t)
        if taus is not None:
            taus.append(tau)
        if stop_invalid and not valid:
            break
    return t, tau, valid, ts


def first_crossing_before(
    s: float, turn: float, vv: float, vb: float, bb: float, d: float
) -> float:
    """The crossing before the distance's turn, where Newton's ``s`` landed past it.

    The distance rises strictly on ``(0, turn)``: if it reaches ``d`` there, that crossing is
    the first one, and Newton (from a warm start: the last walk's step) went past it; it is
    found by the same Newton bracketed in ``(0, turn)`` from the middle. Where ``d`` is the
    distance at the turn to the last bit, that may return ``turn`` itself (still invalid). If
    the distance does not reach ``d`` before the turn, the first crossing is past it and ``s``
    is returned: the walk is invalid there whatever Newton started from.
    """
    if turn > 0.0 and turn * turn * (vv + turn * (2.0 * vb + turn * bb)) >= d * d:
        return chord_newton(0.5 * turn, vv, vb, bb, d, 0.0, turn, 60)
    return s


def finish_steps(
    px: float, py: float, tx: float, lengths: Sequence[float], guesses: list[float], ts: list[float]
) -> None:
    """Place the links a :func:`chord_walk` with ``stop_invalid`` left, updating ``guesses``.

    ``ts`` is that walk's joint parameters; afterwards ``guesses`` holds every step the whole
    walk would have left there (the same code from the same joint: the same bits).
    """
    first = len(ts) - 1
    if first < len(lengths):
        chord_walk(px, py, tx, lengths, guesses, first=first, start=ts[-1])


def parabola_length(px: float, py: float, tx: float) -> float:
    """Closed-form arc length of the local-frame parabola P0=(0,0), P1=(px,py), P2=(tx,0)."""
    ax, ay = px, py  # A = P1 - P0
    bx, by = tx - 2.0 * px, -2.0 * py  # B = P0 - 2 P1 + P2
    b2 = bx * bx + by * by
    a2 = ax * ax + ay * ay
    if b2 <= 1e-300:
        return 2.0 * math.sqrt(a2)
    ab = ax * bx + ay * by
    m = max(0.0, a2 / b2 - (ab / b2) ** 2)
    u0 = ab / b2
    # 2 * integral of sqrt(w^2 + m) dw from w = u0 to 1 + u0, with asinh in place of
    # log(w + root): stable for negative w and equal up to a constant that cancels in the
    # difference (the primitive written out at both ends: every solve evaluates it).
    w1 = 1.0 + u0
    if m <= 0.0:
        return math.sqrt(b2) * (w1 * abs(w1) - u0 * abs(u0))
    sqrt, asinh, root_m = math.sqrt, math.asinh, math.sqrt(m)
    upper = w1 * sqrt(w1 * w1 + m) + m * asinh(w1 / root_m)
    lower = u0 * sqrt(u0 * u0 + m) + m * asinh(u0 / root_m)
    return sqrt(b2) * (upper - lower)


def height_for_length(px: float, tx: float, length: float, cap: float) -> tuple[float, bool]:
    """P1 height at which the parabola's arc length is about ``length`` (a starting guess).

    The two-chord polyline P0 -> C(1/2) -> P2 is shorter than the arc, so the height at which
    it has the wanted length (a point on an ellipse with foci P0 and P2, in closed form) is an
    upper bound; a few regula falsi steps on the closed-form arc length refine it to 1e-3.

    Returns:
        ``(h, short)``: the height, and whether it is ``cap`` because even there the arc is no
        longer than ``length`` (the arc length grows with the height, ``|C'(t)|`` does with
        ``|py|``: then it is no longer at any height from 0 to ``cap``).
    """
    cx = 0.5 * px + 0.25 * tx  # C(1/2) = P1 / 2 + P2 / 4 along the line
    half_minor = math.sqrt(max(0.0, 0.25 * (length * length - tx * tx)))
    r = (cx - 0.5 * tx) / (0.5 * length)
    hi = min(cap, 2.0 * half_minor * math.sqrt(max(0.0, 1.0 - r * r)))
    f_hi = parabola_length(px, hi, tx) - length
    if f_hi <= 0.0:
        return hi, hi == cap
    lo, f_lo = 0.0, parabola_length(px, 0.0, tx) - length
    if f_lo >= 0.0:
        return 0.0, False
    side = 0
    h = hi
    for _ in range(40):
        h = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        f = parabola_length(px, h, tx) - length
        if abs(f) <= 1e-3 * length:  # a starting guess: Newton does the rest
            break
        if f > 0.0:
            hi, f_hi = h, f
            if side == 1:
                f_lo *= 0.5
            side = 1
        else:
            lo, f_lo = h, f
            if side == -1:
                f_hi *= 0.5
            side = -1
    return h, False


def parabola_margin(px: float, py: float, tx: float, ts: Sequence[float]) -> float:
    """The walk margin (:func:`bezier_ik.conic.walk_margin`) of a parabola walk, in closed form.

    On the parabola the validity cubic is the quadratic ``g(s) = |v|^2 + 3 (v.B) s + 2 |B|^2
    s^2`` of :func:`chord_walk`; the margin is the least ``g / |v|^2`` over every link's stretch.
    """
    bx, by = tx - 2.0 * px, -2.0 * py
    bb = bx * bx + by * by
    margin = 1.0
    # min(a, b) is b only where b < a: written out, without a builtin call per link.
    for t, t_next in zip(ts[:-1], ts[1:], strict=True):
        vx, vy = 2.0 * (px + t * bx), 2.0 * (py + t * by)
        vv, vb, s = vx * vx + vy * vy, vx * bx + vy * by, t_next - t
        low = 1.0
        value = 1.0 + s * (3.0 * vb + 2.0 * bb * s) / vv
        if value < low:  # noqa: PLR1730
            low = value
        vertex = -0.75 * vb / bb if bb > 0.0 else -1.0
        if 0.0 < vertex < s:
            value = 1.0 + vertex * (3.0 * vb + 2.0 * bb * vertex) / vv
            if value < low:  # noqa: PLR1730
                low = value
        if low < margin:  # noqa: PLR1730
            margin = low
    return margin


def first_crossing_walk(
    px: float, py: float, tx: float, lengths: Sequence[float], stop_past: float = math.inf
) -> float:
    """The tip's curve parameter when every joint is at the *first* crossing, valid or not.

    The distance from ``C(t)`` along the parabola rises to a local maximum at the first root
    ``s1`` of ``g`` (if any), falls to a minimum at ``s2``, then rises for ever: the first
    crossing is in ``(0, s1]`` if the maximum reaches ``d``, else the one beyond ``s2``:
    bracketed Newton on that rising piece.

    The parameter only grows along the walk: once it exceeds ``stop_past`` the walk returns
    it (a caller that wants to know on which side of ``stop_past`` the tip ends is answered).
    """
    bx, by = tx - 2.0 * px, -2.0 * py
    bb = bx * bx + by * by
    t = 0.0
    for d in lengths:
        vx, vy = 2.0 * (px + t * bx), 2.0 * (py + t * by)
        vv, vb = vx * vx + vy * vy, vx * bx + vy * by
        d2 = d * d
        lo, hi = 0.0, math.inf
        disc = 9.0 * vb * vb - 8.0 * bb * vv
        if vb < 0.0 and disc > 0.0:
            s1 = (-3.0 * vb - math.sqrt(disc)) / (4.0 * bb)
            if s1 * s1 * (vv + s1 * (2.0 * vb + s1 * bb)) >= d2:
                hi = s1
            else:
                lo = (-3.0 * vb + math.sqrt(disc)) / (4.0 * bb)
        s = 0.5 * (lo + hi) if hi < math.inf else lo + (d / math.sqrt(vv) if vv > 0.0 else 1.0)
        t += first_crossing_newton(s, lo, hi, vv, vb, bb, d2, FIRST_CROSSING_STEPS)
        if t > stop_past:
            break
    return t


FIRST_CROSSING_STEPS = 200
"""Newton steps :func:`first_crossing_walk` allows each joint."""


def first_crossing_newton(
    s: float, lo: float, hi: float, vv: float, vb: float, bb: float, d2: float, steps: int
) -> float:
    """The step of :func:`first_crossing_walk`'s bracketed Newton from ``s`` in ``(lo, hi)``.

    At most ``steps`` steps; the batch backend hands its last few rows over here mid-way
    (:mod:`bezier_ik.batch_parabola`), with the steps they have left.
    """
    for _ in range(steps):
        # |C(t + s) - C(t)|^2 - d^2 and its derivative, rising on (lo, hi)
        f = s * s * (vv + s * (2.0 * vb + s * bb)) - d2
        if f < 0.0:
            lo = s
        elif f > 0.0:
            hi = s
        else:
            break
        slope = 2.0 * s * (vv + s * (3.0 * vb + 2.0 * s * bb))
        new = s - f / slope if slope > 0.0 else -1.0
        if not lo < new < hi:
            new = 0.5 * (lo + hi) if hi < math.inf else 2.0 * max(s, lo, 1e-300)
        if abs(new - s) <= 4.0 * _EPS * s:
            return new
        s = new
    return s
