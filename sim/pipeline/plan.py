"""Collision-free joint-space motion from the start pose to the solver's pose.

An IK solver answers where the arm should end, not how it gets there: the straight joint-space
ramp from the start to a collision-free goal can sweep a link through an obstacle (the paper's
Fig. 10 scenes do exactly that). :func:`plan_path` checks the straight ramp and, when it
collides, searches joint space with RRT-Connect (Kuffner & LaValle 2000) followed by random
shortcutting, using the solver library's exact capsule clearance, so that the harness drives
the arm along a path that keeps a stated margin from every obstacle, the floor and the arm
itself. The search is seeded and bounded; when it fails the straight ramp is returned with
``planned=False`` and the trial reports the collision that follows.

Numpy only: the clearance is :class:`bezier_ik.obstacles.ClearanceFunction`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from bezier_ik.obstacles import ClearanceFunction, Obstacle, _segment_distance

__all__ = ["PLAN_MARGIN", "JointPath", "PathChecker", "end_margin", "plan_path"]

PLAN_MARGIN = 0.01
"""Clearance a commanded path keeps from obstacles, floor and the arm itself [link units]
(the near-miss gap: servo lag while moving stays well below it)."""


@dataclass(frozen=True)
class JointPath:
    """A joint-space path.

    Attributes:
        waypoints: Joint angles (k, n) [rad], first the start, last the goal; consecutive
            waypoints are joined by straight joint-space segments.
        clearance: Smallest clearance found along the path [link units] (sampled).
        planned: Whether the path was searched for (the straight ramp collided) and found.
        direct_clearance: Smallest clearance along the straight ramp [link units].
        nodes: Tree nodes the search grew (0 when the straight ramp was free).
    """

    waypoints: np.ndarray
    clearance: float
    planned: bool
    direct_clearance: float
    nodes: int = 0

    @property
    def knots(self) -> np.ndarray:
        """Arc length at each waypoint (k,), in the max-norm of joint changes [rad]."""
        steps = np.abs(np.diff(self.waypoints, axis=0)).max(axis=1)
        return np.concatenate([[0.0], np.cumsum(steps)])

    @property
    def length(self) -> float:
        """Length of the path in the max-norm of joint changes [rad]."""
        return float(self.knots[-1])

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


class PathChecker:
    """Clearance of arm configurations and of straight joint-space segments.

    Args:
        lengths: Link lengths (n,) [link units].
        base: Base position (2,) [link units].
        obstacles: Obstacles (capsules and the floor) in the paper plane.
        link_radius: Link capsule radius [link units].
        limits: Joint limits (n, 2) [rad], or ``None``.
        resolution: Largest joint change between samples when only measuring (not certifying)
            a segment's clearance [rad].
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
        self.field = ClearanceFunction(obstacles, link_radius)
        self.link_radius = float(link_radius)
        self.limits = limits
        self.resolution = float(resolution)
        n = len(self.lengths)
        # Joint k moves every point beyond it by at most (reach beyond k) * |change|.
        self.lipschitz = float(np.cumsum(self.lengths[::-1]).sum())
        # Non-adjacent link pairs (adjacent links share a joint and always touch).
        self._pairs = [(i, j) for i in range(n) for j in range(i + 2, n)]
        self._lengths = self.lengths.tolist()
        self._base = tuple(self.base.tolist())
        self._low, self._high = (None, None) if limits is None else np.asarray(limits).T

    def positions(self, angles: np.ndarray) -> list[tuple[float, float]]:
        """Joint positions of ``angles`` in Python floats (the checker's hot path).

        The same convention as :func:`sim.pipeline.setpoints.joint_positions`: all zero is
        straight up, counter-clockwise positive, each angle relative to the previous link.
        """
        x, y = self._base
        heading = math.pi / 2
        out = [(x, y)]
        for angle, length in zip(angles.tolist(), self._lengths, strict=True):
            heading += angle
            x += length * math.cos(heading)
            y += length * math.sin(heading)
            out.append((x, y))
        return out

    def clearance(self, angles: np.ndarray) -> float:
        """Smallest gap to obstacles, floor and the arm's own non-adjacent links [link units]."""
        if self._low is not None and (np.any(angles < self._low) or np.any(angles > self._high)):
            return -math.inf
        rows = self.positions(angles)
        gap = self.field(np.array(rows))
        reach = 2.0 * self.link_radius
        for i, j in self._pairs:
            (px, py), (qx, qy) = rows[i], rows[i + 1]
            (ax, ay), (bx, by) = rows[j], rows[j + 1]
            gap = min(gap, _segment_distance(px, py, qx, qy, ax, ay, bx, by) - reach)
        return gap

    def segment(self, a: np.ndarray, b: np.ndarray, margin: float) -> float:
        """A lower bound of the clearance on the whole straight segment a->b [link units].

        Samples are spaced by a Lipschitz bound: a joint change of ``delta`` (max-norm) moves
        no point of the arm by more than ``lipschitz * delta``, so a sample with clearance ``c``
        clears everything within ``(c - floor) / lipschitz`` of it, where ``floor`` is the bound
        being certified (``margin / 2``, or the sampled minimum when ``margin`` is ``-inf``).
        Stops early and returns the offending value once it falls below ``margin``.
        """
        span = float(np.abs(b - a).max())
        if span == 0.0:
            return self.clearance(a)
        floor = 0.5 * margin if math.isfinite(margin) else None
        s, worst = 0.0, math.inf
        while True:
            c = self.clearance(a + s * (b - a))
            worst = min(worst, c)
            if c < margin or s >= 1.0:
                return worst
            room = c - floor if floor is not None else c
            # Self-collision gaps close at twice the speed of obstacle gaps.
            delta = max(room, 0.0) / (2.0 * self.lipschitz)
            if floor is None:
                delta = max(delta, self.resolution)
            elif delta < 1e-6:
                return worst if worst < margin else floor
            s = min(1.0, s + delta / span)


