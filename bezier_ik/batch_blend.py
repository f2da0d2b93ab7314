"""The blend between the parabola and the arc over many rows: :mod:`bezier_ik.blend` in numpy.

:func:`blend_rows` is :func:`bezier_ik.blend.blend_candidate` row by row: the conic of each
row's strength, the start between the parabola's and the circle's mid-heights, every Newton or
bisection step on the mid-height and its stopping rules, each walk by
:func:`bezier_ik.batch_conic.conic_walk`, with the same operations in the same order (``math``'s
functions bit for bit, :mod:`bezier_ik.batch_libm`). A row whose walk needs the scalar walk's
exact first-crossing search (``odd``) stops there and is reported, for the caller to hand to
``solve``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .batch_conic import conic_point, conic_walk
from .batch_frame import Rows, world
from .batch_libm import exact
from .batch_rows import py_max, py_min
from .carry import last_step_rows
from .frame import EPS

__all__ = ["BlendRows", "blend_conic", "blend_pose", "blend_rows"]

_TOL = 4.0 * EPS


class BlendRows:
    """The blends of some rows (arrays (k,)).

    Attributes:
        ok: Whether the blend converged on a valid walk (and needed no scalar step).
        odd: Whether a walk needed the scalar walk's exact first-crossing search.
        m: The mid-height [link units].
        lam: The strength.
        ts: Curve parameters of the joints, one array per joint (where ``ok``).
        count: Residual evaluations spent.
    """

    def __init__(self, k: int, n_links: int, lam: np.ndarray) -> None:
        self.ok = np.zeros(k, dtype=bool)
        self.odd = np.zeros(k, dtype=bool)
        self.m = np.zeros(k)
        self.lam = lam
        self.ts = [np.zeros(k) for _ in range(n_links + 1)]
        self.count = np.zeros(k, dtype=np.int64)


def _circle_weight(m: np.ndarray, dist: np.ndarray) -> np.ndarray:
    tau = 2.0 * m / dist
    tau2 = tau * tau
    return (1.0 - tau2) / (1.0 + tau2)


def blend_conic(m, dist, lam) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`bezier_ik.blend.blend_conic` over rows: ``(q_x, q_y, w)``."""
    w = (1.0 - lam) + lam * _circle_weight(m, dist)
    return 0.5 * w * dist, m * (1.0 + w), w


