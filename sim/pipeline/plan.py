"""Collision-free joint-space motion from the start pose to the solver's pose, certified.

An IK solver answers where the arm should end, not how it gets there: the straight joint-space
ramp from the start to a collision-free goal can sweep a link through an obstacle (the paper's
Fig. 10 scenes do exactly that). :func:`plan_path` checks the straight ramp and, when it cannot
be certified, searches joint space with RRT-Connect (Kuffner & LaValle 2000) followed by random
shortcutting, so that the harness drives the arm along a path that provably keeps a stated
margin from every obstacle, the floor and the arm itself. A new tree edge is probed at a few
samples (:func:`_probe`): refused when one is too close, certified at once when they prove it,
and otherwise certified lazily, only when a path found runs through it (an edge that fails
then is cut out).

**The certificate** of every segment is :meth:`sim.pipeline.clearance.PathChecker.certify`:
a Lipschitz bound from the chain's reach beyond each joint, proven by interval halving.

**The budget.** The search is seeded and bounded in effort (clearance evaluations, not
seconds, so that the plan of a trial is the same on every machine and executor). When the
budget runs out or no path is found, the straight ramp is returned with ``planned=False``,
``certified=-inf`` and the reason; the trial's outcome is then ``no_free_path``.

Numpy only.
"""

from __future__ import annotations

import math
import random
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .clearance import PathChecker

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
        if q.ndim == 2:  # many configurations (K, n) at once: (K, n) nearest
            return self._nearest_many(q, np.asarray(weights, dtype=float))
        return self._nearest_many(q[None], np.asarray(weights, dtype=float))[0]

    def _nearest_many(self, q: np.ndarray, weights: np.ndarray) -> np.ndarray:
        a, b = self.waypoints[:-1], self.waypoints[1:]
        delta = b - a
        with np.errstate(divide="ignore", invalid="ignore"):  # (K, S, n): where joint j matches
            kinks = np.where(delta != 0.0, (q[:, None, :] - a) / delta, 0.0)
        ends = np.ones((*kinks.shape[:2], 1))
        s = np.clip(np.concatenate([kinks, 0.0 * ends, ends], axis=2), 0.0, 1.0)  # (K, S, n+2)
        points = a[None, :, None, :] + s[..., None] * delta[None, :, None, :]  # (K, S, n+2, n)
        points = points.reshape(len(q), -1, q.shape[1])
        best = np.argmin(np.abs(points - q[:, None, :]) @ weights, axis=1)
        return points[np.arange(len(q)), best]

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
    path: list[list[float]],
    checker: PathChecker,
    margin: float,
    rng: np.random.Generator,
    tries: int,
    budget: int,
) -> list[list[float]]:
    # Pairs of waypoints from Python's generator, seeded from the search's: two distinct
    # indices cost it 2 us where numpy's choice() costs 12.
    pick = random.Random(int(rng.integers(2**63))).sample
    for _ in range(tries):
        if len(path) <= 2:
            break
        i, j = sorted(pick(range(len(path)), 2))
        if j - i >= 2 and checker.certify(path[i], path[j], margin, budget):
            path = path[: i + 1] + path[j:]
    return path


def _probe(
    checker: PathChecker, base: list[float], new: list[float], margin: float
) -> bool | None:
    """Check a new tree edge base->new a little: ``None`` to refuse it, else whether it is proven.

    The new configuration and the edge's midpoint must keep ``margin``. Where those samples
    and ``base`` do not already prove the edge (the certificate of
    :meth:`PathChecker.certify` after one halving: every half's bound keeps ``margin``), its
    quarter points must keep it too, and the five samples may prove it. Most edges through an
    obstacle are refused here, before a path through them is found and fails its certificate
    (which then costs tens of evaluations and the subtree hanging from the edge); an edge
    that is proven needs no certificate later. Samples lie where ``certify`` puts them
    (``base + s (new - base)``), so a proof here is its proof.
    """
    step = [n - q for q, n in zip(base, new, strict=True)]
    lipschitz = sum(r * abs(d) for r, d in zip(checker.reach_list, step, strict=True))  # D
    floor = 2.0 * margin  # certify's bound, (c + c' - D h) / 2 >= margin, times two

    def at(s: float) -> float:
        return checker.clearance([q + s * d for q, d in zip(base, step, strict=True)])

    c_base, c_new = checker.clearance(base), checker.clearance(new)
    if c_new < margin:
        return None
    c_mid = at(0.5)
    if c_mid < margin:
        return None
    if min(c_base + c_mid, c_mid + c_new) - lipschitz * 0.5 >= floor:
        return True
    c_first = at(0.25)
    if c_first < margin:
        return None
    c_third = at(0.75)
    if c_third < margin:
        return None
    sums = (c_base + c_first, c_first + c_mid, c_mid + c_third, c_third + c_new)
    return min(sums) - lipschitz * 0.25 >= floor


