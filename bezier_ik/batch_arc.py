"""The circular arc over many rows: :mod:`bezier_ik.arc`'s chord equation and pose, row by row.

:func:`arc_rows` is :func:`bezier_ik.arc.arc_solution` and :func:`arc_pose` the joints of
:func:`bezier_ik.arc.arc_candidate`, in numpy over rows: Brent's method with each row's own
bracket and steps (the scalar ``_brent``'s branches as masks), on the arc angle when the
target is at least as far as the longest link, else on half the longest link's chord angle
(major arcs), with ``math``'s functions bit for bit (:mod:`bezier_ik.batch_libm`). Links of
the same length share their ``asin`` (the paper's arm has one length).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .batch_frame import Rows, world
from .batch_libm import exact
from .batch_rows import Working, py_min
from .frame import EPS

__all__ = ["ArcRows", "arc_pose", "arc_rows"]

_TWO_PI = 2.0 * math.pi
_HALF_PI = 0.5 * math.pi


@dataclass
class ArcRows:
    """The arcs of some rows (arrays (k,)).

    Attributes:
        held: Whether an arc holds the row's chain (``arc_solution`` is not ``None``).
        converged: Whether Brent met its tolerance (and the arc has steps).
        theta: Arc angle [rad].
        steps: Chord angle of each link [rad] (arrays per link).
        radius: Radius [link units].
        evaluations: Residual evaluations spent.
    """

    held: np.ndarray
    converged: np.ndarray
    theta: np.ndarray
    steps: list[np.ndarray]
    radius: np.ndarray
    evaluations: np.ndarray


def _sum_asin(
    ratios: list[Any], pick: np.ndarray, sine: np.ndarray, first: np.ndarray | None = None
) -> np.ndarray:
    """``acc = first; acc += asin(min(1, r * sine))`` over the ratios of rows ``pick``, in order.

    A ratio array that appears more than once (links of one length) is evaluated once.
    """
    asin = exact().asin
    seen: dict[int, np.ndarray] = {}
    acc = np.zeros(len(sine)) if first is None else first
    for r in ratios:
        key = id(r)
        if key not in seen:
            seen[key] = asin(py_min(1.0, _cut(r, pick) * sine))
        acc = acc + seen[key]
    return acc


def _brent(
    f: Callable[[np.ndarray, np.ndarray], np.ndarray],
    a: np.ndarray,
    b: np.ndarray,
    fa: np.ndarray,
    fb: np.ndarray,
    xtol: float,
    max_iter: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`bezier_ik.arc._brent` over rows: ``(x, evaluations, ok)``.

    ``f(x, rows)`` evaluates the residual of rows ``rows`` (indices) at ``x``.
    """
    k = len(a)
    x_out, count, ok = b.copy(), np.zeros(k, dtype=np.int64), np.zeros(k, dtype=bool)
    x_out[fa == 0.0] = a[fa == 0.0]
    ok[(fa == 0.0) | (fb == 0.0)] = True
    todo = np.flatnonzero(~ok)
    w = Working(todo, a=a[todo], b=b[todo], fa=fa[todo], fb=fb[todo], c=a[todo], fc=fa[todo],
                d=(b - a)[todo], e=(b - a)[todo])  # fmt: skip
    for it in range(1, max_iter + 1):
        if not len(w):
            break
        v = w.values
        a, b, fa, fb, c, fc, d, e = (v[n] for n in ("a", "b", "fa", "fb", "c", "fc", "d", "e"))
        same = (fb > 0) == (fc > 0)  # the root is not between b and c: restart from a
        c, fc = np.where(same, a, c), np.where(same, fa, fc)
        d, e = np.where(same, b - a, d), np.where(same, b - a, e)
        swap = np.abs(fc) < np.abs(fb)
        a, b, c = np.where(swap, b, a), np.where(swap, c, b), np.where(swap, b, c)
        fa, fb, fc = np.where(swap, fb, fa), np.where(swap, fc, fb), np.where(swap, fb, fc)
        tol1 = 2.0 * EPS * np.abs(b) + 0.5 * xtol
        xm = 0.5 * (c - b)
        done = (np.abs(xm) <= tol1) | (fb == 0.0)
        x_out[w.index[done]], count[w.index[done]], ok[w.index[done]] = b[done], it - 1, True
        d, e = _brent_step(a, b, c, fa, fb, fc, d, e, tol1, xm)
        a, fa = b, fb
        b = b + np.where(np.abs(d) > tol1, d, np.copysign(tol1, xm))
        w.set(a=a, b=b, fa=fa, c=c, fc=fc, d=d, e=e)
        w.keep(~done)
        if len(w):
            w.set(fb=f(w.values["b"], w.index))
    if len(w):  # the budget is spent
        x_out[w.index], count[w.index] = w.values["b"], max_iter
    return x_out, count, ok


