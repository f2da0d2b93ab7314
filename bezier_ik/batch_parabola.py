"""The paper's parabola over many rows: :mod:`bezier_ik.parabola`'s walks, row by row in numpy.

Each function is its scalar namesake in :mod:`bezier_ik.parabola` with every per-row number an
array over the rows (P1 ``(px, py)``, the distance ``tx``; link lengths shared floats or per-row
arrays), written with the same operations in the same order, so that every row gets the same
bits as the scalar function (see :mod:`bezier_ik.batch_libm`). The bracketed Newton loops stop
each row where the scalar loop does and drop it from the working set (:mod:`bezier_ik.batch_rows`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from .batch_libm import exact
from .batch_rows import Working, choose, py_max, py_min
from .parabola import _TOL, FIRST_CROSSING_STEPS, first_crossing_before, first_crossing_newton
from .parabola import chord_newton as scalar_chord_newton
from .parabola import chord_walk as scalar_chord_walk
from .parabola import first_crossing_walk as scalar_first_crossing_walk

__all__ = [
    "chord_walk",
    "first_crossing_walk",
    "height_for_length",
    "parabola_length",
    "parabola_margin",
]

_NEWTON = ("s", "vv", "vb", "bb", "d", "lo", "hi", "going")


def _cold_start(d: Any, vv: np.ndarray, vb: np.ndarray, bb: np.ndarray) -> np.ndarray:
    """The first walk's step guess (no previous step), as ``parabola.chord_walk`` makes it."""
    with np.errstate(divide="ignore", invalid="ignore"):
        s = d / np.sqrt(vv)
        s = s * py_max(0.5, 1.0 - s * vb / vv)
        flat = np.sqrt(d / np.sqrt(bb))
    return np.where(vv > 0.0, s, flat)


def _chord_newton(s: np.ndarray, vv: np.ndarray, vb: np.ndarray, bb: np.ndarray, d: Any):
    """The step ``s`` with ``|C(t + s) - C(t)| = d``: chord_walk's bracketed Newton (60 steps).

    Rows that stop keep their step (frozen) and ride along until fewer than half the working
    set is live, then the set is compacted and the stopped rows' steps written out; the
    arithmetic is in place, in the scalar order, into buffers made once (views of their first
    rows after a compaction). The bracket and the step are updated by bitwise selects
    (:func:`~bezier_ik.batch_rows.choose`): a row's bracket is read only while it is live, so
    the residual's sign bit is the mask (a zero or NaN residual stops the row). The rare cases
    (a zero distance, a slope that is not positive, a zero or NaN residual, a step outside the
    bracket) are found by one reduction each and handled only where they occur.
    """
    out = np.empty(len(s))
    k = len(s)
    w = Working(np.arange(k), s=s.copy(), vv=vv, vb=vb, bb=bb, d=d, lo=np.zeros(k),
                hi=np.full(k, np.inf), going=np.ones(k, dtype=bool))  # fmt: skip
    floats = np.empty((6, k))
    lane = np.empty(k, dtype=np.int64)
    flags = np.empty((3, k), dtype=bool)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for it in range(60):
            v = w.values
            s, vv, vb, bb, d, lo, hi, going = (v[n] for n in _NEWTON)
            n = len(s)
            s2, q, b, g, slope, new = (row[:n] for row in floats)
            sign, stop, inside, below = lane[:n], flags[0, :n], flags[1, :n], flags[2, :n]
            np.multiply(s, s, out=s2)
            np.multiply(2.0, s, out=q)  # vv + 2 s vb + s2 bb, as the scalar loop groups it
            q *= vb
            q += vv
            np.multiply(s2, bb, out=b)
            q += b
            q *= s2
            dist = np.sqrt(q, out=q)
            np.subtract(dist, d, out=g)
            np.right_shift(g.view(np.int64), 63, out=sign)  # -1 where g < 0: lo = s there
            choose(sign, s, lo)
            np.negative(g, out=b)
            np.right_shift(b.view(np.int64), 63, out=sign)  # -1 where g > 0: hi = s there
            choose(sign, s, hi)
            np.multiply(3.0, s, out=slope)  # s (vv + 3 s vb + 2 s2 bb) / dist
            slope *= vb
            slope += vv
            np.multiply(2.0, s2, out=b)
            b *= bb
            slope += b
            slope *= s
            slope /= dist
            if not dist.min() > 0.0:  # a zero distance (or NaN): no slope there
                slope[~(dist > 0.0)] = 0.0
            step = np.divide(g, slope, out=s2)
            np.subtract(s, step, out=new)
            np.abs(step, out=step)
            np.multiply(_TOL, s, out=b)
            np.less_equal(step, b, out=stop)
            if not slope.min() > 0.0:  # a slope that is not positive (or NaN): no step
                falling = ~(slope > 0.0)
                stop &= ~falling
                new[falling] = -1.0
            if not np.abs(g, out=g).min() > 0.0:
                stop |= ~(g > 0.0)  # a zero (or NaN) residual
            np.less(lo, new, out=inside)
            inside &= np.less(new, hi, out=below)
            if not inside.all():
                outside = np.flatnonzero(~inside)
                lo_o, hi_o = lo[outside], hi[outside]
                new[outside] = np.where(
                    hi_o < np.inf, 0.5 * (lo_o + hi_o), 2.0 * py_max(s[outside], lo_o)
                )
            np.greater(going, stop, out=going)  # going and not stop
            live = np.count_nonzero(going)
            if live == n:
                np.copyto(s, new)  # nothing has stopped since the last compaction
            else:
                np.negative(going, dtype=np.int64, out=sign)
                choose(sign, new, s)
            if not live:
                break
            if 2 * live < n or live <= _TAIL:
                done = np.flatnonzero(~going)
                out[w.index[done]] = s[done]
                w.keep(going)
            if live <= _TAIL:  # a few rows left: their remaining steps in Python floats
                v = w.values
                per_row = [np.broadcast_to(v[name], (live,)).tolist() for name in _NEWTON[:-1]]
                rows = zip(*per_row, strict=True)
                out[w.index] = [scalar_chord_newton(*row, 59 - it) for row in rows]
                return out
    out[w.index] = w.values["s"]  # stopped rows' frozen steps; where the budget is spent, the last
    return out