class _Trees:
    """The two RRT-Connect trees, rooted at the start (0) and the goal (1), with lazy edges.

    A node is added once its edge passes the probe (:func:`_probe`); an edge the probe did not
    prove is certified only when a path through it is found (:meth:`certify_path`), and a node
    whose edge fails then is removed with every node that hangs from it (Bohlin & Kavraki's
    lazy checking: most edges of a tree are never on the path, and certifying an edge costs
    tens of clearance evaluations).
    """

    def __init__(self, start: list[float], goal: list[float]) -> None:
        self.nodes: tuple[list[list[float]], list[list[float]]] = ([start], [goal])
        self.parents: tuple[list[int], list[int]] = ([-1], [-1])
        self.children: tuple[list[list[int]], list[list[int]]] = ([[]], [[]])
        self.alive: tuple[list[bool], list[bool]] = ([True], [True])
        self.certified: tuple[list[bool], list[bool]] = ([True], [True])
        self.grown = 2
        # Each tree's nodes as the columns of one growing array (a row per joint, capacity
        # doubling), removed nodes at infinity: nearest() reads contiguous rows instead of
        # rebuilding an array per call.
        self._table = [np.column_stack([start, start]), np.column_stack([goal, goal])]

    def __len__(self) -> int:
        return self.grown

    def add(self, k: int, node: list[float], parent: int, certified: bool = False) -> int:
        self.nodes[k].append(node)
        count = len(self.nodes[k])
        if count > self._table[k].shape[1]:
            grown = np.concatenate([self._table[k], np.empty_like(self._table[k])], axis=1)
            self._table[k] = grown
        self._table[k][:, count - 1] = node
        self.parents[k].append(parent)
        self.children[k].append([])
        self.alive[k].append(True)
        self.certified[k].append(certified)
        self.children[k][parent].append(len(self.nodes[k]) - 1)
        self.grown += 1
        return len(self.nodes[k]) - 1

    def nearest(self, k: int, target: list[float]) -> int:
        """The live node of tree ``k`` nearest to ``target`` in the max-norm."""
        table = self._table[k][:, : len(self.nodes[k])]
        column = np.array(target)
        # Five numpy calls whatever the number of joints (a row-by-row maximum costs two per
        # joint): the max over the short first axis runs as row-wise maxima, contiguous.
        return int(np.abs(table - column[:, None]).max(axis=0).argmin())

    def remove(self, k: int, index: int) -> None:
        """Remove a node and every node that hangs from it."""
        stack = [index]
        while stack:
            i = stack.pop()
            self.alive[k][i] = False
            self._table[k][:, i] = math.inf
            stack.extend(self.children[k][i])
        self.children[k][self.parents[k][index]].remove(index)

    def trace(self, k: int, index: int) -> list[int]:
        out = []
        while index >= 0:
            out.append(index)
            index = self.parents[k][index]
        return out

    def certify_path(
        self, k: int, new: int, other: int, checker: PathChecker, margin: float, budget: int
    ) -> list[list[float]] | None:
        """Certify the edges of the path through ``new`` (tree ``k``) = ``other`` (tree 1-k).

        Returns:
            The path start -> goal when every edge certifies; else None, after removing the
            first failing edge's node (and its subtree) from its tree.
        """
        for tree, index in ((k, new), (1 - k, other)):
            for i in self.trace(tree, index)[:-1]:  # every node but the root
                if self.certified[tree][i]:
                    continue
                parent = self.parents[tree][i]
                if not checker.certify(self.nodes[tree][parent], self.nodes[tree][i], margin,
                                       budget):  # fmt: skip
                    self.remove(tree, i)
                    return None
                self.certified[tree][i] = True
        mine = [self.nodes[k][i] for i in self.trace(k, new)]
        theirs = [self.nodes[1 - k][i] for i in self.trace(1 - k, other)]
        return mine[::-1] + theirs[1:] if k == 0 else theirs[::-1] + mine[1:]