def _blend_slope(m, dist, lam) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`bezier_ik.blend.blend_conic_slope` over rows."""
    tau = 2.0 * m / dist
    dw = lam * -8.0 * tau / (dist * exact().pow(1.0 + tau * tau, 2.0))
    w = (1.0 - lam) + lam * _circle_weight(m, dist)
    return 0.5 * dist * dw, (1.0 + w) + m * dw, dw


class _Walked(NamedTuple):
    t_tip: np.ndarray
    valid: np.ndarray
    slope: np.ndarray
    odd: np.ndarray
    ts: list[np.ndarray]
    slopes: list[np.ndarray]


def _walk(rows: Rows, live: np.ndarray, m, lam, guesses, out: BlendRows) -> _Walked:
    """One walk of the live rows at their mid-heights; their guesses and ts are updated."""
    sub = rows.take(live)
    ml, lamd = m[live], lam[live]
    qx, qy, w = blend_conic(ml, sub.dist, lamd)
    mine = [g[live] for g in guesses]
    walk = conic_walk(qx, qy, w, sub.dist, sub.lengths, mine, _blend_slope(ml, sub.dist, lamd))
    for full, part in zip(guesses, mine, strict=True):
        full[live] = part
    for full, part in zip(out.ts, walk.ts, strict=True):
        full[live] = part
    return _Walked(walk.t_tip, walk.valid, walk.slope, walk.odd, walk.ts, walk.slopes)


def blend_rows(
    rows: Rows, lam: np.ndarray, m_circle: np.ndarray, m_parabola: np.ndarray, max_iter: int
) -> BlendRows:
    """The blend of strength ``lam`` for every row, between the circle's and parabola's ``m``."""
    k = len(rows)
    out = BlendRows(k, rows.n_links, lam)
    lo, hi = py_min(m_circle, m_parabola), py_max(m_circle, m_parabola)
    m = m_parabola - exact().pow(lam, 1.5) * (m_parabola - m_circle)
    guesses = [np.zeros(k) for _ in range(rows.n_links)]
    t_tip, valid = np.full(k, np.nan), np.zeros(k, dtype=bool)
    # The last walk's mid-height, validity and slopes, as the scalar loop's ``last`` (a valid
    # walk here is never cut short: such a row is odd).
    walked, was_valid = np.zeros(k), np.zeros(k, dtype=bool)
    before = [np.zeros(k) for _ in range(rows.n_links + 1)]
    live = np.arange(k)
    with np.errstate(divide="ignore", invalid="ignore"):
        while live.size:
            live = live[out.count[live] < max_iter]  # the loop's own condition
            if not live.size:
                break
            out.count[live] += 1
            walk = _walk(rows, live, m, lam, guesses, out)
            t_tip[live], valid[live] = walk.t_tip, walk.valid
            out.odd[live] |= walk.odd
            f = np.where(walk.t_tip == np.inf, 1.0, walk.t_tip - 1.0)
            found = (f == 0.0) & walk.valid
            ml, low, high = m[live], lo[live], hi[live]
            gap = np.where(was_valid[live] & walk.valid, np.abs(ml - walked[live]), 0.0)
            low, high = np.where(f > 0.0, ml, low), np.where(f > 0.0, high, ml)
            new = np.where(walk.valid & (walk.slope < 0.0), ml - f / walk.slope, np.nan)
            newton = (low < new) & (new < high)
            new = np.where(newton, new, 0.5 * (low + high))
            step = np.abs(new - ml)
            small = (step <= _TOL * ml) | (high - low <= _TOL * high)
            lo[live], hi[live] = low, high
            going = ~(found | small | walk.odd)
            carry = going & newton
            if carry.any():
                last = [b[live] for b in before]
                carry &= last_step_rows(step, new, gap, walk.slopes, last)
                _carry(out, live, carry, walk, new - ml)
                t_tip[live[carry]] = out.ts[-1][live[carry]]
                going &= ~carry
            walked[live], was_valid[live] = ml, walk.valid
            for full, part in zip(before, walk.slopes, strict=True):
                full[live] = part
            m[live[going | carry]] = new[going | carry]
            live = live[going]
    out.m = m
    out.ok = ~out.odd & valid & (np.abs(t_tip - 1.0) <= 1e-12)
    return out


def _carry(out: BlendRows, live: np.ndarray, carry: np.ndarray, walk: _Walked, dm) -> None:
    """The walk's joints carried by ``dm`` along their slopes where ``carry`` (``carried``)."""
    where, dm = live[carry], dm[carry]
    for full, t, slope in zip(out.ts, walk.ts, walk.slopes, strict=True):
        full[where] = t[carry] + slope[carry] * dm


def blend_pose(rows: Rows, side: np.ndarray, blend: BlendRows) -> tuple[np.ndarray, np.ndarray]:
    """Joints (k, m, 2) and control points (k, 3, 2; NaN where none) of each row's blend."""
    dist = rows.dist
    qx, qy, w = blend_conic(blend.m, dist, blend.lam)
    joints = np.empty((len(rows), len(blend.ts), 2))
    for j, t in enumerate(blend.ts):
        x, y = world(rows, side, *conic_point(qx, qy, w, dist, t))
        joints[:, j, 0], joints[:, j, 1] = x, y
    joints[:, 0, 0], joints[:, 0, 1] = rows.ox, rows.oy  # the base is fixed exactly
    control = np.full((len(rows), 3, 2), np.nan)
    has = np.abs(w) > 1e-9
    with np.errstate(divide="ignore", invalid="ignore"):
        local = ((0.0 * dist, 0.0 * dist), (qx / w, qy / w), (dist, 0.0 * dist))
    for j, (x, y) in enumerate(local):
        cx, cy = world(rows, side, x, y)
        control[has, j, 0], control[has, j, 1] = cx[has], cy[has]
    return joints, control