def chord_walk(
    px: np.ndarray,
    py: np.ndarray,
    tx: np.ndarray,
    lengths: Sequence[Any],
    guesses: list[Any],
    taus: list[np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[np.ndarray]]:
    """:func:`bezier_ik.parabola.chord_walk` over rows; ``guesses`` (per link) is updated.

    ``guesses[i]`` is an array of the previous walk's steps, or 0.0 for a first walk.
    ``taus``, if given, gets each joint's ``d t / d py`` appended (one array per joint), as
    the scalar walk's.

    Returns:
        ``(t_tip, dt_tip/dpy, valid, ts)``, each per row (``ts``: one array per joint).
    """
    if len(px) <= _WALK_TAIL:
        return _chord_walk_rows(px, py, tx, lengths, guesses, taus)
    bx, by = tx - 2.0 * px, -2.0 * py
    bb = bx * bx + by * by
    bb4, bb8, bends = 4.0 * bb, 8.0 * bb, bb > 0.0
    k = len(px)
    t = np.zeros(k)
    tau = np.zeros(k)
    valid = np.ones(k, dtype=bool)
    ts = [t]
    if taus is not None:
        taus.append(tau)
    tmp = np.empty(k)
    before = 2.0 * t * (1.0 - t)  # 2 t (1 - t) at the joint, carried from the link before
    with np.errstate(divide="ignore", invalid="ignore"):
        for i, d in enumerate(lengths):
            vx = t * bx  # vx, vy = 2 (px + t bx), 2 (py + t by)
            vx += px
            vx *= 2.0
            vy = t * by
            vy += py
            vy *= 2.0
            vv = vx * vx
            vv += np.multiply(vy, vy, out=tmp)
            vb = vx * bx
            vb += np.multiply(vy, by, out=tmp)
            s = np.broadcast_to(guesses[i], (k,))
            cold = s <= 0.0
            if cold.any():
                s = np.where(cold, _cold_start(d, vv, vb, bb), s)
            s = _chord_newton(s, vv, vb, bb, d)
            # The same operations as the scalar walk in its order (in place where they can
            # be; a sum or product with its operands swapped is the same float).
            disc = 9.0 * vb  # 9 vb vb - 8 bb vv
            disc *= vb
            disc -= np.multiply(bb8, vv, out=tmp)
            turned = vb < 0.0
            turned &= bends
            turned &= disc >= 0.0
            if turned.any():  # s >= (-3 vb - sqrt(disc)) / (4 bb) where the distance turns
                root = -3.0 * vb
                root -= np.sqrt(disc, out=disc)
                root /= bb4
                turned &= s >= root
                if turned.any():
                    _before_turns(s, root, vv, vb, bb, d, turned)
            guesses[i] = s  # after any redo, as the scalar walk stores it
            np.greater(valid, turned, out=valid)  # valid and not turned
            t2 = t + s
            s_twice = 2.0 * s
            s2 = s * s
            wx = s * vx  # s v + s^2 B
            wx += np.multiply(s2, bx, out=tmp)
            wy = s * vy
            wy += np.multiply(s2, by, out=tmp)
            v2x = s_twice * bx  # v + 2 s B, the tangent at t + s
            v2x += vx
            v2y = np.multiply(s_twice, by, out=s_twice)
            v2y += vy
            f_s = wx * v2x
            f_s += np.multiply(wy, v2y, out=tmp)
            v2x -= vx  # f_t = wx (v2x - vx) + wy (v2y - vy)
            v2x *= wx
            v2y -= vy
            v2y *= wy
            f_t = v2x
            f_t += v2y
            after = 2.0 * t2  # f_h = wy (2 t2 (1 - t2) - 2 t (1 - t))
            after *= np.subtract(1.0, t2, out=tmp)
            f_h = np.subtract(after, before, out=tmp)
            f_h *= wy
            before = after
            back = f_s <= 0.0
            if back.any():
                valid &= ~back
                f_s = np.where(back, py_max(f_s, 1e-300), f_s)
            f_t *= tau
            f_t += f_h
            np.negative(f_t, out=f_t)
            f_t /= f_s
            tau = tau + f_t  # tau + -(f_t tau + f_h) / f_s
            t = t2
            ts.append(t)
            if taus is not None:
                taus.append(tau)
    return t, tau, valid, ts


def _before_turns(s, turn, vv, vb, bb, d, turned) -> None:
    """Redo the ``turned`` rows' steps by :func:`~bezier_ik.parabola.first_crossing_before`.

    The rows whose Newton went past a turn of the distance (a few % of a walk's rows; most of
    them are invalid anyway and only pay the test at the turn): each is the scalar function
    on its Python floats, so the same bits. ``s`` and ``turned`` are updated in place.
    """
    rows = np.flatnonzero(turned)
    lengths = np.broadcast_to(d, s.shape)[rows].tolist()
    columns = (a[rows].tolist() for a in (s, turn, vv, vb, bb))
    for r, args, length in zip(rows.tolist(), zip(*columns, strict=True), lengths, strict=True):
        s[r] = first_crossing_before(*args, length)
        turned[r] = s[r] >= args[1]


def _chord_walk_rows(px, py, tx, lengths, guesses, taus) -> tuple[np.ndarray, ...]:
    """:func:`chord_walk` for a few rows: the scalar walk itself, row by row (the same bits)."""
    k, links = len(px), len(lengths)
    per_link = [np.broadcast_to(d, (k,)).tolist() for d in lengths]
    starts = [np.broadcast_to(g, (k,)).tolist() for g in guesses]
    t_tip, tau, valid = np.empty(k), np.empty(k), np.empty(k, dtype=bool)
    ts, steps, slopes = np.empty((links + 1, k)), np.empty((links, k)), np.empty((links + 1, k))
    for r, (x, y, d) in enumerate(zip(px.tolist(), py.tolist(), tx.tolist(), strict=True)):
        row, row_taus = [g[r] for g in starts], []
        t_tip[r], tau[r], valid[r], walk = scalar_chord_walk(
            x, y, d, [c[r] for c in per_link], row, taus=row_taus
        )
        ts[:, r], steps[:, r], slopes[:, r] = walk, row, row_taus
    guesses[:] = list(steps)
    if taus is not None:
        taus.extend(slopes)
    return t_tip, tau, valid, list(ts)


def _first_start(d: Any, vv: np.ndarray, vb: np.ndarray, bb: np.ndarray):
    """The rising piece ``(lo, hi)`` that holds the first crossing, and Newton's start."""
    k = len(vv)
    lo, hi = np.zeros(k), np.full(k, np.inf)
    d2 = d * d
    disc = 9.0 * vb * vb - 8.0 * bb * vv
    turns = (vb < 0.0) & (disc > 0.0)
    root = np.sqrt(np.where(turns, disc, 0.0))
    s1 = (-3.0 * vb - root) / (4.0 * bb)
    peak = s1 * s1 * (vv + s1 * (2.0 * vb + s1 * bb)) >= d2
    hi = np.where(turns & peak, s1, hi)
    lo = np.where(turns & ~peak, (-3.0 * vb + root) / (4.0 * bb), lo)
    ahead = np.where(vv > 0.0, d / np.sqrt(vv), 1.0)
    s = np.where(hi < np.inf, 0.5 * (lo + hi), lo + ahead)
    return lo, hi, s, d2


_TAIL = 24
"""Rows below which a vectorised Newton loop finishes its rows one by one in Python floats
(the same operations, so the same bits): a numpy step costs ~1 us a call whatever its size."""
_WALK_TAIL = 48
"""Rows up to which a walk is the scalar walk row by row: a vectorised walk costs ~1 ms of
numpy calls whatever its size, a scalar one ~10 us a row."""


def _first_newton(s, lo, hi, vv, vb, bb, d2) -> np.ndarray:
    """first_crossing_walk's bracketed Newton on the squared distance (200 steps)."""
    out = s.copy()
    w = Working(np.arange(len(s)), s=s, lo=lo, hi=hi, vv=vv, vb=vb, bb=bb, d2=d2)
    for done in range(FIRST_CROSSING_STEPS):
        s, lo, hi, vv, vb, bb, d2 = (w.values[n] for n in ("s", "lo", "hi", "vv", "vb", "bb", "d2"))
        if len(w) <= _TAIL:
            rest = FIRST_CROSSING_STEPS - done
            rows = zip(s.tolist(), lo.tolist(), hi.tolist(), vv.tolist(), vb.tolist(),
                       bb.tolist(), d2.tolist(), strict=True)  # fmt: skip
            out[w.index] = [first_crossing_newton(*row, rest) for row in rows]
            return out
        f = s * s * (vv + s * (2.0 * vb + s * bb)) - d2
        neg, pos = f < 0.0, f > 0.0
        lo = np.where(neg, s, lo)
        hi = np.where(pos, s, hi)
        slope = 2.0 * s * (vv + s * (3.0 * vb + 2.0 * s * bb))
        new = np.where(slope > 0.0, s - f / slope, -1.0)
        outside = ~((lo < new) & (new < hi))
        if outside.any():
            wide = 2.0 * py_max(py_max(s, lo), 1e-300)
            new = np.where(outside, np.where(hi < np.inf, 0.5 * (lo + hi), wide), new)
        small = np.abs(new - s) <= _TOL * s
        zero = ~(neg | pos)
        stop = zero | small
        if stop.any():
            out[w.index[stop]] = np.where(zero, s, new)[stop]
        w.set(s=new, lo=lo, hi=hi)
        w.keep(~stop)
        if not len(w):
            return out
    out[w.index] = w.values["s"]
    return out


def first_crossing_walk(
    px: np.ndarray, py: np.ndarray, tx: np.ndarray, lengths: Sequence[Any]
) -> np.ndarray:
    """:func:`bezier_ik.parabola.first_crossing_walk` over rows: the tip's curve parameter."""
    if len(px) <= _WALK_TAIL:  # a few rows: the scalar walk itself, row by row
        k = len(px)
        per_link = [np.broadcast_to(d, (k,)).tolist() for d in lengths]
        rows = zip(px.tolist(), py.tolist(), tx.tolist(), strict=True)
        return np.array(
            [scalar_first_crossing_walk(x, y, d, [c[r] for c in per_link])
             for r, (x, y, d) in enumerate(rows)], dtype=float,
        )  # fmt: skip
    bx, by = tx - 2.0 * px, -2.0 * py
    bb = bx * bx + by * by
    t = np.zeros(len(px))
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for d in lengths:
            vx, vy = 2.0 * (px + t * bx), 2.0 * (py + t * by)
            vv, vb = vx * vx + vy * vy, vx * bx + vy * by
            lo, hi, s, d2 = _first_start(d, vv, vb, bb)
            t = t + _first_newton(s, lo, hi, vv, vb, bb, np.broadcast_to(d2, s.shape).copy())
    return t


def parabola_length(px: np.ndarray, py: np.ndarray, tx: np.ndarray) -> np.ndarray:
    """:func:`bezier_ik.parabola.parabola_length` over rows (closed form).

    Where every row is bent (the usual case) the primitive is computed on the whole arrays,
    with no masked copies; the values are the same either way.
    """
    libm = exact()
    ax, ay = px, py
    bx, by = tx - 2.0 * px, -2.0 * py
    b2 = bx * bx + by * by
    a2 = ax * ax + ay * ay
    flat = b2 <= 1e-300
    with np.errstate(divide="ignore", invalid="ignore"):
        ab = ax * bx + ay * by
        u0 = ab / b2
        m = py_max(0.0, a2 / b2 - libm.pow(u0, 2.0))
        bent = ~flat & (m > 0.0)
        every = bool(bent.all())
        root = np.sqrt(m)

        def primitive(w: np.ndarray) -> np.ndarray:
            if every:
                return w * np.sqrt(w * w + m) + m * libm.asinh(w / root)
            out = w * np.abs(w)
            if bent.any():
                wb, mb, rb = w[bent], m[bent], root[bent]
                out[bent] = wb * np.sqrt(wb * wb + mb) + mb * libm.asinh(wb / rb)
            return out

        length = np.sqrt(b2) * (primitive(1.0 + u0) - primitive(u0))
    return length if every else np.where(flat, 2.0 * np.sqrt(a2), length)


def height_for_length(
    px: np.ndarray, tx: np.ndarray, length: Any, cap: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`bezier_ik.parabola.height_for_length` over rows: Newton's first P1 height.

    Returns:
        ``(h, short)`` per row: the height, and whether it is ``cap`` because even there the
        arc is no longer than ``length``.
    """
    k = len(px)
    cx = 0.5 * px + 0.25 * tx
    half_minor = np.sqrt(py_max(0.0, 0.25 * (length * length - tx * tx)))
    r = (cx - 0.5 * tx) / (0.5 * length)
    hi = py_min(cap, 2.0 * half_minor * np.sqrt(py_max(0.0, 1.0 - r * r)))
    f_hi = parabola_length(px, hi, tx) - length
    out = hi.copy()
    at_hi = f_hi <= 0.0
    capped = at_hi & (hi == cap)
    f_lo = parabola_length(px, np.zeros(k), tx) - length
    out[~at_hi & (f_lo >= 0.0)] = 0.0
    todo = np.flatnonzero(~at_hi & ~(f_lo >= 0.0))
    length = np.broadcast_to(length, (k,))
    w = Working(
        todo,
        px=px[todo],
        tx=tx[todo],
        length=length[todo].copy(),
        lo=np.zeros(len(todo)),
        hi=hi[todo],
        f_lo=f_lo[todo],
        f_hi=f_hi[todo],
        side=np.zeros(len(todo), dtype=np.int8),
    )
    for _ in range(40):
        if not len(w):
            break
        v = w.values
        lo, hi, f_lo, f_hi, side = v["lo"], v["hi"], v["f_lo"], v["f_hi"], v["side"]
        h = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        f = parabola_length(v["px"], h, v["tx"]) - v["length"]
        out[w.index] = h
        done = np.abs(f) <= 1e-3 * v["length"]
        long = f > 0.0
        w.set(
            hi=np.where(long, h, hi),
            f_hi=np.where(long, f, np.where(~long & (side == -1), f_hi * 0.5, f_hi)),
            lo=np.where(long, lo, h),
            f_lo=np.where(long, np.where(side == 1, f_lo * 0.5, f_lo), f),
            side=np.where(long, 1, -1).astype(np.int8),
        )
        w.keep(~done)
    return out, capped


def parabola_margin(
    px: np.ndarray, py: np.ndarray, tx: np.ndarray, ts: Sequence[np.ndarray]
) -> np.ndarray:
    """:func:`bezier_ik.parabola.parabola_margin` over rows (closed form)."""
    bx, by = tx - 2.0 * px, -2.0 * py
    bb = bx * bx + by * by
    margin = np.ones(len(px))
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex_ok = bb > 0.0
        for t, t_next in zip(ts[:-1], ts[1:], strict=True):
            vx, vy = 2.0 * (px + t * bx), 2.0 * (py + t * by)
            vv, vb, s = vx * vx + vy * vy, vx * bx + vy * by, t_next - t
            low = py_min(1.0, 1.0 + s * (3.0 * vb + 2.0 * bb * s) / vv)
            vertex = np.where(vertex_ok, -0.75 * vb / bb, -1.0)
            inside = (0.0 < vertex) & (vertex < s)
            at_vertex = 1.0 + vertex * (3.0 * vb + 2.0 * bb * vertex) / vv
            low = np.where(inside, py_min(low, at_vertex), low)
            margin = py_min(margin, low)
    return margin
