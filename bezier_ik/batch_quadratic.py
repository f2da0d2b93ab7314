"""The paper's curve over many rows: P1's height by the safeguarded Newton of ``quadratic``.

:func:`quadratic_rows` is :func:`bezier_ik.quadratic.quadratic_candidate` for the continuous
default pose (P1 centred, heights up to ``3 D``, stepping over up to four invalid walks), row
by row in numpy: the start height, every Newton or bisection step, every walk (valid or not,
then the first-crossing walk that tells the side of the root) and every stopping rule are the
scalar function's, so each row ends at the same height after the same residual evaluations;
so are each walk's start (the last valid walk's steps moved along their slopes) and the last
Newton step carried instead of walked (:mod:`bezier_ik.carry`).
Rows leave the working set as they stop; a row whose chain is at least as long as the
parabola at the cap is refused before any walk, as there.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .batch_frame import Rows
from .batch_parabola import chord_walk, first_crossing_walk, height_for_length, parabola_margin
from .batch_rows import Working, py_max, py_min
from .blend import TALL_FULL
from .carry import last_step_rows, predicted_rows
from .frame import EPS
from .quadratic import _DETOURS

__all__ = ["Quadratic", "quadratic_rows"]

_TOL = 4.0 * EPS


@dataclass
class Quadratic:
    """The parabola's solve for each row (arrays (k,)).

    Attributes:
        ok: Whether the family holds the row's chain (converged on a valid walk).
        height: P1's height ``h`` [link units] (meaningful where ``ok``).
        ts: Curve parameters of the joints, one array per joint (where ``ok``).
        count: Residual evaluations spent (every row).
        margin: The walk's margin (where ``ok``; NaN elsewhere).
    """

    ok: np.ndarray
    height: np.ndarray
    ts: list[np.ndarray]
    count: np.ndarray
    margin: np.ndarray


def _bounds(rows: Rows) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``_search_bounds`` for P1 centred with ``h <= 3 D``: usable rows, ``lo``, ``cap``."""
    dist = rows.dist
    lo = py_max(0.0, 0.0 * dist)  # valid_height_interval(0.5) starts at 0
    cap = py_min(2.0 * rows.total, 2.0 * TALL_FULL * dist)
    usable = ~(dist <= 1e-9 * rows.total) & ~(lo >= cap)
    return usable, lo, cap