def plan_path(
    start: npt.ArrayLike,
    goal: npt.ArrayLike,
    checker: PathChecker,
    *,
    margin: float = PLAN_MARGIN,
    step: float = 0.5,
    max_nodes: int = 3000,
    max_checks: int = MAX_CHECKS,
    seed: int = 0,
    shortcuts: int = 40,
) -> JointPath:
    """A joint-space path from ``start`` to ``goal`` certified to keep ``margin`` from everything.

    Args:
        start: Start joint angles (n,) [rad].
        goal: Goal joint angles (n,) [rad].
        checker: The configuration and segment checker.
        margin: Clearance every configuration of the path must keep [link units].
        step: RRT extension step in the max-norm [rad]. On the random obstacle scenes, 0.5
            with 40 shortcuts spent a median 1494 clearance evaluations against 3334 at 0.25
            with 150 (paths 8 % longer); edges are certified lazily either way. Since (D, not
            2D, and bisection lowest bound first; ``scripts/bench_plan.py``): a median 613 on
            the 251 of 300 scenes that search. 0.75 and 1.0 spent 16-19 % fewer (150 scenes)
            for paths 22-32 % longer, so longer motions.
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
    # Half the sampled clearance first (what _best_floor would report): proving it proves
    # the margin too, with a subset of its evaluations, so the ramp is certified once.
    candidate = 0.5 * direct
    if candidate > margin and checker.certify(a, b, candidate, budget):
        return straight(candidate)
    if checker.certify(a, b, margin, budget):
        return straight(margin)
    rng = np.random.default_rng(seed)
    if checker.limits is not None:
        low, high = checker.limits.T
    else:
        low, high = np.full_like(a, -math.pi), np.full_like(a, math.pi)
    # The search steps in lists of Python floats (the same IEEE arithmetic as numpy's, without
    # a numpy call per step); the trees' tables stay numpy for nearest().
    lows, spans, n = low.tolist(), (high - low).tolist(), len(a)
    trees = _Trees(a.tolist(), b.tolist())

    def extend(k: int, target: list[float], near: int | None = None) -> int | None:
        near = trees.nearest(k, target) if near is None else near
        base = trees.nodes[k][near]
        delta = [t - q for t, q in zip(target, base, strict=True)]
        dist = max(map(abs, delta))
        if dist <= step:
            new = target
        else:
            scale = step / dist
            new = [q + d * scale for q, d in zip(base, delta, strict=True)]
        proven = _probe(checker, base, new, margin)
        return None if proven is None else trees.add(k, new, near, proven)

    grow = 0
    while len(trees) < max_nodes and checker.checks < budget:
        if rng.random() > 0.1:
            # rng.uniform(low, high), the same draws and arithmetic without its per-call
            # checks of the bounds (about half its cost).
            draws = rng.random(n).tolist()
            sample = [lo + span * r for lo, span, r in zip(lows, spans, draws, strict=True)]
        else:
            sample = trees.nodes[1 - grow][0]
        new = extend(grow, sample)
        other = 1 - grow
        # Connect: pull the other tree toward the new node until blocked or joined. After the
        # first step the node just added is the nearest (one step closer than any other was).
        reached = None
        while new is not None:
            target = trees.nodes[grow][new]
            reached = extend(other, target, reached)
            if reached is None:
                break
            node = trees.nodes[other][reached]
            if max(abs(x - y) for x, y in zip(node, target, strict=True)) < 1e-12:
                joined = trees.certify_path(grow, new, reached, checker, margin, budget)
                if joined is None:
                    break  # an edge failed and was removed: grow on
                path = _shortcut(joined, checker, margin, rng, shortcuts, budget)
                worst = checker.sampled_path(path)
                certified = _best_floor(checker, path, margin, worst, budget)
                checks = checker.checks - first
                return JointPath(np.array(path), worst, True, direct, len(trees), certified, checks)
        grow = other
    spent = "effort budget" if checker.checks >= budget else f"{max_nodes} nodes"
    return straight(-math.inf, f"no certified path within the {spent}")