def _shortcut(
    path: list[np.ndarray],
    checker: PathChecker,
    margin: float,
    rng: np.random.Generator,
    tries: int,
) -> list[np.ndarray]:
    for _ in range(tries):
        if len(path) <= 2:
            break
        i, j = sorted(rng.choice(len(path), 2, replace=False))
        if j - i < 2:
            continue
        if checker.segment(path[i], path[j], margin) >= margin:
            path = path[: i + 1] + path[j:]
    return path


def end_margin(checker: PathChecker, start: np.ndarray, goal: np.ndarray, margin: float) -> float:
    """``margin``, or half the clearance the start or the goal keeps when that is less.

    A goal 0.003 from an obstacle is a valid goal; a path to it can only keep less than that.
    """
    ends = min(
        checker.clearance(np.asarray(start, float)), checker.clearance(np.asarray(goal, float))
    )
    return min(margin, 0.5 * ends) if ends > 0 else margin


def plan_path(
    start: npt.ArrayLike,
    goal: npt.ArrayLike,
    checker: PathChecker,
    *,
    margin: float = 0.01,
    step: float = 0.25,
    max_nodes: int = 3000,
    seed: int = 0,
    shortcuts: int = 150,
) -> JointPath:
    """A joint-space path from ``start`` to ``goal`` keeping ``margin`` from everything.

    Args:
        start: Start joint angles (n,) [rad].
        goal: Goal joint angles (n,) [rad].
        checker: The configuration and segment checker.
        margin: Clearance every sampled configuration must keep [link units].
        step: RRT extension step in the max-norm [rad].
        max_nodes: Bound on the nodes of both trees together.
        seed: Seed of the sampler (the plan is deterministic for a seed).
        shortcuts: Random shortcut attempts after a path is found.

    Returns:
        The straight ramp when it is free (or when the goal itself is not, or the search
        fails: then ``planned`` is False); else the searched, shortcut path.
    """
    a = np.asarray(start, dtype=float)
    b = np.asarray(goal, dtype=float)
    direct = checker.segment(a, b, -math.inf)
    straight = JointPath(np.array([a, b]), direct, False, direct)
    if direct >= margin or checker.clearance(b) < margin or checker.clearance(a) < margin:
        return straight
    rng = np.random.default_rng(seed)
    if checker.limits is not None:
        low, high = checker.limits.T
    else:
        low, high = np.full_like(a, -math.pi), np.full_like(a, math.pi)
    trees = ([a], [b])
    parents: tuple[list[int], list[int]] = ([-1], [-1])

    def extend(k: int, target: np.ndarray) -> int | None:
        nodes = trees[k]
        near = int(np.argmin([float(np.abs(n - target).max()) for n in nodes]))
        delta = target - nodes[near]
        dist = float(np.abs(delta).max())
        new = target if dist <= step else nodes[near] + delta * (step / dist)
        if checker.segment(nodes[near], new, margin) < margin:
            return None
        nodes.append(new)
        parents[k].append(near)
        return len(nodes) - 1

    def trace(k: int, index: int) -> list[np.ndarray]:
        out = []
        while index >= 0:
            out.append(trees[k][index])
            index = parents[k][index]
        return out

    grow = 0
    while len(trees[0]) + len(trees[1]) < max_nodes:
        sample = rng.uniform(low, high) if rng.random() > 0.1 else trees[1 - grow][0]
        new = extend(grow, sample)
        if new is not None:
            # Connect: pull the other tree toward the new node until blocked or joined.
            other = 1 - grow
            target = trees[grow][new]
            while True:
                reached = extend(other, target)
                if reached is None:
                    break
                if float(np.abs(trees[other][reached] - target).max()) < 1e-12:
                    first = trace(grow, new)[::-1] if grow == 0 else trace(other, reached)[::-1]
                    second = trace(other, reached) if grow == 0 else trace(grow, new)
                    path = first + second[1:]
                    path = _shortcut(path, checker, margin, rng, shortcuts)
                    worst = min(
                        checker.segment(p, q, -math.inf)
                        for p, q in zip(path, path[1:], strict=False)
                    )
                    nodes = len(trees[0]) + len(trees[1])
                    return JointPath(np.array(path), worst, True, direct, nodes)
        grow = 1 - grow
    return straight
