"""The kinematic benchmark's static sets, the paper's 100 tests, capsules dropped on a pose.

numpy only; see :mod:`sim.problems` for the seeding rule.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from bezier_ik.chain import link_lengths
from bezier_ik.obstacles import Capsule, point_segment_distance
from bezier_ik.scenes import PAPER_JOINTS, PAPER_LINK_RADIUS, PAPER_OBSTACLE_SCENES

from .draw import Case, annulus_points, fk_targets, stream

__all__ = [
    "BENCH_SETS",
    "BENCH_SET_NOTES",
    "bench_sets",
    "capsule_scenes",
    "paper_targets",
]

BENCH_SETS = ("random", "near-base", "near-boundary", "unreachable", "obstacles")
"""The static benchmark sets, in table order."""

BENCH_SET_NOTES = {
    "random": "FK of joint angles uniform in [-pi, pi)",
    "near-base": "distance < 1.5, uniform over the disc",
    "near-boundary": "distance in [0.97 L, 0.999 L]",
    "unreachable": "distance in [1.05 L, 2 L]",
    "obstacles": "paper Fig. 10 scenes + 1-2 random discs (r 0.1-0.25) near the base-target "
    "line, link radius 0.05",
}
"""One line per benchmark set, for reports."""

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


def bench_sets(seed: int, n: int) -> dict[str, list[Case]]:
    """The static benchmark sets on the paper's arm, ``n`` problems each (see module doc).

    Returns:
        Set name -> its cases, in the order of :data:`BENCH_SETS`.
    """
    total = float(link_lengths(PAPER_JOINTS).sum())
    base = PAPER_JOINTS[0]
    targets = {
        "random": fk_targets(stream(seed, "random"), n),
        "near-base": annulus_points(stream(seed, "near-base"), n, 0.0, 1.5),
        "near-boundary": annulus_points(
            stream(seed, "near-boundary"), n, 0.97 * total, 0.999 * total, by_area=False
        ),
        "unreachable": annulus_points(
            stream(seed, "unreachable"), n, 1.05 * total, 2.0 * total, by_area=False
        ),
    }
    cases = {
        name: [Case(name, PAPER_JOINTS, base + t) for t in points]
        for name, points in targets.items()
    }
    cases["obstacles"] = _obstacle_cases(stream(seed, "obstacles"), n, total)
    return cases



def paper_targets(count: int, seed: int, joints: npt.ArrayLike = PAPER_JOINTS) -> np.ndarray:
    """Seeded reachable targets (count, 2), uniform by area over the paper's test region.

    The region is the quarter annulus right of and above the base, between 0.4 and 1 times the
    chain's length: the span of the paper's nine targets, from (2, 0) to (4, 3).
    """
    chain = np.asarray(joints, dtype=float)
    total = float(link_lengths(chain).sum())
    points = annulus_points(
        stream(seed, "paper"), count, 0.4 * total, (1.0 - 1e-6) * total, (0.0, 0.5 * math.pi)
    )
    return chain[0] + points


def capsule_scenes(seed: int, n: int, count: int, solve: Callable[..., object]) -> list[Case]:
    """Scenes of ``count`` capsules dropped on or near the default pose's links.

    Args:
        seed: Seed of the set.
        n: Number of scenes.
        count: Capsules per scene.
        solve: The solver whose obstacle-free pose the capsules are dropped on (``solve(joints,
            target)`` returning an object with ``joints``).

    Returns:
        Scenes whose target and base are both outside every capsule.
    """
    rng = stream(seed, f"capsules-{count}")
    scenes: list[Case] = []
    while len(scenes) < n:
        target = fk_targets(rng, 1)[0]
        free = np.asarray(solve(PAPER_JOINTS, target).joints)  # type: ignore[attr-defined]
        caps = []
        for _ in range(count):
            link = rng.integers(1, 4)
            s = rng.uniform(0.2, 0.8)
            centre = free[link] + s * (free[link + 1] - free[link]) + rng.normal(0.0, 0.15, 2)
            axis = rng.normal(0.0, 0.15, 2) if rng.random() < 0.5 else np.zeros(2)
            caps.append(Capsule(centre - axis, centre + axis, rng.uniform(0.05, 0.2)))
        clear = all(
            point_segment_distance(p, c.a, c.b) > c.radius + 0.05
            for c in caps
            for p in (target, PAPER_JOINTS[0])
        )
        if clear:
            scenes.append(Case(f"capsules-{count}", PAPER_JOINTS, target, tuple(caps), 0.05))
    return scenes
