"""Collision-free joint-space motion from the start pose to the solver's pose, certified.

An IK solver answers where the arm should end, not how it gets there: the straight joint-space
ramp from the start to a collision-free goal can sweep a link through an obstacle (the paper's
Fig. 10 scenes do exactly that). :func:`plan_path` checks the straight ramp and, when it cannot
be certified, searches joint space with RRT-Connect (Kuffner & LaValle 2000) followed by random
shortcutting, so that the harness drives the arm along a path that provably keeps a stated
margin from every obstacle, the floor and the arm itself.

**The certificate.** Every point of a link beyond joint ``i`` lies within ``R_i`` (the length
of the chain beyond it) of that joint, so along a straight joint-space segment from ``a`` to
``b`` no point of the arm moves farther than ``D = sum_i R_i |b_i - a_i|``: every gap (to an
obstacle or the floor) changes by at most ``D`` per unit of the segment parameter, and a gap
between two links by at most ``2 D``. With clearances ``c0`` and ``c1`` at the ends of a
sub-interval of length ``h``, the clearance inside it is at least ``(c0 + c1 - 2 D h) / 2``.
:meth:`PathChecker.certify` evaluates clearances in numpy batches and halves every
sub-interval whose bound is below the margin until all bounds hold (certified) or a sample
falls below it (not). Joint limits are a box, so a segment whose ends lie within them does too.
The clearance itself is the solver library's exact capsule geometry.

**The budget.** The search is seeded and bounded in effort (clearance evaluations, not
seconds, so that the plan of a trial is the same on every machine and executor). When the
budget runs out or no path is found, the straight ramp is returned with ``planned=False``,
``certified=-inf`` and the reason; the trial's outcome is then ``no_free_path``.

Numpy only.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from bezier_ik.obstacles import Capsule, ClearanceFunction, Floor, Obstacle, _segment_distance

__all__ = [
    "MAX_CHECKS",
    "PLAN_MARGIN",
    "JointPath",
    "PathChecker",
    "end_margin",
    "plan_path",
]

PLAN_MARGIN = 0.01
"""Clearance a commanded path is certified to keep from obstacles, floor and the arm itself
[link units] (the near-miss gap); the servos' tracking error stays well below it
(:mod:`sim.pipeline.servo`)."""

_SCALAR_BATCH = 6
"""Batches up to this size are evaluated in Python floats, larger ones in numpy."""

MAX_CHECKS = 60_000
"""Default effort budget of one plan: clearance evaluations (each one configuration)."""


@dataclass(frozen=True)
class JointPath:
    """A joint-space path.

    Attributes:
        waypoints: Joint angles (k, n) [rad], first the start, last the goal; consecutive
            waypoints are joined by straight joint-space segments.
        clearance: Smallest clearance sampled along the path [link units] (an estimate).
        planned: Whether the straight ramp could not be certified and a searched path was found.
        direct_clearance: Smallest clearance sampled along the straight ramp [link units].
        nodes: Tree nodes the search grew (0 when the straight ramp was certified).
        certified: Clearance every configuration of the path is proven to keep [link units];
            ``-inf`` when the path is not certified.
        checks: Clearance evaluations spent on the plan.
        reason: Why no certified path was found (``""`` when one was).
    """

    waypoints: np.ndarray
    clearance: float
    planned: bool
    direct_clearance: float
    nodes: int = 0
    certified: float = -math.inf
    checks: int = 0
    reason: str = ""

    @property
    def knots(self) -> np.ndarray:
        """Arc length at each waypoint (k,), in the max-norm of joint changes [rad]."""
        steps = np.abs(np.diff(self.waypoints, axis=0)).max(axis=1)
        return np.concatenate([[0.0], np.cumsum(steps)])

    @property
    def length(self) -> float:
        """Length of the path in the max-norm of joint changes [rad]."""
        return float(self.knots[-1])

    def nearest(self, angles: npt.ArrayLike, weights: npt.ArrayLike) -> np.ndarray:
        """The configuration of the path nearest to ``angles`` in the weighted L1 norm [rad].

        With ``weights`` the :attr:`PathChecker.reach` of each joint, the weighted distance
        bounds how far any point of the arm moves between the two configurations. Along a
        segment ``a + s (b - a)`` that distance is convex and piecewise linear in ``s``; its
        minimum lies at an end or where one joint matches, so those candidates are exact.
        """
        q = np.asarray(angles, dtype=float)
        a, b = self.waypoints[:-1], self.waypoints[1:]
        delta = b - a
        with np.errstate(divide="ignore", invalid="ignore"):
            kinks = np.where(delta != 0.0, (q - a) / delta, 0.0)
        ends = np.ones((len(a), 1))
        s = np.clip(np.concatenate([kinks, 0.0 * ends, ends], axis=1), 0.0, 1.0)
        points = (a[:, None, :] + s[:, :, None] * delta[:, None, :]).reshape(-1, len(q))
        return points[np.argmin(np.abs(points - q) @ np.asarray(weights, dtype=float))]

    def at(self, u: float) -> np.ndarray:
        """The joint angles at arc length ``u`` along the path (clamped to its ends) [rad]."""
        knots = self.knots
        if knots[-1] <= 0.0:
            return self.waypoints[-1].copy()
        k = min(int(np.searchsorted(knots, u, side="right")) - 1, len(knots) - 2)
        k = max(k, 0)
        span = knots[k + 1] - knots[k]
        s = 0.0 if span <= 0.0 else min(1.0, max(0.0, (u - knots[k]) / span))
        return self.waypoints[k] + s * (self.waypoints[k + 1] - self.waypoints[k])


def _point_segment(px, py, ax, ay, dx, dy, dd):  # noqa: ANN001, ANN202 (hot path: arrays)
    """Distances from points p to segments a + t d (|d|^2 = dd), all arrays broadcast."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.clip(np.where(dd > 0.0, ((px - ax) * dx + (py - ay) * dy) / dd, 0.0), 0.0, 1.0)
    return np.hypot(px - ax - t * dx, py - ay - t * dy)


