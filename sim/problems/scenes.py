"""Trial sets (``bezier-ik trials``), the map's obstacles and the gymnasium env's episodes.

numpy only; see :mod:`sim.problems` for the seeding rule.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bezier_ik.chain import link_lengths
from bezier_ik.obstacles import Capsule, clearance, point_segment_distance
from bezier_ik.scenes import PAPER_JOINTS, PAPER_LINK_RADIUS, PAPER_OBSTACLE_RADIUS

from .draw import MAX_DRAWS, Case, annulus_points, stream

__all__ = ["EpisodeSampler", "map_obstacles", "trial_scenes", "trial_targets"]


def _half_disc(rng: np.random.Generator, n: int) -> np.ndarray:
    total = float(link_lengths(PAPER_JOINTS).sum())
    points = annulus_points(rng, n, 0.3, 0.95 * total, (0.05, math.pi - 0.05))
    return PAPER_JOINTS[0] + points


def trial_targets(seed: int, n: int) -> np.ndarray:
    """Reachable targets (n, 2) over the upper half disc, away from the base and the rim.

    Distance uniform by area in [0.3, 0.95 L], angle in [0.05, pi - 0.05] (``bezier-ik trials
    --targets random:N``).
    """
    return _half_disc(stream(seed, "trial-targets"), n)


def trial_scenes(seed: int, n: int) -> list[Case]:
    """Scenes of 0-3 discs near the straight path from the home tip to a target (``--scene``).

    Targets are drawn as in :func:`trial_targets`, from the scenes' own stream. Each disc
    (radius :data:`bezier_ik.scenes.PAPER_OBSTACLE_RADIUS`) is kept only off the target, above
    the floor, and clear of the arm's start pose (a scene that starts in collision says nothing
    about the solver); a scene may therefore hold fewer discs than it drew.
    """
    rng = stream(seed, "trial-scenes")
    scenes = []
    for _ in range(n):
        target = _half_disc(rng, 1)[0]
        discs = []
        for _ in range(int(rng.integers(1, 4))):
            along = rng.uniform(0.2, 0.8)
            centre = (1 - along) * PAPER_JOINTS[-1] + along * target + rng.normal(0, 0.4, 2)
            disc = Capsule.disc(centre, PAPER_OBSTACLE_RADIUS)
            start_gap = clearance(PAPER_JOINTS, [disc], PAPER_LINK_RADIUS)
            if np.hypot(*(centre - target)) > 0.4 and centre[1] > 0.3 and start_gap > 0.05:
                discs.append(disc)
        scenes.append(Case("trial-scenes", PAPER_JOINTS, target, tuple(discs), PAPER_LINK_RADIUS))
    return scenes


def map_obstacles(seed: int, n: int) -> tuple[Capsule, ...]:
    """``n`` discs (radius 0.15-0.4) uniform by area over the paper arm's reachable disc.

    Each is kept clear of the base and of the straight start pose (gap >= 0.05 to links of
    radius :data:`bezier_ik.scenes.PAPER_LINK_RADIUS`), so that every cell of a workspace map
    starts collision-free. A disc that finds no free place in :data:`MAX_DRAWS` draws is left
    out.
    """
    rng = stream(seed, "map-obstacles")
    total = float(link_lengths(PAPER_JOINTS).sum())
    discs: list[Capsule] = []
    for _ in range(n):
        for _ in range(MAX_DRAWS):
            radius = rng.uniform(0.15, 0.4)
            centre = annulus_points(rng, 1, 0.0, total)[0] + PAPER_JOINTS[0]
            disc = Capsule.disc(centre, radius)
            if clearance(PAPER_JOINTS, (disc,), PAPER_LINK_RADIUS) >= 0.05:
                discs.append(disc)
                break
    return tuple(discs)


def _direction(rng: np.random.Generator) -> np.ndarray:
    angle = rng.uniform(-math.pi, math.pi)
    return np.array([math.cos(angle), math.sin(angle)])


@dataclass(frozen=True)
class EpisodeSampler:
    """Draws an episode's target and obstacles around one chain (the gymnasium env's).

    The env draws every reset from its own ``np_random``; the order of the draws is part of the
    contract that the same seed gives the same episode.

    Attributes:
        base: Base of the chain (2,) [link units].
        reach: Length of the chain: the outer radius of its workspace [link units].
        r_min: Inner radius of the workspace (its dead zone) [link units].
        link_radius: Link capsule radius [link units].
        floor: Paper y of the floor surface, ``-inf`` without a floor [link units].
        obstacle_count: Inclusive range of the number of obstacles.
        obstacle_radius: Range of obstacle radii [link units].
        capsule_probability: Chance that an obstacle is a capsule, not a disc.
        capsule_length: Range of capsule axis lengths [link units].
        margin: Gap each obstacle keeps from the base, the target and the start pose
            [link units].
        target_distance: Range of target distance from the base, as fractions of ``reach``.
        target_clearance: Height of the target above the floor [link units].
    """

    base: np.ndarray
    reach: float
    r_min: float
    link_radius: float
    floor: float
    obstacle_count: tuple[int, int]
    obstacle_radius: tuple[float, float]
    capsule_probability: float
    capsule_length: tuple[float, float]
    margin: float
    target_distance: tuple[float, float]
    target_clearance: float

    def target(self, rng: np.random.Generator) -> np.ndarray:
        """A target uniform by area over the annulus of ``target_distance``, above the floor.

        Raises:
            RuntimeError: No target above the floor in :data:`MAX_DRAWS` draws.
        """
        r_lo = max(self.r_min, self.target_distance[0] * self.reach)
        r_hi = max(r_lo, self.target_distance[1] * self.reach)
        lowest = self.floor + self.target_clearance
        for _ in range(MAX_DRAWS):
            radius = math.sqrt(rng.uniform(r_lo**2, r_hi**2))
            angle = rng.uniform(-math.pi, math.pi)
            target = self.base + radius * np.array([math.cos(angle), math.sin(angle)])
            if target[1] >= lowest:
                return target
        raise RuntimeError(
            f"no target above the floor in {MAX_DRAWS} draws: target_distance "
            f"{self.target_distance} and target_clearance {self.target_clearance} leave no room"
        )

    def obstacles(
        self, rng: np.random.Generator, start: np.ndarray, target: np.ndarray
    ) -> tuple[Capsule, ...]:
        """Obstacles clear of the base, ``target`` and the start pose ``start`` (m, 2).

        An obstacle that finds no free place in :data:`MAX_DRAWS` draws is left out, so an
        episode may hold fewer than it drew.
        """
        count = int(rng.integers(self.obstacle_count[0], self.obstacle_count[1] + 1))
        keep = self.margin + self.link_radius
        obstacles: list[Capsule] = []
        for _ in range(count):
            for _ in range(MAX_DRAWS):
                radius = rng.uniform(*self.obstacle_radius)
                centre = self.base + self.reach * math.sqrt(rng.uniform()) * _direction(rng)
                if rng.uniform() < self.capsule_probability:
                    half = 0.5 * rng.uniform(*self.capsule_length) * _direction(rng)
                    candidate = Capsule(centre - half, centre + half, radius)
                else:
                    candidate = Capsule.disc(centre, radius)
                a, b = candidate.a, candidate.b
                if (
                    min(a[1], b[1]) - radius >= self.floor
                    and point_segment_distance(self.base, a, b) - radius >= keep
                    and point_segment_distance(target, a, b) - radius >= keep
                    and clearance(start, (candidate,), self.link_radius) >= self.margin
                ):
                    obstacles.append(candidate)
                    break
        return tuple(obstacles)