def _brent_step(a, b, c, fa, fb, fc, d, e, tol1, xm) -> tuple[np.ndarray, np.ndarray]:
    """Brent's choice between interpolation and bisection: the new ``(d, e)``."""
    with np.errstate(divide="ignore", invalid="ignore"):
        interpolate = (np.abs(e) >= tol1) & (np.abs(fa) > np.abs(fb))
        s = fb / fa
        secant = a == c
        q1, r = fa / fc, fb / fc
        p = np.where(secant, 2.0 * xm * s, s * (2.0 * xm * q1 * (q1 - r) - (b - a) * (r - 1.0)))
        q = np.where(secant, 1.0 - s, (q1 - 1.0) * (r - 1.0) * (s - 1.0))
        q = np.where(p > 0, -q, q)
        p = np.abs(p)
        accept = 2.0 * p < py_min(3.0 * xm * q - np.abs(tol1 * q), np.abs(e * q))
        take = interpolate & accept
        new_e = np.where(take, d, xm)
        new_d = np.where(take, p / q, xm)
    return new_d, new_e


def _by_arc_angle(rows: Rows, max_iter: int) -> ArcRows:
    """``D >= d_max`` rows: the unknown is the arc angle over ``(0, 2 pi)``."""
    sin = exact().sin
    dist = rows.dist
    ratios = _ratios(rows.lengths, dist)
    over = rows.total / dist - 1.0

    def excess(theta: np.ndarray, pick: np.ndarray) -> np.ndarray:
        half_sin = sin(0.5 * theta)
        acc = _sum_asin(ratios, pick, half_sin)
        with np.errstate(divide="ignore", invalid="ignore"):
            out = (2.0 * acc - theta) / theta
        return np.where(theta <= 0.0, _cut(over, pick), out)

    k = len(rows)
    theta, count, ok = _brent(
        excess, np.zeros(k), np.full(k, _TWO_PI), rows.per_row(over).copy(), np.full(k, -1.0),
        1e-15, max_iter,
    )  # fmt: skip
    half_sin = sin(0.5 * theta)
    steps = [2.0 * a for a in _each_asin(ratios, half_sin)]
    radius = dist / (2.0 * half_sin)
    return ArcRows(np.ones(k, dtype=bool), ok, theta, steps, radius, count)


def _by_longest_chord(rows: Rows, max_iter: int) -> ArcRows:
    """``D < d_max`` rows: major arcs, the unknown ``y = asin(d_max / 2R)`` in ``(0, pi / 2]``."""
    libm = exact()
    k = len(rows)
    links = rows.link_array()
    longest = np.argmax(links, axis=1)  # the first longest link, as lengths.index(d_max)
    d_max = links[np.arange(k), longest]
    others = _others(rows.lengths, longest, d_max)
    ratio = rows.dist / d_max

    def major(y: np.ndarray, pick: np.ndarray) -> np.ndarray:
        sin_y = libm.sin(y)
        first = y + libm.asin(py_min(1.0, ratio[pick] * sin_y))
        return 2.0 * _sum_asin(others, pick, sin_y, first) - _TWO_PI

    everyone = np.arange(k)
    g_top = major(np.full(k, _HALF_PI), everyone)
    held = ~(g_top < 0.0)
    y, count, ok = _brent(
        major, np.zeros(k), np.full(k, _HALF_PI), np.full(k, -_TWO_PI), g_top, 1e-16, max_iter
    )
    count = count + 1  # g_top
    ok &= held & (y > 0.0)
    x = libm.sin(y) / d_max
    steps = []
    for i, d in enumerate(rows.lengths):
        steps.append(np.where(longest == i, 2.0 * y, 2.0 * libm.asin(py_min(1.0, d * x))))
    theta = _TWO_PI - 2.0 * libm.asin(py_min(1.0, rows.dist * x))
    return ArcRows(held, ok, theta, steps, 0.5 / x, count)


