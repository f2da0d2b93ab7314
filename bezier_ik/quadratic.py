"""The paper's curve, made exact: P1's height solved so that the chain's chord walk ends on P2.

Joints are placed by walking the chain along the parabola (:mod:`bezier_ik.parabola`), each at
the first crossing of the curve with a circle of link-length radius; P1's height is found by
safeguarded Newton on the tip's curve parameter, its derivative coming out of the same walk.
See :mod:`bezier_ik.bezier` for why the walk's validity test keeps the residual continuous.
Each walk after a valid one starts from that walk's steps moved along their slopes, and a
search whose last Newton step lands within rounding carries the last walk's joints there
instead of walking again (:mod:`bezier_ik.carry`).
"""

from __future__ import annotations

import math
from typing import Any

from .carry import carried, last_step, predicted, predicts
from .frame import EPS as _EPS
from .frame import Candidate, Frame, control_polygon, frame
from .parabola import (
    chord_walk,
    finish_steps,
    first_crossing_walk,
    height_for_length,
    parabola_margin,
    valid_height_interval,
)
from .problem import Problem

__all__ = ["quadratic_candidate"]


_DETOURS = 4
"""Invalid walks a robust search steps over (by the first-crossing walk's sign) before it gives
up: a valid root beyond them is found, a jump of the first crossings is not chased down."""


class _Walks:
    """The residual ``t_tip(h) - 1`` of the parabola walks at P1 ``(px, h)``, counted.

    ``robust``: an invalid walk is redone with every joint at its first crossing
    (:func:`bezier_ik.parabola.first_crossing_walk`), so that its sign still tells the side of
    the root.
    """

    def __init__(self, px: float, dist: float, lengths: list[float], guesses: list[float]):
        self.px, self.dist, self.lengths, self.guesses = px, dist, lengths, guesses
        self.count = 0
        self.height: float | None = None  # the last valid walk: its height and joint parameters
        self.ts: list[float] = []
        self.taus: list[float] = []  # the last valid walk's d t / d h at each joint
        self.valid = False  # whether the last walk was valid
        # The walk before the last valid one, where that was valid too: the gap in height
        # between them (0 where it was not) and its slopes, which measure the joints' t''.
        self.gap, self.before = 0.0, []
        # An invalid walk stops at its first invalid crossing (its residual is not used); the
        # rest of its steps, the next walk's guesses, are placed only if a next walk comes.
        self.unfinished: tuple[float, list[float]] | None = None

    def __call__(self, h: float) -> tuple[float, float, bool]:
        """``(t_tip - 1, d t_tip / dh, valid)`` at height ``h`` (only ``valid`` if not valid)."""
        self.count += 1
        if self.unfinished is not None:
            self._finish()
        elif self.valid and predicts(h - self.height, h):  # moved to h along their slopes
            self.guesses = predicted(self.guesses, self.taus, h - self.height)
        taus: list[float] = []
        t_tip, dt, ok, ts = chord_walk(
            self.px, h, self.dist, self.lengths, self.guesses, stop_invalid=True, taus=taus
        )
        if ok:
            self.gap = abs(h - self.height) if self.valid else 0.0
            self.height, self.ts, self.before, self.taus = h, ts, self.taus, taus
        else:
            self.unfinished = h, ts
        self.valid = ok
        return t_tip - 1.0, dt, ok

    def carry(self, h: float) -> None:
        """Move the last valid walk's joints to the height ``h`` along their derivatives."""
        self.ts = carried(self.ts, self.taus, h - self.height)
        self.height = h

    def steps(self) -> list[float]:
        """Every link's step of the last walk (the guesses a next walk would start from)."""
        self._finish()
        return self.guesses

    def _finish(self) -> None:
        """Place the links an invalid walk left, so that ``guesses`` holds all its steps."""
        if self.unfinished is not None:
            h, ts = self.unfinished
            finish_steps(self.px, h, self.dist, self.lengths, self.guesses, ts)
            self.unfinished = None

    def first_crossings(self, h: float) -> float:
        """``t_tip - 1`` of the walk that puts every joint at its first crossing.

        Only its sign is used: the walk stops once its parameter is past 1, so a positive
        value may be short of the tip's.
        """
        self.count += 1
        return first_crossing_walk(self.px, h, self.dist, self.lengths, stop_past=1.0) - 1.0


def _search_bounds(
    problem: Problem, dist: float, along: float, h_bounds: tuple[float, float] | None
) -> tuple[float, float] | None:
    """The interval ``(lo, cap)`` of P1 heights to search [link units], or ``None``."""
    if dist <= 1e-9 * problem.total:
        return None
    interval = valid_height_interval(along)
    if interval is None:
        return None
    lo = interval[0] * dist
    # At h = 2L the parabola is longer than 2L: a valid walk ends before the target.
    cap = 2.0 * problem.total
    if h_bounds is not None:
        lo, cap = max(lo, h_bounds[0] * dist), min(cap, h_bounds[1] * dist)
        if lo >= cap:
            return None
    return lo, cap


def _start_height(lo: float, cap: float, guess: float) -> float:
    """Newton's first height: ``guess`` clamped into ``[lo, cap]``, the middle if at ``lo``.

    ``guess`` is the warm prediction, else where the parabola's arc length is the chain's.
    """
    h = min(max(guess, lo), cap)
    return lo + 0.5 * (cap - lo) if h <= lo else h


