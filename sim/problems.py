"""Every seeded problem set of the harness, in one place: targets, scenes, sweeps, episodes.

numpy only. All sets start from the paper's arm (five unit links standing straight up from the
origin) unless a chain is given. Each set draws from its own random stream, seeded by the seed
and the set's name, point by point, so that a set's first ``k`` problems are the same whatever
its size and whatever other sets were drawn with the same seed.

- **Benchmark sets** (:func:`bench_sets`): ``random`` (tips of forward kinematics of uniformly
  random joint angles), ``near-base`` (uniform over the disc of radius 1.5), ``near-boundary``
  (0.97-0.999 of full reach), ``unreachable`` (1.05-2 times full reach) and ``obstacles`` (the
  paper's two scenes, then seeded random discs near the base-target line).
- **Moving target** (:func:`moving_circle`): small steps around a circle through the workspace.
- **Trial sets** (:func:`trial_targets`, :func:`trial_scenes`): reachable targets over the upper
  half disc for ``bezier-ik trials --targets random:N``, and disc scenes near the straight path
  from the home tip to a target for ``--scene random:N``.
- **The paper's 100 tests** (:func:`paper_targets`): the quarter annulus its nine targets span.
- **Capsules on a pose** (:func:`capsule_scenes`): capsules dropped on the default pose's links.
- **Episodes** (:class:`EpisodeSampler`): the gymnasium env's target and obstacle distribution.
- **Map obstacles** (:func:`map_obstacles`): discs scattered over the workspace for
  ``bezier-ik map --scene random:N``.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from bezier_ik.chain import forward_kinematics, link_lengths
from bezier_ik.obstacles import Capsule, clearance, point_segment_distance
from bezier_ik.scenes import (
    PAPER_JOINTS,
    PAPER_LINK_RADIUS,
    PAPER_OBSTACLE_RADIUS,
    PAPER_OBSTACLE_SCENES,
)

__all__ = [
    "BENCH_SETS",
    "BENCH_SET_NOTES",
    "MAX_DRAWS",
    "MOVING_CENTER",
    "MOVING_RADIUS",
    "Case",
    "EpisodeSampler",
    "annulus_points",
    "bench_sets",
    "capsule_scenes",
    "fk_targets",
    "map_obstacles",
    "moving_circle",
    "paper_targets",
    "stream",
    "trial_scenes",
    "trial_targets",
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

MOVING_CENTER = (0.0, 2.5)
"""Centre of the moving target's circle [link units]."""
MOVING_RADIUS = 2.0
"""Radius of the moving target's circle [link units]: from 0.5 above the base to 0.9 of full
reach."""

MAX_DRAWS = 1000
"""Rejection-sampling attempts per target and per obstacle before giving up."""


@dataclass(frozen=True)
class Case:
    """One IK problem.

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


def stream(seed: int, name: str) -> np.random.Generator:
    """The random stream of one named set for one seed (independent of every other set)."""
    return np.random.default_rng([int(seed), zlib.crc32(name.encode())])


def _polar(distance: np.ndarray, angle: np.ndarray) -> np.ndarray:
    return distance[:, None] * np.column_stack([np.cos(angle), np.sin(angle)])


def annulus_points(
    rng: np.random.Generator,
    n: int,
    r_lo: float,
    r_hi: float,
    angles: tuple[float, float] = (0.0, 2.0 * math.pi),
    *,
    by_area: bool = True,
) -> np.ndarray:
    """Points (n, 2) around the origin with distance in [r_lo, r_hi) and angle in ``angles``.

    Uniform by area when ``by_area`` (radius ``sqrt(U(r_lo^2, r_hi^2))``), else uniform in
    distance. One (distance, angle) pair is drawn per point, so a prefix does not depend on n.
    """
    u = rng.uniform(0.0, 1.0, (n, 2))
    if by_area:
        radius = np.sqrt(r_lo**2 + (r_hi**2 - r_lo**2) * u[:, 0])
    else:
        radius = r_lo + (r_hi - r_lo) * u[:, 0]
    return _polar(radius, angles[0] + (angles[1] - angles[0]) * u[:, 1])


def fk_targets(
    rng: np.random.Generator, n: int, joints: npt.ArrayLike = PAPER_JOINTS
) -> np.ndarray:
    """Tips (n, 2) of forward kinematics of joint angles uniform in [-pi, pi): all reachable."""
    chain = np.asarray(joints, dtype=float)
    lengths = link_lengths(chain)
    return np.array(
        [
            forward_kinematics(chain[0], lengths, rng.uniform(-math.pi, math.pi, len(lengths)))[-1]
            for _ in range(n)
        ]
    ).reshape(n, 2)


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


def moving_circle(
    steps: int, center: tuple[float, float] = MOVING_CENTER, radius: float = MOVING_RADIUS
) -> np.ndarray:
    """Targets of the moving-target test: ``steps + 1`` points around a circle (closed).

    Returns:
        Targets (steps + 1, 2) [link units], the first equal to the last.
    """
    angle = np.linspace(0.0, 2.0 * math.pi, steps + 1)
    return np.asarray(center) + radius * np.column_stack([np.cos(angle), np.sin(angle)])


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
