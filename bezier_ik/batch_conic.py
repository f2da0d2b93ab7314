"""The chord walk on symmetric conics over many rows: :func:`bezier_ik.conic.conic_walk` in numpy.

Every per-row number of the scalar walk (the step polynomials, Newton on the distance in a
bracket, the closed-form validity cubic, the walk's margin and the implicit derivative along
the blend's family) is an array over the rows here, computed with the same operations in the
same order, so each row's walk is the scalar walk's bit for bit.

One branch is not vectorised: a step whose Newton finds no crossing, or one past a turn of the
distance, is redone in the scalar walk by an exact search over the distance's monotone pieces.
Such rows are reported (``odd``) and left to the caller (the backend hands them to
``solve``); their other results are meaningless.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, NamedTuple

import numpy as np

from .batch_rows import Working, choose, py_max, py_min
from .conic import conic_walk as scalar_conic_walk
from .frame import EPS

__all__ = ["WALK_TAIL", "ConicWalk", "conic_walk"]

WALK_TAIL = 48
"""Rows up to which a walk is the scalar walk row by row: a vectorised walk costs ~1 ms of
numpy calls whatever its size, a scalar one ~10-20 us a row."""

_TOL = 4.0 * EPS


class ConicWalk(NamedTuple):
    """A chord walk along each row's conic (arrays (k,)).

    Attributes:
        t_tip: The tip's curve parameter.
        valid: Whether every crossing is valid.
        ts: Joint parameters, one array per joint.
        margin: The walk's margin.
        slope: ``d t_tip`` along the family parameter.
        odd: Rows whose walk needs the scalar walk's exact first-crossing search.
        slopes: ``d t`` of every joint along the family, one array per joint.
    """

    t_tip: np.ndarray
    valid: np.ndarray
    ts: list[np.ndarray]
    margin: np.ndarray
    slope: np.ndarray
    odd: np.ndarray
    slopes: list[np.ndarray]


def _coefficients(qx, qy, w, dist) -> tuple[np.ndarray, ...]:
    """:func:`bezier_ik.conic._coefficients` over rows."""
    n2x, n2y, w2 = dist - 2.0 * qx, -2.0 * qy, 2.0 * (1.0 - w)
    return (2.0 * qx, 2.0 * qy, n2x, n2y, w2, -(n2x + 2.0 * qx) * w2, -(n2y + 2.0 * qy) * w2)


def _cubic(p: tuple[np.ndarray, ...], x: np.ndarray) -> np.ndarray:
    return p[0] + x * (p[1] + x * (p[2] + x * p[3]))


def _cubic_min(p: tuple[np.ndarray, ...], s: np.ndarray) -> np.ndarray:
    """:func:`bezier_ik.conic._cubic_min` over rows (the critical points in closed form)."""
    low = py_min(p[0], _cubic(p, s))
    a, b, c = 3.0 * p[3], 2.0 * p[2], p[1]
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = b * b - 4.0 * a * c
        root = np.sqrt(disc)
        roots = ((-b - root) / (2.0 * a), (-b + root) / (2.0 * a))
        linear = -c / b
    quadratic = (a != 0.0) & ~(disc < 0.0)
    line = (a == 0.0) & (b != 0.0)
    # sorted() puts the smaller root first; min() does not care about the order of equal values.
    first, second = py_min(roots[0], roots[1]), py_max(roots[0], roots[1])
    for x, has in ((first, quadratic), (second, quadratic), (linear, line)):
        inside = has & (0.0 < x) & (x < s)
        if inside.any():
            low = np.where(inside, py_min(low, _cubic(p, x)), low)
    return low


def _newton(s, t, wt, fx0, fy0, ex, ey, hx, hy, w2, g2x, g2y, d) -> np.ndarray:
    """The crossing step of each row by the walk's bracketed Newton (60 steps); -1 if none.

    Rows that stop keep their step (frozen) and ride along until fewer than half the working
    set is live, then the set is compacted; the bracket moves by bitwise selects on the
    residual's sign (a zero or NaN residual stops its row, so its bracket is not read again).
    The arithmetic is in place, in the scalar order, into buffers made once (views of their
    first rows after a compaction); the rare cases (a zero or NaN norm, a slope that is not
    positive, a zero or NaN residual, a step outside the bracket) are found by one reduction
    each and handled only where they occur.
    """
    k = len(s)
    out = np.empty(k)
    w = Working(np.arange(k), s=s.copy(), t=t, wt=wt, fx0=fx0, fy0=fy0, ex=ex, ey=ey,
                hx=hx, hy=hy, w2=w2, g2x=g2x, g2y=g2y, d=d, lo=np.zeros(k),
                hi=np.full(k, np.inf), going=np.ones(k, dtype=bool))  # fmt: skip
    floats = np.empty((8, k))
    lane = np.empty(k, dtype=np.int64)
    flags = np.empty((5, k), dtype=bool)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for _ in range(60):
            v = w.values
            s, lo, hi, going = v["s"], v["lo"], v["hi"], v["going"]
            n = len(s)
            u, wu, fx, fy, g, gx, gy, tmp = (row[:n] for row in floats)
            sign = lane[:n]
            rising, small, inside, below, stop = (row[:n] for row in flags)
            np.add(v["t"], s, out=u)
            np.multiply(v["w2"], u, out=wu)  # wu = 1 - w2 u (1 - u)
            np.subtract(1.0, u, out=u)
            wu *= u
            np.subtract(1.0, wu, out=wu)
            np.multiply(v["ex"], s, out=fx)
            fx += v["fx0"]
            np.multiply(v["ey"], s, out=fy)
            fy += v["fy0"]
            np.multiply(fx, fx, out=g)  # fn = sqrt(fx fx + fy fy), as the scalar walk
            np.multiply(fy, fy, out=tmp)
            g += tmp
            fn = np.sqrt(g)
            np.multiply(s, fn, out=g)  # g = s fn / (wu wt) - d
            np.multiply(wu, v["wt"], out=tmp)
            g /= tmp
            g -= v["d"]
            np.right_shift(g.view(np.int64), 63, out=sign)  # -1 where g < 0: lo = s there
            choose(sign, s, lo)
            np.negative(g, out=tmp)
            np.right_shift(tmp.view(np.int64), 63, out=sign)  # where g > 0: hi = s
            choose(sign, s, hi)
            np.multiply(v["g2x"], s, out=gx)  # gx = fx0 + s (hx + g2x s)
            gx += v["hx"]
            gx *= s
            gx += v["fx0"]
            np.multiply(v["g2y"], s, out=gy)
            gy += v["hy"]
            gy *= s
            gy += v["fy0"]
            gx *= fx  # slope = (fx gx + fy gy) / (wu wu fn)
            gy *= fy
            slope = gx
            slope += gy
            np.multiply(wu, wu, out=tmp)
            tmp *= fn
            slope /= tmp
            if not fn.min() > 0.0:  # a zero (or NaN) norm: no slope there
                slope[~(fn > 0.0)] = 0.0
            np.greater(slope, 0.0, out=rising)
            new = np.divide(g, slope, out=fn)
            np.subtract(s, new, out=new)
            if not rising.all():
                new[~rising] = -1.0
            np.subtract(new, s, out=tmp)
            np.abs(tmp, out=tmp)
            np.multiply(_TOL, s, out=u)
            np.less_equal(tmp, u, out=small)
            small &= rising  # converged
            np.less(lo, new, out=inside)
            inside &= np.less(new, hi, out=below)
            np.abs(g, out=g)
            np.copyto(stop, small)  # keep_s: converged, or a zero (or NaN) residual
            if not g.min() > 0.0:
                stop |= ~(g > 0.0)
            keep_s = stop.copy() if not inside.all() else stop
            if not inside.all():
                outside = np.flatnonzero(~inside)
                lo_o, hi_o = lo[outside], hi[outside]
                fallback = np.where(
                    hi_o < np.inf, 0.5 * (lo_o + hi_o), 2.0 * py_max(s[outside], lo_o)
                )
                lost = (fallback > 1e12) | (fallback == lo_o) | (fallback == hi_o)
                new[outside] = fallback
                stop[outside[lost]] = True
            stop &= going
            if stop.any():
                at = np.flatnonzero(stop)
                out[w.index[at]] = np.where(keep_s[at], s[at], -1.0)
                going &= ~stop
            live = np.count_nonzero(going)
            if not live:
                return out
            if live == n:
                np.copyto(s, new)  # nothing has stopped since the last compaction
            else:
                np.negative(going, dtype=np.int64, out=sign)
                choose(sign, new, s)
            if 2 * live < n:
                w.keep(going)
    going = w.values["going"]
    out[w.index[going]] = -1.0  # no convergence in 60 steps
    return out


def _step_derivative(u, slope_t, point, coef, dq):
    """:func:`bezier_ik.conic._step_derivative` over rows."""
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
    num = (chx * vtx + chy * vty) * slope_t + chx * (mtx - mux) + chy * (mty - muy)
    return np.where(den > 0.0, num / den, np.nan), (cux, cuy, vux, vuy, mux, muy)


def conic_walk(
    qx: np.ndarray,
    qy: np.ndarray,
    w: np.ndarray,
    dist: np.ndarray,
    lengths: Sequence[Any],
    guesses: list[Any],
    dq: tuple[np.ndarray, np.ndarray, np.ndarray],
) -> ConicWalk:
    """:func:`bezier_ik.conic.conic_walk` over rows, with the family slope ``dq``.

    ``guesses`` (per link: an array of steps, or 0.0) is updated as the scalar walk does.
    Up to :data:`WALK_TAIL` rows walk the scalar walk itself, row by row.
    """
    if len(qx) <= WALK_TAIL:
        return _conic_walk_rows(qx, qy, w, dist, lengths, guesses, dq)
    coef = _coefficients(qx, qy, w, dist)
    n1x, n1y, n2x, n2y, w2, g2x, g2y = coef
    k = len(qx)
    t, ts = np.zeros(k), [np.zeros(k)]
    margin, odd = np.ones(k), np.zeros(k, dtype=bool)
    slope_t = np.zeros(k)
    slopes = [slope_t]
    point = (np.zeros(k), np.zeros(k), n1x, n1y, np.zeros(k), np.zeros(k))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for i, d in enumerate(lengths):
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
            guess = np.broadcast_to(guesses[i], (k,))
            s = np.where(guess > 0.0, guess, 0.0)
            s = np.where(s != 0.0, s, d * wt * wt / np.sqrt(p[0]))
            s = _newton(s, t, wt, fx0, fy0, ex, ey, hx, hy, w2, g2x, g2y, _rows(d, k))
            low = np.where(s > 0.0, _cubic_min(p, s) / p[0], -1.0)
            odd |= ~(low > 0.0)
            guesses[i] = s
            margin = py_min(margin, low)
            slope_t, point = _step_derivative(t + s, slope_t, point, coef, dq)
            slopes.append(slope_t)
            t = t + s
            ts.append(t)
    return ConicWalk(t, ~odd, ts, margin, slope_t, odd, slopes)


def _conic_walk_rows(qx, qy, w, dist, lengths, guesses, dq) -> ConicWalk:
    """:func:`conic_walk` for a few rows: the scalar walk itself, row by row (the same bits).

    The scalar walk takes its exact first-crossing steps itself, so no row is ``odd`` but one
    that it stops early (the chain outruns the curve: fewer joints than links).
    """
    k, links = len(qx), len(lengths)
    per_link = [np.broadcast_to(d, (k,)).tolist() for d in lengths]
    starts = [np.broadcast_to(g, (k,)).tolist() for g in guesses]
    slopes = [np.broadcast_to(v, (k,)).tolist() for v in dq]
    t_tip, margin, slope = np.empty(k), np.empty(k), np.empty(k)
    valid, odd = np.zeros(k, dtype=bool), np.zeros(k, dtype=bool)
    ts, steps = np.zeros((links + 1, k)), np.zeros((links, k))
    joint_slopes = np.zeros((links + 1, k))
    rows = zip(qx.tolist(), qy.tolist(), w.tolist(), dist.tolist(), strict=True)
    for r, (x, y, weight, d) in enumerate(rows):
        row = [g[r] for g in starts]
        walk = scalar_conic_walk(x, y, weight, d, [c[r] for c in per_link], row,
                                 tuple(v[r] for v in slopes))  # fmt: skip
        t_tip[r], valid[r], margin[r], slope[r] = walk.t_tip, walk.valid, walk.margin, walk.slope
        odd[r] = len(walk.ts) != links + 1
        if not odd[r]:
            ts[:, r], steps[:, r], joint_slopes[:, r] = walk.ts, row, walk.slopes
    guesses[:] = list(steps)
    return ConicWalk(t_tip, valid & ~odd, list(ts), margin, slope, odd, list(joint_slopes))


def _rows(d: Any, k: int) -> np.ndarray:
    return np.full(k, d) if isinstance(d, float) else d


def conic_point(qx, qy, w, dist, t) -> tuple[np.ndarray, np.ndarray]:
    """:func:`bezier_ik.conic.conic_point` over rows: the local point ``C(t)``."""
    b = 2.0 * t * (1.0 - t)
    den = 1.0 - (1.0 - w) * b
    return (b * qx + t * t * dist) / den, b * qy / den


_ = math  # the module's arithmetic is numpy's; math stays importable for type checkers