def _solve_height(
    walks: _Walks, lo: float, cap: float, h: float, max_iter: int, robust: bool
) -> tuple[float, bool]:
    """Safeguarded Newton on ``t_tip(h) - 1`` in ``(lo, cap)``: ``(h, converged)``.

    An invalid walk ends the search (the residual is continuous only on valid walks), unless
    ``robust``: then the first-crossing walk's sign moves the bracket and the step bisects.
    """
    hi = math.inf
    detours = _DETOURS if robust else 0
    while walks.count < max_iter:
        f, df, ok = walks(h)
        if not ok:
            if detours == 0:
                return h, False  # outside the continuous region: leave this family
            detours -= 1
            f, df = walks.first_crossings(h), math.nan
            if f > 0.0:
                return h, False  # the root, if any, lies past invalid walks (an island)
        if f == 0.0:
            return h, ok
        if f > 0.0:
            lo = h
        else:
            hi = h
        new = h - f / df if df < 0.0 else math.nan
        newton = lo < new < min(hi, cap)  # only after a valid walk: df is NaN after others
        if not newton:
            if hi < math.inf:
                new = 0.5 * (lo + hi)
            elif h >= cap:
                return h, False  # still too short at the cap
            else:
                new = min(2.0 * h, cap)
        step = abs(new - h)
        if step <= 4.0 * _EPS * abs(new) or (hi < math.inf and hi - lo <= 4.0 * _EPS * hi):
            # A collapsed bracket with a large residual is a jump, not a root.
            return h, ok and abs(f) <= 1e-12
        if newton and last_step(step, new, walks.gap, walks.taus, walks.before):
            walks.carry(new)
            return new, True
        h = new
    return h, False


def quadratic_candidate(
    problem: Problem,
    side: int,
    along: float,
    max_iter: int,
    h_bounds: tuple[float, float] | None = None,
    warm: dict[str, Any] | None = None,
    *,
    robust: bool = False,
) -> Candidate:
    """Exact pose on the paper's quadratic Bezier with P1 at ``along * D`` on the line.

    P1's height ``h`` is found by safeguarded Newton on ``t_tip(h) - 1``, started where the
    parabola's arc length equals the chain's length (the chord sum is a little shorter, so the
    root lies just above). Every evaluation checks that each crossing is the first one on a
    strictly increasing stretch of distance (see module doc); an invalid walk ends the search
    in this family, so that the residual is continuous wherever the search has been.

    Without a warm start, a chain at least as long as the parabola at the cap is refused
    before any walk (no evaluation spent): the arc length grows with the height, so no
    parabola searched is longer than the chain, and a walk's chords, each shorter than its
    arc, end past ``t = 1`` at every height. The residual is positive everywhere, so the search
    would end at the cap, the curve still too short, after one walk (two if it is invalid).

    Args:
        problem: The problem.
        side: +1 to bend left of base->target, -1 right.
        along: P1's position along the base->target line, as a fraction of ``D``.
        max_iter: Residual-evaluation budget.
        h_bounds: Optional interval of P1 heights ``h / D`` to search within (obstacle search).
        warm: Optional state shared by a sequence of nearby solves (the obstacle search): the
            last solution's P1 height and chord steps start the next solve.
        robust: Step over invalid walks by the first-crossing walk's sign instead of giving up
            (the continuous default pose: the sign changes once along ``h``, see
            :mod:`bezier_ik.bezier`), so that a valid solution beyond them is found too.

    Returns:
        The candidate; ``info["margin"]`` is its walk's margin
        (:func:`~bezier_ik.parabola.parabola_margin`).
    """
    fr = frame(problem, side)
    dist = fr.dist
    bounds = _search_bounds(problem, dist, along, h_bounds)
    if bounds is None:
        return Candidate(None, "quadratic")
    lo, cap = bounds
    px = along * dist
    if warm:
        guess = warm["next"]
    else:
        guess, short = height_for_length(px, dist, problem.total, cap)
        if short:
            return Candidate(None, "quadratic")  # longer than every parabola searched
    walks = _Walks(px, dist, problem.lengths_list, list(warm["steps"]) if warm else [])
    if not walks.guesses:
        walks.guesses = [0.0] * problem.n_links
    if lo > 0.0 or not 0.0 <= along <= 0.5:
        f_lo, _, ok_lo = walks(lo)
        if not (ok_lo and f_lo > 0.0):
            return Candidate(None, "quadratic", evaluations=walks.count)
    # else: at h = 0 the curve is the segment itself, traversed forward: the chain, longer
    # than D, walks past the target, so t_tip - 1 > 0 there.
    h = _start_height(lo, cap, guess)
    h, converged = _solve_height(walks, lo, cap, h, max_iter, robust)
    if not converged:
        return Candidate(None, "quadratic", evaluations=walks.count, converged=False)
    if walks.height != h and not walks(h)[2]:
        return Candidate(None, "quadratic", evaluations=walks.count, converged=False)
    if warm is not None:
        # Predict the next solve's height from the last two (the search moves P1 steadily).
        previous = warm.get("height")
        warm["next"] = 2.0 * h - previous if previous is not None else h
        warm["height"], warm["steps"] = h, list(walks.steps())
    return _quadratic_pose(problem, fr, px, h, walks.ts, walks.count, along, side)


def _quadratic_pose(
    problem: Problem,
    fr: Frame,
    px: float,
    py: float,
    ts: list[float],
    count: int,
    along: float,
    side: int,
) -> Candidate:
    """The candidate for the walk ``ts`` on the parabola with P1 at local ``(px, py)``."""
    dist = fr.dist
    joints = fr.points((2 * t * (1 - t) * px + t * t * dist, 2 * t * (1 - t) * py) for t in ts)
    info = {
        "p1_along": along,
        "p1_height": py,
        "side": side,
        "margin": parabola_margin(px, py, dist, ts),
    }
    control = control_polygon(problem, fr, px, py)
    return Candidate(joints, "quadratic", control, 1.0, count, True, info)
