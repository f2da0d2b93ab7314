"""The episode distribution of :class:`sim.env.PlanarArmReachEnv`: targets and obstacles.

numpy only. The env builds one :class:`EpisodeSampler` from its (validated) arguments and draws
every reset from its own ``np_random``; the order of the draws is part of the contract that the
same seed gives the same episode.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bezier_ik.obstacles import Capsule, clearance, point_segment_distance

__all__ = ["MAX_DRAWS", "EpisodeSampler"]

MAX_DRAWS = 1000
"""Rejection-sampling attempts per target and per obstacle before giving up."""


def _direction(rng: np.random.Generator) -> np.ndarray:
    angle = rng.uniform(-math.pi, math.pi)
    return np.array([math.cos(angle), math.sin(angle)])


@dataclass(frozen=True)
class EpisodeSampler:
    """Draws an episode's target and obstacles around one chain.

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
