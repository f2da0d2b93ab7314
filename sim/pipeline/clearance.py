"""Clearance of arm configurations, and certificates that straight joint-space segments keep it.

**The certificate.** Every point of a link beyond joint ``i`` lies within ``R_i`` (the length
of the chain beyond it) of that joint, so along a straight joint-space segment from ``a`` to
``b`` no point of the arm moves farther than ``D = sum_i R_i |b_i - a_i|`` per unit of the
segment parameter: every gap to an obstacle or the floor changes by at most ``D``. So does a
gap between links ``i < j``: distances do not change under a rigid motion, and in link ``i``'s
own frame only joints ``i+1 .. j`` move link ``j``, each point of it by at most
``sum_{k=i+1..j} R_k |b_k - a_k| <= D``. The clearance (the smallest gap) is therefore
``D``-Lipschitz, and with clearances ``c0`` and ``c1`` at the ends of a sub-interval of length
``h`` the clearance inside it is at least ``(c0 + c1 - D h) / 2``.
:meth:`PathChecker.certify` halves every sub-interval whose bound is below the margin until
all bounds hold (certified) or a sample falls below it (not). Joint limits are a box, so a
segment whose ends lie within them does too.

The clearance is the solver library's exact capsule geometry (obstacles, the floor, and the
arm's own non-adjacent links), computed here in Python floats for one configuration (what
certify and the search ask for; no numpy call per configuration) and in numpy for batches
(the sampled estimates); the float path skips pairs that a cheap lower bound rules out.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from bezier_ik.obstacles import Capsule, Floor, Obstacle

from .gaps import point_to_segment, segment_distances, segment_to_segment

__all__ = ["PathChecker"]

_MEMO_SIZE = 100_000
"""Remembered configurations at most (the memo starts over when full)."""
_SCALAR_BATCH = 16
"""Batches up to this size are evaluated in Python floats, larger ones in numpy."""


class PathChecker:
    """Clearance of arm configurations and certificates of straight joint-space segments.

    Args:
        lengths: Link lengths (n,) [link units].
        base: Base position (2,) [link units].
        obstacles: Obstacles (capsules and the floor) in the paper plane.
        link_radius: Link capsule radius [link units].
        limits: Joint limits (n, 2) [rad], or ``None``.
        resolution: Spacing of the samples that estimate (not certify) a segment's clearance
            [rad].

    Attributes:
        checks: Clearance evaluations so far (one per configuration).
        reach: The chain's length beyond each joint (n,) [link units], ``R_i`` of the module
            doc: no point of the arm moves farther than it per radian of that joint.
        reach_list: :attr:`reach` as Python floats.
    """

    def __init__(
        self,
        lengths: npt.ArrayLike,
        base: npt.ArrayLike,
        obstacles: Sequence[Obstacle],
        link_radius: float,
        limits: np.ndarray | None = None,
        resolution: float = 0.02,
    ) -> None:
        self.lengths = np.asarray(lengths, dtype=float)
        self.base = np.asarray(base, dtype=float)
        self.link_radius = float(link_radius)
        self.limits = None if limits is None else np.asarray(limits, dtype=float)
        self.resolution = float(resolution)
        capsules = [o for o in obstacles if isinstance(o, Capsule)]
        floors = [o.height for o in obstacles if isinstance(o, Floor)]
        self._a = np.array([c.a for c in capsules]).reshape(-1, 2)
        self._b = np.array([c.b for c in capsules]).reshape(-1, 2)
        self._reach_obstacle = np.array([c.radius for c in capsules]) + self.link_radius
        self._floor = max(floors) if floors else None
        n = len(self.lengths)
        # Non-adjacent link pairs (adjacent links share a joint and always touch).
        pairs = [(i, j) for i in range(n) for j in range(i + 2, n)]
        self._first = np.array([i for i, _ in pairs], dtype=int)
        self._second = np.array([j for _, j in pairs], dtype=int)
        # R_i: the chain's length beyond joint i bounds how far joint i moves any point.
        self.reach = np.cumsum(self.lengths[::-1])[::-1].copy()
        self.reach_list = self.reach.tolist()
        self.checks = 0
        # Clearances of configurations certify met as a segment's end, or keeps() evaluated:
        # a search certifies many edges between the same few nodes.
        self._memo: dict[tuple[float, ...], float] = {}
        # A few configurations at a time (the search's usual batch) cost less in Python floats
        # than numpy's per-call overhead; both compute the same gaps.
        self._lengths = self.lengths.tolist()
        self._halves = (0.5 * self.lengths).tolist()
        self._base = tuple(self.base.tolist())
        # Per capsule: its ends, radius plus the link's, centre, half length, and per link the
        # slack of the midpoint bound (half lengths and radii, plus 1e-12 so that the bound's
        # own rounding never hides the smallest gap).
        self._capsules = []
        for c in capsules:
            reach = float(c.radius) + self.link_radius
            half = 0.5 * float(np.hypot(*(c.b - c.a)))
            slacks = tuple(h + half + reach + 1e-12 for h in self._halves)
            self._capsules.append(
                (*c.a.tolist(), *c.b.tolist(), reach, *(0.5 * (c.a + c.b)).tolist(), half, slacks)
            )
        self._self_pairs = [
            (i, j, self._halves[i] + self._halves[j] + 2.0 * self.link_radius + 1e-12)
            for i, j in pairs
        ]
        self._bounds = None if self.limits is None else self.limits.tolist()
        self._pair_slack = np.array([slack for *_, slack in self._self_pairs])

    def _one(self, angles: list[float]) -> float:
        """Smallest gap of one configuration, in Python floats (see :meth:`clearances`).

        The same exact gaps as the numpy path; a pair is measured only when a cheap lower
        bound (the distance of the two pieces' midpoints less their half lengths, every point
        of a segment lying within half its length of its midpoint) does not already rule out
        that it is the smallest.
        """
        if self._bounds is not None:
            for angle, (low, high) in zip(angles, self._bounds, strict=True):
                if not low <= angle <= high:
                    return -math.inf
        x, y = self._base
        heading = math.pi / 2
        xs, ys, mx, my = [x], [y], [], []
        cos, sin = math.cos, math.sin
        for angle, length in zip(angles, self._lengths, strict=True):
            heading += angle
            x0, y0 = x, y
            x += length * cos(heading)
            y += length * sin(heading)
            xs.append(x)
            ys.append(y)
            mx.append(0.5 * (x0 + x))
            my.append(0.5 * (y0 + y))
        best = math.inf
        if self._floor is not None:
            # The base stands on the floor; every other joint must stay above it.
            best = min(ys[1:]) - self.link_radius - self._floor
        hypot = math.hypot
        for ax, ay, bx, by, reach, cx, cy, half, slacks in self._capsules:
            for k, slack in enumerate(slacks):
                if hypot(mx[k] - cx, my[k] - cy) - slack >= best:
                    continue
                if half == 0.0:  # a disc
                    gap = point_to_segment(cx, cy, xs[k], ys[k], xs[k + 1], ys[k + 1]) - reach
                else:
                    gap = segment_to_segment(
                        xs[k], ys[k], xs[k + 1], ys[k + 1], ax, ay, bx, by
                    ) - reach
                if gap < best:  # noqa: PLR1730 (a comparison, not a min() call: hot path)
                    best = gap
        two_radii = 2.0 * self.link_radius
        for i, j, slack in self._self_pairs:
            if hypot(mx[i] - mx[j], my[i] - my[j]) - slack >= best:
                continue
            gap = segment_to_segment(
                xs[i], ys[i], xs[i + 1], ys[i + 1], xs[j], ys[j], xs[j + 1], ys[j + 1]
            )
            if gap - two_radii < best:  # noqa: PLR1730
                best = gap - two_radii
        return best

    def positions(self, angles: npt.ArrayLike) -> np.ndarray:
        """Joint positions (..., n+1, 2) of angles (..., n) [rad] by forward kinematics.

        The convention of :func:`sim.pipeline.setpoints.joint_positions`: all zero is straight
        up, counter-clockwise positive, each angle relative to the previous link.
        """
        q = np.asarray(angles, dtype=float)
        heading = math.pi / 2 + np.cumsum(q, axis=-1)
        steps = self.lengths[:, None] * np.stack([np.cos(heading), np.sin(heading)], axis=-1)
        points = self.base + np.cumsum(steps, axis=-2)
        start = np.broadcast_to(self.base, (*q.shape[:-1], 1, 2))
        return np.concatenate([start, points], axis=-2)

    def clearances(self, angles: npt.ArrayLike) -> np.ndarray:
        """Smallest gap of each configuration (S, n) to obstacles, floor and itself (S,).

        ``-inf`` for configurations outside the joint limits.
        """
        q = np.atleast_2d(np.asarray(angles, dtype=float))
        self.checks += len(q)
        if len(q) <= _SCALAR_BATCH:
            return np.array([self._one(row) for row in q.tolist()])
        joints = self.positions(q)
        p, r = joints[:, :-1], joints[:, 1:]
        gap = np.full(len(q), math.inf)
        if self._floor is not None:
            # The base stands on the floor; every other joint must stay above it.
            gap = joints[:, 1:, 1].min(axis=1) - self.link_radius - self._floor
        if len(self._a):
            d = segment_distances(p[:, :, None], r[:, :, None], self._a, self._b)
            gap = np.minimum(gap, (d - self._reach_obstacle).min(axis=(1, 2)))
        if len(self._first):
            i, j = self._first, self._second
            d = segment_distances(p[:, i], r[:, i], p[:, j], r[:, j])
            gap = np.minimum(gap, d.min(axis=1) - 2.0 * self.link_radius)
        return self._limit(q, gap)

    def smallest(self, angles: np.ndarray) -> float:
        """``clearances(angles).min()`` of configurations (S, n), the same float, cheaper.

        The floor's gap is cheap; a pair of the arm's own links is measured only where the
        lower bound of :meth:`_one` (midpoint distance less half lengths, radii and 1e-12)
        falls below the smallest floor gap of all the configurations, which the smallest
        clearance cannot exceed. The gaps measured are those :meth:`clearances` measures, and
        rounding is monotone, so the minimum is the same float. Obstacles make every
        configuration dear: then (and without a floor) it is :meth:`clearances`.
        """
        q = np.atleast_2d(np.asarray(angles, dtype=float))
        if len(self._a) or self._floor is None or len(q) <= _SCALAR_BATCH:
            return float(self.clearances(q).min())
        self.checks += len(q)
        if self.limits is not None:
            low, high = self.limits.T
            if np.any((q < low) | (q > high)):
                return -math.inf
        joints = self.positions(q)
        # min(y - r - f) is (min y) - r - f: each subtraction rounds monotonically.
        best = float(joints[:, 1:, 1].min()) - self.link_radius - self._floor
        if not len(self._first):
            return best
        p, r = joints[:, :-1], joints[:, 1:]
        mid = p + r
        mid *= 0.5
        i, j = self._first, self._second
        apart = mid[:, i] - mid[:, j]  # (S, pairs, 2)
        bound = np.hypot(apart[..., 0], apart[..., 1]) - self._pair_slack
        rows, pairs = np.nonzero(bound < best)
        if len(rows):
            i, j = i[pairs], j[pairs]
            d = segment_distances(p[rows, i], r[rows, i], p[rows, j], r[rows, j])
            best = min(best, float(d.min()) - 2.0 * self.link_radius)
        return best

    def _limit(self, q: np.ndarray, gap: np.ndarray) -> np.ndarray:
        if self.limits is not None:
            low, high = self.limits.T
            gap[np.any((q < low) | (q > high), axis=1)] = -math.inf
        return gap

    def clearance(self, angles: npt.ArrayLike) -> float:
        """Smallest gap of one configuration (n,) [link units]; ``-inf`` outside the limits."""
        row = angles if isinstance(angles, list) else np.asarray(angles, dtype=float).tolist()
        return self._remembered(row, math.inf)

    def certify(
        self, a: npt.ArrayLike, b: npt.ArrayLike, floor: float, budget: int | None = None
    ) -> bool:
        """Whether every configuration on the straight segment a->b keeps ``floor`` [link units].

        Sound (module doc): True only when the Lipschitz bound proves it; False when a sample
        falls below ``floor``, when sub-intervals shrink below 1e-9 without a proof, or when
        :attr:`checks` would pass ``budget``.

        Configurations are evaluated one at a time, in Python floats, and the search stops at
        the first one below ``floor``: the ends, then the midpoint of the sub-interval with the
        lowest bound, until the lowest bound keeps ``floor``. Every sub-interval whose bound is
        below ``floor`` is halved whatever the order, so a segment that certifies costs what
        halving them all level by level costs; one that does not is refuted sooner, at its
        weakest place.
        """
        a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        start, step = a.tolist(), (b - a).tolist()
        lipschitz = float(self.reach @ np.abs(b - a))  # D of the module doc
        limit = math.inf if budget is None else budget
        c0 = self._remembered(start, limit)
        if c0 < floor:
            return False
        c1 = self._remembered(b.tolist(), limit)
        if c1 < floor:
            return False

        # Open sub-intervals only, as (lower bound on the clearance, lo, hi, c_lo, c_hi): one
        # whose bound keeps the floor is never halved, so it is not kept.
        bound = 0.5 * (c0 + c1 - lipschitz)
        heap = [(bound, 0.0, 1.0, c0, c1)] if bound < floor else []
        push, pop, memo = heapq.heappush, heapq.heappop, self._memo
        while heap:
            _, lo, hi, c_lo, c_hi = pop(heap)
            if hi - lo < 1e-9 or self.checks + 1 > limit:
                return False
            mid = 0.5 * (lo + hi)
            row = [x + mid * d for x, d in zip(start, step, strict=True)]
            c_mid = memo.get(tuple(row))  # a sample the search's probe of the edge took
            if c_mid is None:
                self.checks += 1
                c_mid = self._one(row)
            if c_mid < floor:
                return False
            bound = 0.5 * (c_lo + c_mid - lipschitz * (mid - lo))
            if bound < floor:
                push(heap, (bound, lo, mid, c_lo, c_mid))
            bound = 0.5 * (c_mid + c_hi - lipschitz * (hi - mid))
            if bound < floor:
                push(heap, (bound, mid, hi, c_mid, c_hi))
        return True

    def _remembered(self, angles: list[float], limit: float) -> float:
        """The clearance of one configuration, evaluated once; ``-inf`` past the budget."""
        key = tuple(angles)
        gap = self._memo.get(key)
        if gap is None:
            if self.checks + 1 > limit:
                return -math.inf
            if len(self._memo) >= _MEMO_SIZE:
                self._memo.clear()
            self.checks += 1
            gap = self._memo[key] = self._one(angles)
        return gap

    def keeps(self, angles: Sequence[npt.ArrayLike], floor: float) -> bool:
        """Whether every configuration (n,) keeps ``floor`` [link units].

        Evaluated in order, one at a time, up to the first that does not; each is remembered
        as a possible end of a segment to :meth:`certify` later.
        """
        for q in angles:
            row = q if isinstance(q, list) else np.asarray(q, dtype=float).tolist()
            if self._remembered(row, math.inf) < floor:
                return False
        return True

    def sampled(self, a: np.ndarray, b: np.ndarray) -> float:
        """Smallest clearance at samples every :attr:`resolution` along a->b (an estimate)."""
        return self.sampled_path([a, b])

    def sampled_path(self, waypoints: Sequence[np.ndarray]) -> float:
        """Smallest clearance at samples every :attr:`resolution` along each segment (an estimate).

        Each segment a->b is sampled at ``max(2, ceil(max|b - a| / resolution) + 1)`` evenly
        spaced configurations, ends included; the smallest of their clearances is returned.

        Without obstacles (the floor and the arm's own gaps only) every sample is evaluated in
        numpy at once, for the whole path (:meth:`smallest`: the arm's own pairs measured only
        where a bound says they may be under the floor's gap: none on five of the paper trials'
        nine ramps, half the pairs on the others). With obstacles, samples are evaluated in
        Python floats and most are skipped, exactly (to rounding): the clearance is
        ``D``-Lipschitz along a segment (module doc), so no sample between two evaluated ones
        with clearances ``c_i`` and ``c_j``, ``h`` apart, lies below ``(c_i + c_j - D h) / 2``,
        and a run of samples whose bound is not below the smallest clearance found so far
        cannot hold a smaller one. Runs are split lowest bound first. (Obstacles make the numpy
        call dear and the skipping pay: 1.7x on the random scenes' ramps; without them the
        arm's gaps change slowly against ``D``, almost nothing is skipped, and numpy is 1.4x
        cheaper.)
        """
        ends = [
            (np.asarray(a, dtype=float), np.asarray(b, dtype=float))
            for a, b in zip(waypoints, waypoints[1:], strict=False)
        ]
        grids = [
            (a, b, np.linspace(0.0, 1.0, max(2, math.ceil(float(np.abs(b - a).max()) /
                                                           self.resolution) + 1)))
            for a, b in ends
        ]  # fmt: skip
        if not self._capsules:
            rows = np.concatenate([a + s[:, None] * (b - a) for a, b, s in grids])
            return self.smallest(rows)
        best = math.inf
        for a, b, s in grids:
            rows = (a + s[:, None] * (b - a)).tolist()
            last = len(rows) - 1
            step = float(self.reach @ np.abs(b - a)) / last  # D per sample spacing
            c0, c1 = self._one(rows[0]), self._one(rows[last])
            self.checks += 2
            best = min(best, c0, c1)
            heap = [(0.5 * (c0 + c1 - step * last), 0, last, c0, c1)]
            while heap and heap[0][0] < best:
                _, i, j, ci, cj = heapq.heappop(heap)
                if j - i < 2:
                    continue
                k = (i + j) // 2
                ck = self._one(rows[k])
                self.checks += 1
                best = min(best, ck)
                heapq.heappush(heap, (0.5 * (ci + ck - step * (k - i)), i, k, ci, ck))
                heapq.heappush(heap, (0.5 * (ck + cj - step * (j - k)), k, j, ck, cj))
        return best