def _segment_gaps(p: np.ndarray, q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances between segments p-q and a-b (arrays of points, last axis x-y, broadcast).

    The same rule as :func:`bezier_ik.obstacles.segment_distances` (crossing segments are 0
    apart, else the distance is attained at an endpoint), without its stacking: this runs in
    the planner's innermost loop.
    """
    px, py, qx, qy = p[..., 0], p[..., 1], q[..., 0], q[..., 1]
    ax, ay, bx, by = a[..., 0], a[..., 1], b[..., 0], b[..., 1]
    ux, uy, vx, vy = qx - px, qy - py, bx - ax, by - ay
    uu, vv = ux * ux + uy * uy, vx * vx + vy * vy
    on_ab = np.minimum(
        _point_segment(px, py, ax, ay, vx, vy, vv), _point_segment(qx, qy, ax, ay, vx, vy, vv)
    )
    on_pq = np.minimum(
        _point_segment(ax, ay, px, py, ux, uy, uu), _point_segment(bx, by, px, py, ux, uy, uu)
    )
    d = np.minimum(on_ab, on_pq)
    d1 = ux * (ay - py) - uy * (ax - px)
    d2 = ux * (by - py) - uy * (bx - px)
    d3 = vx * (py - ay) - vy * (px - ax)
    d4 = vx * (qy - ay) - vy * (qx - ax)
    return np.where((d1 * d2 < 0.0) & (d3 * d4 < 0.0), 0.0, d)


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
        self.checks = 0
        # A few configurations at a time (the search's usual batch) cost less in Python floats
        # than numpy's per-call overhead; both compute the same gaps.
        self._field = ClearanceFunction(obstacles, self.link_radius)
        self._pairs = pairs
        self._lengths = self.lengths.tolist()
        self._base = tuple(self.base.tolist())

    def _one(self, angles: list[float]) -> float:
        """Smallest gap of one configuration, in Python floats (see :meth:`clearances`)."""
        x, y = self._base
        heading = math.pi / 2
        rows = [(x, y)]
        for angle, length in zip(angles, self._lengths, strict=True):
            heading += angle
            x += length * math.cos(heading)
            y += length * math.sin(heading)
            rows.append((x, y))
        gap = self._field(np.array(rows))
        reach = 2.0 * self.link_radius
        for i, j in self._pairs:
            (px, py), (qx, qy) = rows[i], rows[i + 1]
            (ax, ay), (bx, by) = rows[j], rows[j + 1]
            gap = min(gap, _segment_distance(px, py, qx, qy, ax, ay, bx, by) - reach)
        return gap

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
            gap = np.array([self._one(row) for row in q.tolist()])
            return self._limit(q, gap)
        joints = self.positions(q)
        p, r = joints[:, :-1], joints[:, 1:]
        gap = np.full(len(q), math.inf)
        if self._floor is not None:
            # The base stands on the floor; every other joint must stay above it.
            gap = joints[:, 1:, 1].min(axis=1) - self.link_radius - self._floor
        if len(self._a):
            d = _segment_gaps(p[:, :, None], r[:, :, None], self._a, self._b)
            gap = np.minimum(gap, (d - self._reach_obstacle).min(axis=(1, 2)))
        if len(self._first):
            i, j = self._first, self._second
            d = _segment_gaps(p[:, i], r[:, i], p[:, j], r[:, j])
            gap = np.minimum(gap, d.min(axis=1) - 2.0 * self.link_radius)
        return self._limit(q, gap)

    def _limit(self, q: np.ndarray, gap: np.ndarray) -> np.ndarray:
        if self.limits is not None:
            low, high = self.limits.T
            gap[np.any((q < low) | (q > high), axis=1)] = -math.inf
        return gap

    def clearance(self, angles: npt.ArrayLike) -> float:
        """Smallest gap of one configuration (n,) [link units]; ``-inf`` outside the limits."""
        return float(self.clearances(np.asarray(angles, dtype=float)[None])[0])

    def certify(
        self, a: np.ndarray, b: np.ndarray, floor: float, budget: int | None = None
    ) -> bool:
        """Whether every configuration on the straight segment a->b keeps ``floor`` [link units].

        Sound (module doc): True only when the Lipschitz bound proves it; False when a sample
        falls below ``floor``, when sub-intervals shrink below 1e-9 without a proof, or when
        :attr:`checks` would pass ``budget``.
        """
        delta = b - a
        lipschitz = 2.0 * float(self.reach @ np.abs(delta))
        ends = self.clearances(np.array([a, b]))
        if ends.min() < floor:
            return False
        # A first batch as fine as the ends' room asks for, then halve where it did not suffice.
        room = float(ends.min()) - floor
        count = min(16, max(1, math.ceil(lipschitz / (2.0 * room)))) if room > 0 else 1
        s = np.linspace(0.0, 1.0, count + 1)
        inner = self.clearances(a + s[1:-1, None] * delta) if count > 1 else np.empty(0)
        if inner.size and inner.min() < floor:
            return False
        values = np.concatenate([ends[:1], inner, ends[1:]])
        lo, hi, c_lo, c_hi = s[:-1], s[1:], values[:-1], values[1:]
        while True:
            width = hi - lo
            unproven = 0.5 * (c_lo + c_hi - lipschitz * width) < floor
            if not unproven.any():
                return True
            lo, hi, c_lo, c_hi = lo[unproven], hi[unproven], c_lo[unproven], c_hi[unproven]
            if width[unproven].min() < 1e-9:
                return False
            if budget is not None and self.checks + len(lo) > budget:
                return False
            mid = 0.5 * (lo + hi)
            c_mid = self.clearances(a + mid[:, None] * delta)
            if c_mid.min() < floor:
                return False
            lo, hi = np.concatenate([lo, mid]), np.concatenate([mid, hi])
            c_lo, c_hi = np.concatenate([c_lo, c_mid]), np.concatenate([c_mid, c_hi])

    def sampled(self, a: np.ndarray, b: np.ndarray) -> float:
        """Smallest clearance at samples every :attr:`resolution` along a->b (an estimate)."""
        count = max(2, math.ceil(float(np.abs(b - a).max()) / self.resolution) + 1)
        s = np.linspace(0.0, 1.0, count)
        return float(self.clearances(a + s[:, None] * (b - a)).min())


def end_margin(checker: PathChecker, start: np.ndarray, goal: np.ndarray, margin: float) -> float:
    """``margin``, or half the clearance the start or the goal keeps when that is less.

    A goal 0.003 from an obstacle is a valid goal; a path to it can only keep less than that.
    """
    ends = min(
        checker.clearance(np.asarray(start, float)), checker.clearance(np.asarray(goal, float))
    )
    return min(margin, 0.5 * ends) if ends > 0 else margin


def _best_floor(
    checker: PathChecker, waypoints: Sequence[np.ndarray], margin: float, estimate: float,
    budget: int,
) -> float:
    """The clearance to report as certified: half the sampled one when that certifies too.

    The search certifies what it was asked (``margin``); the path often keeps far more, and
    a larger certified value is what covers the servos' tracking error (:mod:`servo`).
    """
    candidate = 0.5 * estimate
    if candidate <= margin:
        return margin
    segments = zip(waypoints, waypoints[1:], strict=False)
    if all(checker.certify(a, b, candidate, budget) for a, b in segments):
        return candidate
    return margin


def _shortcut(
    path: list[np.ndarray],
    checker: PathChecker,
    margin: float,
    rng: np.random.Generator,
    tries: int,
    budget: int,
) -> list[np.ndarray]:
    for _ in range(tries):
        if len(path) <= 2:
            break
        i, j = sorted(rng.choice(len(path), 2, replace=False))
        if j - i >= 2 and checker.certify(path[i], path[j], margin, budget):
            path = path[: i + 1] + path[j:]
    return path


class _Trees:
    """The two RRT-Connect trees, rooted at the start (0) and the goal (1)."""

    def __init__(self, start: np.ndarray, goal: np.ndarray) -> None:
        self.nodes: tuple[list[np.ndarray], list[np.ndarray]] = ([start], [goal])
        self.parents: tuple[list[int], list[int]] = ([-1], [-1])

    def __len__(self) -> int:
        return len(self.nodes[0]) + len(self.nodes[1])

    def add(self, k: int, node: np.ndarray, parent: int) -> int:
        self.nodes[k].append(node)
        self.parents[k].append(parent)
        return len(self.nodes[k]) - 1

    def trace(self, k: int, index: int) -> list[np.ndarray]:
        out = []
        while index >= 0:
            out.append(self.nodes[k][index])
            index = self.parents[k][index]
        return out

    def join(self, k: int, new: int, other: int) -> list[np.ndarray]:
        """The path start -> goal through node ``new`` of tree ``k`` = node ``other``."""
        mine, theirs = self.trace(k, new), self.trace(1 - k, other)
        return mine[::-1] + theirs[1:] if k == 0 else theirs[::-1] + mine[1:]


def plan_path(
    start: npt.ArrayLike,
    goal: npt.ArrayLike,
    checker: PathChecker,
    *,
    margin: float = PLAN_MARGIN,
    step: float = 0.25,
    max_nodes: int = 3000,
    max_checks: int = MAX_CHECKS,
    seed: int = 0,
    shortcuts: int = 150,
) -> JointPath:
    """A joint-space path from ``start`` to ``goal`` certified to keep ``margin`` from everything.

    Args:
        start: Start joint angles (n,) [rad].
        goal: Goal joint angles (n,) [rad].
        checker: The configuration and segment checker.
        margin: Clearance every configuration of the path must keep [link units].
        step: RRT extension step in the max-norm [rad].
        max_nodes: Bound on the nodes of both trees together.
        max_checks: Effort budget: clearance evaluations for the whole plan.
        seed: Seed of the sampler (the plan is deterministic for a seed).
        shortcuts: Random shortcut attempts after a path is found.

    Returns:
        The straight ramp when it is certified; else the searched, shortcut path; else (the
        start or the goal itself too close, or the search failed within its budget) the straight
        ramp with ``planned=False``, ``certified=-inf`` and the reason.
    """
    a = np.asarray(start, dtype=float)
    b = np.asarray(goal, dtype=float)
    first = checker.checks
    direct = checker.sampled(a, b)  # an estimate for the report, outside the search's budget
    budget = checker.checks + max_checks

    def straight(certified: float, reason: str = "") -> JointPath:
        checks = checker.checks - first
        return JointPath(np.array([a, b]), direct, False, direct, 0, certified, checks, reason)

    if min(checker.clearance(a), checker.clearance(b)) < margin:
        return straight(-math.inf, f"the start or the goal is closer than {margin:g} to contact")
    if checker.certify(a, b, margin, budget):
        return straight(_best_floor(checker, (a, b), margin, direct, budget))
    rng = np.random.default_rng(seed)
    if checker.limits is not None:
        low, high = checker.limits.T
    else:
        low, high = np.full_like(a, -math.pi), np.full_like(a, math.pi)
    trees = _Trees(a, b)

    def extend(k: int, target: np.ndarray) -> int | None:
        nodes = trees.nodes[k]
        near = int(np.argmin(np.abs(np.array(nodes) - target).max(axis=1)))
        delta = target - nodes[near]
        dist = float(np.abs(delta).max())
        new = target if dist <= step else nodes[near] + delta * (step / dist)
        if not checker.certify(nodes[near], new, margin, budget):
            return None
        return trees.add(k, new, near)

    grow = 0
    while len(trees) < max_nodes and checker.checks < budget:
        sample = rng.uniform(low, high) if rng.random() > 0.1 else trees.nodes[1 - grow][0]
        new = extend(grow, sample)
        other = 1 - grow
        # Connect: pull the other tree toward the new node until blocked or joined.
        while new is not None:
            target = trees.nodes[grow][new]
            reached = extend(other, target)
            if reached is None:
                break
            if float(np.abs(trees.nodes[other][reached] - target).max()) < 1e-12:
                path = _shortcut(trees.join(grow, new, reached), checker, margin, rng,
                                 shortcuts, budget)  # fmt: skip
                worst = min(checker.sampled(p, q) for p, q in zip(path, path[1:], strict=False))
                certified = _best_floor(checker, path, margin, worst, budget)
                checks = checker.checks - first
                return JointPath(np.array(path), worst, True, direct, len(trees), certified, checks)
        grow = other
    spent = "effort budget" if checker.checks >= budget else f"{max_nodes} nodes"
    return straight(-math.inf, f"no certified path within the {spent}")