class _Search:
    """``_solve_height`` (robust) over rows: each row's height, verdict, count and last ts."""

    def __init__(self, rows: Rows, lo: np.ndarray, cap: np.ndarray, h: np.ndarray) -> None:
        k = len(rows)
        self.height, self.converged = h.copy(), np.zeros(k, dtype=bool)
        self.count = np.zeros(k, dtype=np.int64)
        self.ts = [np.zeros(k) for _ in range(rows.n_links + 1)]
        self.w = Working(np.arange(k), h=h.copy(), lo=lo.copy(), hi=np.full(k, np.inf),
                         cap=cap.copy(), px=0.5 * rows.dist, dist=rows.dist.copy(),
                         detours=np.full(k, _DETOURS), count=np.zeros(k, dtype=np.int64),
                         guesses=[0.0] * rows.n_links, lengths=list(rows.lengths),
                         taus=[0.0] * (rows.n_links + 1), valid=np.zeros(k, dtype=bool),
                         walked=np.zeros(k))  # fmt: skip
        self.stopped = np.zeros(k, dtype=bool)

    def stop(self, mask: np.ndarray, converged: Any, heights: np.ndarray | None = None) -> None:
        """Rows of the working set that return ``(h, converged)`` now.

        ``heights`` (one per row of the working set), if given, are returned instead of ``h``.
        """
        mask = mask & ~self.stopped
        if mask.any():
            v, where = self.w.values, self.w.index[mask]
            self.height[where] = (v["h"] if heights is None else heights)[mask]
            self.converged[where] = np.broadcast_to(converged, mask.shape)[mask]
            self.count[where] = v["count"][mask]
            self.stopped |= mask

    def run(self, max_iter: int) -> None:
        """Iterate until every row has returned."""
        w = self.w
        while len(w):
            self.stopped = np.zeros(len(w), dtype=bool)
            self.stop(w.values["count"] >= max_iter, False)  # the loop's own condition
            w.keep(~self.stopped)
            if not len(w):
                return
            self.stopped = np.zeros(len(w), dtype=bool)
            f, df, ok = self._walk()
            self._step(f, df, ok)
            w.keep(~self.stopped)

    def _walk(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The walk at each row's ``h`` (and the first-crossing walk where it is invalid)."""
        w = self.w
        v = w.values
        dh = v["h"] - v["walked"]  # from the last walk; its steps moved along their slopes
        v["guesses"] = predicted_rows(v["guesses"], v["taus"], dh, v["h"], v["valid"])
        taus: list[np.ndarray] = []
        t_tip, df, ok, walk_ts = chord_walk(
            v["px"], v["h"], v["dist"], v["lengths"], v["guesses"], taus
        )
        # The walk before: its slopes are read only where it and this one are valid (``gap``
        # nonzero), and then they are the scalar's ``before``.
        v["gap"] = np.where(v["valid"] & ok, np.abs(dh), 0.0)
        v["before"], v["taus"], self.walk_ts = v["taus"], taus, walk_ts
        v["valid"], v["walked"] = ok, v["h"]
        v["count"] = v["count"] + 1
        for j, t in enumerate(walk_ts):
            self.ts[j][w.index[ok]] = t[ok]
        f = t_tip - 1.0
        bad = ~ok
        self.stop(bad & (v["detours"] == 0), False)  # outside the continuous region
        retry = bad & (v["detours"] > 0)
        if retry.any():
            pick = np.flatnonzero(retry)
            lengths = [d if isinstance(d, float) else d[pick] for d in v["lengths"]]
            crossed = first_crossing_walk(v["px"][pick], v["h"][pick], v["dist"][pick], lengths)
            f[pick] = crossed - 1.0
            df = np.where(retry, np.nan, df)
            v["detours"] = v["detours"] - retry
            v["count"] = v["count"] + retry
            self.stop(retry & (f > 0.0), False)  # the root, if any, lies past invalid walks
        return f, df, ok

    def _step(self, f: np.ndarray, df: np.ndarray, ok: np.ndarray) -> None:
        """Move the bracket, then Newton, bisection or doubling; stop where the loop returns."""
        v = self.w.values
        h, lo, hi, cap = v["h"], v["lo"], v["hi"], v["cap"]
        self.stop(f == 0.0, ok)
        pos = f > 0.0
        lo = np.where(pos, h, lo)
        hi = np.where(pos, hi, h)
        with np.errstate(divide="ignore", invalid="ignore"):
            new = np.where(df < 0.0, h - f / df, np.nan)
        outside = ~((lo < new) & (new < py_min(hi, cap)))
        bounded = hi < np.inf
        self.stop(outside & ~bounded & (h >= cap), False)  # still too short at the cap
        new = np.where(outside, np.where(bounded, 0.5 * (lo + hi), py_min(2.0 * h, cap)), new)
        step = np.abs(new - h)
        small = (step <= _TOL * np.abs(new)) | (bounded & (hi - lo <= _TOL * hi))
        # A collapsed bracket with a large residual is a jump, not a root.
        self.stop(small, ok & (np.abs(f) <= 1e-12))
        self._last_step(~outside, step, new)
        self.w.set(h=new, lo=lo, hi=hi)

    def _last_step(self, newton: np.ndarray, step: np.ndarray, new: np.ndarray) -> None:
        """Stop the rows whose Newton step ends the search without a walk, at the new height.

        :func:`bezier_ik.carry.last_step` over rows (the same floats): the last walk's joints
        carried to ``new`` along their derivatives.
        """
        v = self.w.values
        pick = np.flatnonzero(newton & ~self.stopped & (v["gap"] != 0.0))
        if not pick.size:
            return
        heights = new  # every row's, for stop()
        step, new, h = step[pick], new[pick], v["h"][pick]
        taus = [tau[pick] for tau in v["taus"]]
        done = last_step_rows(step, new, v["gap"][pick], taus, [b[pick] for b in v["before"]])
        pick, dh = pick[done], (new - h)[done]
        if not pick.size:
            return
        where = self.w.index[pick]
        for j, (t, tau) in enumerate(zip(self.walk_ts, taus, strict=True)):
            self.ts[j][where] = t[pick] + tau[done] * dh
        carried = np.zeros(len(newton), dtype=bool)
        carried[pick] = True
        self.stop(carried, True, heights)


def quadratic_rows(rows: Rows, max_iter: int) -> Quadratic:
    """The continuous default's parabola for every row (see the module doc)."""
    k = len(rows)
    usable, lo, cap = _bounds(rows)
    height = np.full(k, np.nan)
    ok = np.zeros(k, dtype=bool)
    count = np.zeros(k, dtype=np.int64)
    ts = [np.full(k, np.nan) for _ in range(rows.n_links + 1)]
    margin = np.full(k, np.nan)
    pick = np.flatnonzero(usable)
    if pick.size:
        sub = rows.take(pick)
        guess, short = height_for_length(0.5 * sub.dist, sub.dist, sub.total, cap[pick])
        if short.any():  # longer than every parabola searched: refused before any walk
            keep = np.flatnonzero(~short)
            pick, sub, guess = pick[keep], sub.take(keep), guess[keep]
    if pick.size:
        h = py_min(py_max(guess, lo[pick]), cap[pick])
        h = np.where(h <= lo[pick], lo[pick] + 0.5 * (cap[pick] - lo[pick]), h)
        search = _Search(sub, lo[pick], cap[pick], h)
        search.run(max_iter)
        height[pick], ok[pick], count[pick] = search.height, search.converged, search.count
        for j, t in enumerate(search.ts):
            ts[j][pick] = t
        good = pick[search.converged]
        if good.size:
            margin[good] = parabola_margin(
                0.5 * rows.dist[good], height[good], rows.dist[good], [t[good] for t in ts]
            )
    return Quadratic(ok, height, ts, count, margin)