def _ratios(lengths: list[Any], dist: np.ndarray) -> list[Any]:
    """``d / dist`` per link, one array per distinct shared length (so asins are shared)."""
    by_value: dict[float, np.ndarray] = {}
    out = []
    for d in lengths:
        if isinstance(d, float):
            out.append(by_value.setdefault(d, d / dist))
        else:
            out.append(d / dist)
    return out


def _others(lengths: list[Any], longest: np.ndarray, d_max: np.ndarray) -> list[np.ndarray]:
    """Per row, the links other than the longest, in order, over ``d_max``."""
    n = len(lengths)
    if all(isinstance(d, float) for d in lengths) and (longest == longest[0]).all():
        k = int(longest[0])
        return _ratios([d for i, d in enumerate(lengths) if i != k], d_max)
    columns = np.column_stack([np.broadcast_to(d, longest.shape) for d in lengths])
    out = []
    for j in range(n - 1):
        source = np.where(j < longest, j, j + 1)
        out.append(columns[np.arange(len(longest)), source] / d_max)
    return out


def _cut(value: Any, pick: np.ndarray) -> Any:
    return value[pick] if isinstance(value, np.ndarray) and value.ndim else value


def _each_asin(ratios: list[Any], sine: np.ndarray) -> list[np.ndarray]:
    asin = exact().asin
    seen: dict[int, np.ndarray] = {}
    return [seen.setdefault(id(r), asin(py_min(1.0, r * sine))) for r in ratios]


def arc_rows(rows: Rows, max_iter: int) -> ArcRows:
    """:func:`bezier_ik.arc.arc_solution` for every row (``held`` False: no arc)."""
    k = len(rows)
    links = rows.link_array()
    far = rows.dist >= links.max(axis=1)
    out = ArcRows(np.zeros(k, dtype=bool), np.zeros(k, dtype=bool), np.full(k, np.nan),
                  [np.full(k, np.nan) for _ in rows.lengths], np.full(k, np.nan),
                  np.zeros(k, dtype=np.int64))  # fmt: skip
    for mask, method in ((far, _by_arc_angle), (~far, _by_longest_chord)):
        pick = np.flatnonzero(mask)
        if pick.size:
            part = method(rows.take(pick), max_iter)
            out.held[pick], out.converged[pick] = part.held, part.converged
            out.theta[pick], out.radius[pick] = part.theta, part.radius
            out.evaluations[pick] = part.evaluations
            for mine, theirs in zip(out.steps, part.steps, strict=True):
                mine[pick] = theirs
    return out


def arc_pose(rows: Rows, side: np.ndarray, arc: ArcRows) -> tuple[np.ndarray, np.ndarray]:
    """Joints (k, m, 2) and control points (k, 3, 2; NaN where none) of each row's arc."""
    libm = exact()
    dist, theta, radius = rows.dist, arc.theta, arc.radius
    half = 0.5 * dist
    cy = -radius * libm.cos(0.5 * theta)
    angle = libm.atan2(-cy, -half)
    k, m = len(rows), rows.n_links + 1
    joints = np.empty((k, m, 2))
    for j in range(m):
        if j:
            angle = angle - arc.steps[j - 1]
        x, y = world(rows, side, half + radius * libm.cos(angle), cy + radius * libm.sin(angle))
        joints[:, j, 0], joints[:, j, 1] = x, y
    weight = libm.cos(0.5 * theta)
    control = np.full((k, 3, 2), np.nan)
    has = (dist > 0.0) & (np.abs(weight) > 1e-9)
    px, py = world(rows, side, half, half * libm.tan(0.5 * theta))
    control[has, 0, 0], control[has, 0, 1] = rows.ox[has], rows.oy[has]
    control[has, 1, 0], control[has, 1, 1] = px[has], py[has]
    control[has, 2, 0], control[has, 2, 1] = rows.tx[has], rows.ty[has]
    return joints, control
