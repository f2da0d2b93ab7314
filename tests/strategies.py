"""Hypothesis strategies and geometry helpers shared by the solver tests.

Random chains as issue 2 states them (2-10 links, lengths 0.1-3, base in [-5, 5]^2, random
start pose) and targets built from them. Imported by name (``from strategies import chains``);
the Hypothesis profile lives in ``conftest.py``.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume
from hypothesis import strategies as st

from bezier_ik.chain import forward_kinematics
from bezier_ik.obstacles import segment_distances
from bezier_ik.problem import Problem, make_problem

ANGLES = st.floats(-math.pi, math.pi, allow_nan=False)
LENGTHS = st.floats(0.1, 3.0, allow_nan=False)
COORDS = st.floats(-5.0, 5.0, allow_nan=False)


@st.composite
def chains(draw, min_links: int = 2, max_links: int = 10, lengths=LENGTHS) -> np.ndarray:
    """A start pose (m, 2): random link lengths, base and relative angles."""
    m = draw(st.integers(min_links, max_links))
    values = [draw(lengths) for _ in range(m)]
    base = [draw(COORDS), draw(COORDS)]
    angles = [draw(ANGLES) for _ in range(m)]
    return forward_kinematics(base, values, angles)


TARGET_KINDS = ("any", "base", "boundary", "beyond", "inner")
"""Where a batch row's target lies: anywhere reachable, near the inner disc, near the outer
boundary, beyond reach, inside the inner disc."""


@st.composite
def batch_rows(draw, m: int) -> tuple[np.ndarray, np.ndarray, float]:
    """One batch row: a random chain of ``m`` joints, a target of a random kind, its length."""
    lengths = [draw(LENGTHS) for _ in range(m - 1)]
    base = [draw(st.floats(-5, 5)), draw(st.floats(-5, 5))]
    chain = forward_kinematics(base, lengths, [draw(ANGLES) for _ in lengths])
    total = sum(lengths)
    r_min = max(0.0, 2 * max(lengths) - total)
    low, high = {
        "any": (r_min, total),
        "base": (r_min, r_min + 0.1 * total),
        "boundary": (0.97 * total, total),
        "beyond": (1.05 * total, 2 * total),
        "inner": (0.0, r_min),
    }[draw(st.sampled_from(TARGET_KINDS))]
    return chain, at_distance(chain, draw(st.floats(low, high)), draw(ANGLES)), total


@st.composite
def limited_chains(draw, min_links: int = 2, max_links: int = 7):
    """A start pose within random joint limits: ``(start, limits (n, 2) [rad])``.

    Each joint's limits are a random interval within [-pi, pi] (at least 0.2 rad wide, at
    times the whole circle); the start angles are drawn inside them.
    """
    m = draw(st.integers(min_links, max_links))
    lengths = [draw(LENGTHS) for _ in range(m)]
    base = [draw(COORDS), draw(COORDS)]
    limits, angles = [], []
    for _ in range(m):
        if draw(st.integers(0, 4)) == 0:
            low, high = -math.pi, math.pi
        else:
            low = draw(st.floats(-math.pi, math.pi - 0.2))
            high = draw(st.floats(low + 0.2, math.pi))
        limits.append((low, high))
        # Off +-pi: there rounding can wrap a start angle to the other end of the circle.
        angles.append(draw(st.floats(max(low, -math.pi + 1e-6), min(high, math.pi - 1e-6))))
    return forward_kinematics(base, lengths, angles), np.array(limits)


def within_limits(joints: np.ndarray, limits: np.ndarray, base_angle: float = math.pi / 2) -> bool:
    """Whether every relative angle of a pose lies within its limits (to 1e-9 rad)."""
    delta = np.diff(np.asarray(joints, dtype=float), axis=0)
    absolute = np.arctan2(delta[:, 1], delta[:, 0])
    relative = np.diff(np.concatenate([[base_angle], absolute]))
    wrapped = (relative + math.pi) % (2.0 * math.pi) - math.pi
    inside = np.zeros(len(wrapped), dtype=bool)
    for turn in (-2.0 * math.pi, 0.0, 2.0 * math.pi):  # +pi and -pi are the same position
        a = wrapped + turn
        inside |= (a >= limits[:, 0] - 1e-9) & (a <= limits[:, 1] + 1e-9)
    return bool(inside.all())


def at_distance(start: np.ndarray, radius: float, phi: float) -> np.ndarray:
    """The point at ``radius`` from the base of ``start`` in direction ``phi``."""
    return start[0] + radius * np.array([math.cos(phi), math.sin(phi)])


@st.composite
def reachable(draw, chain=None) -> tuple[np.ndarray, np.ndarray, Problem]:
    """A chain, a target it can reach, and the validated problem.

    The target comes from forward kinematics of random angles or from a random distance in
    ``[r_min, L]``; it is kept only when reachable by the problem's own measure
    (``r_min <= D <= L`` as :func:`bezier_ik.problem.make_problem` computes them), so REACHED is
    the only honest answer.
    """
    start = draw(chain if chain is not None else chains())
    problem = make_problem(start, (0.0, 0.0))
    if draw(st.booleans()):
        angles = [draw(ANGLES) for _ in problem.lengths]
        target = forward_kinematics(start[0], problem.lengths, angles)[-1]
    else:
        radius = draw(st.floats(problem.r_min, problem.total))
        target = at_distance(start, radius, draw(ANGLES))
    problem = make_problem(start, target)
    assume(problem.r_min <= problem.distance <= problem.total)
    return start, target, problem


def has_free_pose(problem: Problem) -> bool:
    """Whether a pose free of self-collision exists for sure (link radius 0).

    Strictly inside the reachable annulus the convex polygon of the links and the base-target
    chord is such a pose; on the inner boundary (the target on the base, for chains without
    a dominant link) the only poses are flat and may touch themselves. Chains of fewer than
    three links have no non-adjacent links.
    """
    return problem.n_links < 3 or problem.r_min + 1e-9 * problem.total < problem.distance


def independent_self_gap(joints: np.ndarray, link_radius: float = 0.0) -> float:
    """Smallest gap between non-adjacent link capsules, by numpy over every pair.

    A code path apart from the solvers' own (Python floats with pruning): ``inf`` below three
    links, every pair ``(i, j)`` with ``j >= i + 2`` measured, none skipped.
    """
    joints = np.asarray(joints, dtype=float)
    n = len(joints) - 1
    pairs = [(i, j) for i in range(n) for j in range(n) if j >= i + 2]
    if not pairs:
        return math.inf
    i, j = np.array(pairs).T
    d = segment_distances(joints[i], joints[i + 1], joints[j], joints[j + 1])
    return float(d.min()) - 2.0 * link_radius


def cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """z component of the cross product of 2-D vectors (broadcast)."""
    u, v = np.asarray(u, dtype=float), np.asarray(v, dtype=float)
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def rotation(angle: float) -> np.ndarray:
    """2x2 rotation matrix [rad]."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])
