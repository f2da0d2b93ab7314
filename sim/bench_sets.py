"""The kinematic benchmark's problems: seeded target sets on the paper's arm, and success.

Every set starts the paper's arm straight up:

- ``random``: tips of forward kinematics of uniformly random joint angles (reachable);
- ``near-base``: targets closer than 1.5 to the base (uniform over that disc);
- ``near-boundary``: targets at 0.97-0.999 of full reach;
- ``unreachable``: targets at 1.05-2 times full reach;
- ``obstacles``: the paper's two obstacle scenes, then seeded random discs near the straight
  line from the base to the target (links of radius 0.05);
- ``moving`` (:func:`moving_path`): the target walks in small steps around a circle through the
  workspace.

Each set draws from its own stream, point by point, so that a set's first ``k`` problems are
the same whatever its size and whatever the other sets' sizes. numpy only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bezier_ik.chain import forward_kinematics, link_lengths
from bezier_ik.obstacles import Capsule
from bezier_ik.scenes import PAPER_JOINTS, PAPER_LINK_RADIUS, PAPER_OBSTACLE_SCENES

__all__ = [
    "BENCH_TOL",
    "MOVING_CENTER",
    "MOVING_RADIUS",
    "SETS",
    "SET_NOTES",
    "Case",
    "make_cases",
    "moving_path",
]

BENCH_TOL = 1e-6
"""Tolerance of the success criterion [link units] (tip error and link drift)."""

SETS = ("random", "near-base", "near-boundary", "unreachable", "obstacles")
"""The static problem sets, in table order."""

MOVING_CENTER = (0.0, 2.5)
"""Centre of the moving target's circle [link units]."""
MOVING_RADIUS = 2.0
"""Radius of the moving target's circle [link units]: from 0.5 above the base to 0.9 of full
reach."""

SET_NOTES = {
    "random": "FK of joint angles uniform in [-pi, pi)",
    "near-base": "distance < 1.5, uniform over the disc",
    "near-boundary": "distance in [0.97 L, 0.999 L]",
    "unreachable": "distance in [1.05 L, 2 L]",
    "obstacles": "paper Fig. 10 scenes + 1-2 random discs (r 0.1-0.25) near the base-target "
    "line, link radius 0.05",
}
"""One line per set, for the report."""


@dataclass(frozen=True)
class Case:
    """One benchmark problem.

    Attributes:
        set: Name of the set it belongs to.
        joints: Start pose (m, 2) [link units].
        target: Target (2,) [link units].
        obstacles: Capsule obstacles.
        link_radius: Link capsule radius [link units].
    """

    set: str
    joints: np.ndarray
    target: np.ndarray
    obstacles: tuple[Capsule, ...] = ()
    link_radius: float = 0.0


def _polar(distance: np.ndarray, angle: np.ndarray) -> np.ndarray:
    return distance[:, None] * np.column_stack([np.cos(angle), np.sin(angle)])


def _ring(rng: np.random.Generator, n: int, low: float, high: float) -> np.ndarray:
    """Points with distance uniform in [low, high) and direction uniform."""
    u = rng.uniform(0.0, 1.0, (n, 2))
    return _polar(low + (high - low) * u[:, 0], 2.0 * math.pi * u[:, 1])


def _disc(rng: np.random.Generator, n: int, radius: float) -> np.ndarray:
    """Points uniform over the disc of ``radius`` around the origin."""
    u = rng.uniform(0.0, 1.0, (n, 2))
    return _polar(radius * np.sqrt(u[:, 0]), 2.0 * math.pi * u[:, 1])


def _obstacle_cases(rng: np.random.Generator, n: int, total: float) -> list[Case]:
    cases = [
        Case("obstacles", s.joints, s.target, tuple(s.obstacles), s.link_radius)
        for s in PAPER_OBSTACLE_SCENES[:n]
    ]
    radius = PAPER_LINK_RADIUS
    while len(cases) < n:
        distance = rng.uniform(1.5, 0.95 * total)
        angle = rng.uniform(0.1 * math.pi, 0.9 * math.pi)
        direction = np.array([math.cos(angle), math.sin(angle)])
        target = distance * direction
        normal = np.array([-direction[1], direction[0]])
        discs = []
        for _ in range(int(rng.integers(1, 3))):
            center = rng.uniform(0.3, 0.9) * target + rng.normal(0.0, 0.3) * normal
            discs.append(Capsule.disc(center, rng.uniform(0.1, 0.25)))
        # The tip capsule must fit at the target, and the base must stand clear.
        fits = all(
            math.dist(target, d.a) > d.radius + radius + 0.05
            and math.hypot(*d.a) > d.radius + radius + 0.1
            for d in discs
        )
        if fits:
            cases.append(Case("obstacles", PAPER_JOINTS, target, tuple(discs), radius))
    return cases


def make_cases(seed: int, n: int) -> dict[str, list[Case]]:
    """The static problem sets, ``n`` problems each, reproducible from ``seed``.

    Each set draws from its own stream (seeded by ``seed`` and the set's index), so a set's
    problems do not depend on the others' sizes.

    Args:
        seed: Seed of the sets.
        n: Problems per set.

    Returns:
        Set name -> its cases, in the order of :data:`SETS`.
    """
    lengths = link_lengths(PAPER_JOINTS)
    total = float(lengths.sum())
    base = PAPER_JOINTS[0]
    streams = {name: np.random.default_rng([seed, k]) for k, name in enumerate(SETS)}
    rng = streams["random"]
    random_targets = [
        forward_kinematics(base, lengths, rng.uniform(-math.pi, math.pi, len(lengths)))[-1]
        for _ in range(n)
    ]
    targets = {
        "random": np.array(random_targets),
        "near-base": _disc(streams["near-base"], n, 1.5),
        "near-boundary": _ring(streams["near-boundary"], n, 0.97 * total, 0.999 * total),
        "unreachable": _ring(streams["unreachable"], n, 1.05 * total, 2.0 * total),
    }
    cases = {
        name: [Case(name, PAPER_JOINTS, base + t) for t in points]
        for name, points in targets.items()
    }
    cases["obstacles"] = _obstacle_cases(streams["obstacles"], n, total)
    return cases


def moving_path(steps: int) -> np.ndarray:
    """Targets of the moving-target test: ``steps + 1`` points around the circle (closed).

    Returns:
        Targets (steps + 1, 2) [link units], the first equal to the last.
    """
    angle = np.linspace(0.0, 2.0 * math.pi, steps + 1)
    return np.asarray(MOVING_CENTER) + MOVING_RADIUS * np.column_stack(
        [np.cos(angle), np.sin(angle)]
    )
