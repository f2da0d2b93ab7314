"""The paper's obstacle procedure in its own mode: Fig. 9/10, its shift's sign, its radii, Fig. 7.

Section III.G of the paper: when the pose meets an obstacle, P1,1 (P1's start, at the end
effector) is shifted along x "in negative x axis direction" and the level search runs again;
when shifting fails, P1,1 is "reflected to x axis" and shifted. Section IV, target (2, 4): in
scene (a) P1 "was shifted by 1.3 to the right and the second attempt succeeded"; in scene (b)
"shifted subsequently by 0.7 to the right and the third attempt prevailed". The words "to the
right" and "negative x" disagree, so the attempt sequence is measured under each
:data:`READINGS` of the text.

The paper's mode measures obstacles but does not avoid them: its pose depends on the start, the
target and the shift of P1,1 alone. Every attempt is therefore solved once, without obstacles,
and judged against each scene and each radius by the library's clearance with the rule of the
solver's own status (``finish``: a converged pose is ``BLOCKED`` when a gap is below 0). The
radius sweep costs no solves; a test checks the verdict against the solver's status.

Reflection (used by :mod:`sim.studies.paper_reflection`, Fig. 7): P1,1 mirrored about the
horizontal line through the base. The paper's algorithm reads only the end effector's position
from the start pose (P1,1 and the top of P1's levels), so solving from the start pose mirrored
about that line is the reflected attempt, with the real start pose's links.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from bezier_ik.curves import quadratic_bezier
from bezier_ik.obstacles import Capsule, ClearanceFunction
from bezier_ik.result import IKResult, Status
from bezier_ik.scenes import PAPER_OBSTACLE_SCENES, Scene
from bezier_ik.solvers import SOLVERS

__all__ = [
    "PAPER_REJECTED",
    "READINGS",
    "SWEEP_SHIFTS",
    "Attempt",
    "ObstacleStudy",
    "RadiusBand",
    "Reading",
    "SceneRun",
    "Solves",
    "first_free",
    "radius_bands",
    "run_obstacles",
]

PAPER_MODE = "bezier-paper-linear"
"""The paper ran its obstacle test with linear search (section IV)."""

PAPER_REJECTED = {"paper-fig10a": 1, "paper-fig10b": 2}
"""Rejected attempts before the one that succeeded, per scene (Fig. 10's caption)."""


@dataclass(frozen=True)
class Reading:
    """One reading of the paper's shifts: P1,1's x shift per attempt [link units].

    Attributes:
        key: Short name.
        shifts: Shift of attempts 1, 2, 3 (scene (a) uses the first two).
        text: What the reading takes the paper's words to mean.
    """

    key: str
    shifts: tuple[float, float, float]
    text: str


READINGS = (
    Reading("+x", (0.0, 1.3, 2.0), '"to the right" is +x; the 0.7 adds to the 1.3'),
    Reading("-x", (0.0, -1.3, -2.0), "negative x, as section III.G says; the 0.7 adds to the 1.3"),
    Reading("-x, back", (0.0, -1.3, -0.6), "first -1.3 (III.G), then 0.7 to the right (+x) of it"),
    Reading("-x, not added", (0.0, -1.3, -0.7), "-1.3, then -0.7 from P1,1 (the 0.7 replaces it)"),
)
"""The readings measured; the first two are the two signs of the paper's words."""

SWEEP_SHIFTS = tuple(round(0.1 * i, 1) for i in range(-25, 26))
"""Shifts of P1,1 swept for the evidence on the sign [link units]."""

RADIUS_MAX = 0.45
"""Largest radius sum (disc + link) of the radius sweep [link units]."""
RADIUS_STEP = 0.005
"""Grid step of the unequal-radius check [link units]."""


@dataclass(frozen=True)
class Attempt:
    """One attempt of the procedure: a shift (and reflection) of P1,1 and the pose it gives.

    Attributes:
        shift: Shift of P1,1 along x [link units].
        reflected: Whether P1,1 was reflected first.
        result: The paper mode's result, solved without obstacles.
        distances: Distance from each obstacle's axis to the nearest link's axis [link units].
    """

    shift: float
    reflected: bool
    result: IKResult
    distances: tuple[float, ...]

    @property
    def converged(self) -> bool:
        """Whether the tip and every link are within the solver's tolerance."""
        return self.result.status is Status.REACHED

    def clearances(self, radii: Sequence[float], link_radius: float) -> tuple[float, ...]:
        """Gap to each obstacle at these radii [link units]."""
        return tuple(d - r - link_radius for d, r in zip(self.distances, radii, strict=True))

    def status(self, radii: Sequence[float], link_radius: float) -> Status:
        """The solver's status rule at these radii: a converged pose that collides is BLOCKED."""
        if not self.converged:
            return self.result.status
        gaps = self.clearances(radii, link_radius)
        return Status.BLOCKED if gaps and min(gaps) < 0.0 else Status.REACHED


def first_free(
    attempts: Sequence[Attempt], radii: Sequence[float], link_radius: float
) -> int | None:
    """Index of the first attempt that reaches collision-free, or None."""
    for i, attempt in enumerate(attempts):
        if attempt.status(radii, link_radius) is Status.REACHED:
            return i
    return None


class Solves:
    """The paper mode's obstacle-free solves from one start to one target, one per P1,1 move.

    Args:
        joints: Start pose (m, 2) [link units].
        target: Target (2,) [link units].
        options: The paper mode's options (n, k).
    """

    def __init__(self, joints: np.ndarray, target: np.ndarray, options: Mapping[str, Any]):
        self.joints = np.asarray(joints, dtype=float)
        self.target = np.asarray(target, dtype=float)
        mirrored = self.joints.copy()
        mirrored[:, 1] = 2.0 * mirrored[0, 1] - mirrored[:, 1]
        self.mirrored = mirrored
        self.options = dict(options)
        self._memo: dict[tuple[float, bool], IKResult] = {}

    def __call__(self, shift: float, reflected: bool = False) -> IKResult:
        """The result with P1,1 shifted by ``shift`` in x [link units], reflected first if asked."""
        key = (float(shift), bool(reflected))
        if key not in self._memo:
            start = self.mirrored if reflected else self.joints
            self._memo[key] = SOLVERS[PAPER_MODE](
                start, self.target, p1_shift=float(shift), **self.options
            )
        return self._memo[key]

    def attempt(
        self, obstacles: Sequence[Capsule], shift: float, reflected: bool = False
    ) -> Attempt:
        """The attempt at ``shift`` with its distances to ``obstacles``."""
        result = self(shift, reflected)
        axes = ClearanceFunction([Capsule(o.a, o.b, 0.0) for o in obstacles], 0.0)
        gaps, _ = axes.per_obstacle(np.asarray(result.joints))
        return Attempt(float(shift), bool(reflected), result, tuple(float(g) for g in gaps))


def _radii(scene: Scene) -> tuple[float, ...]:
    return tuple(float(o.radius) for o in scene.obstacles)


@dataclass(frozen=True)
class SceneRun:
    """A reading's attempts on one of the paper's scenes.

    Attributes:
        scene: The scene (its radii are the ones judged at).
        reading: The reading.
        attempts: One per shift the paper names for the scene (two for (a), three for (b)).
    """

    scene: Scene
    reading: Reading
    attempts: tuple[Attempt, ...]

    @property
    def rejected(self) -> int | None:
        """Attempts rejected before the first success at the scene's radii (None: none won)."""
        return first_free(self.attempts, _radii(self.scene), self.scene.link_radius)

    @property
    def matches_paper(self) -> bool:
        """Whether the outcome is the paper's (Fig. 10's caption)."""
        return self.rejected == PAPER_REJECTED.get(self.scene.name)


@dataclass(frozen=True)
class RadiusBand:
    """Obstacles of equal radius in ``[low, high)``: what each scene's attempts give.

    Attributes:
        low: Smallest obstacle radius of the band [link units].
        high: Largest (excluded) [link units].
        rejected: Per scene, attempts rejected before the first success (None: none won).
        matches: Whether every scene's outcome is the paper's.
    """

    low: float
    high: float
    rejected: tuple[int | None, ...]
    matches: bool


def radius_bands(
    runs: Sequence[SceneRun], link_radius: float, r_max: float = RADIUS_MAX
) -> tuple[RadiusBand, ...]:
    """The outcome of ``runs`` (one reading, its scenes) as obstacles of one radius grow.

    An attempt's verdict changes only where a gap crosses zero, at radius ``distance -
    link_radius``; between two such radii every outcome is constant, so the bands are exact.
    """
    cuts = {0.0, r_max}
    for run in runs:
        for attempt in run.attempts:
            cuts.update(d - link_radius for d in attempt.distances if 0 < d - link_radius < r_max)
    edges = sorted(cuts)
    bands: list[RadiusBand] = []
    for low, high in zip(edges, edges[1:], strict=False):
        mid = 0.5 * (low + high)
        rejected = tuple(
            first_free(run.attempts, [mid] * len(run.scene.obstacles), link_radius) for run in runs
        )
        matches = all(
            r == PAPER_REJECTED.get(run.scene.name) for r, run in zip(rejected, runs, strict=True)
        )
        if bands and bands[-1].rejected == rejected:
            bands[-1] = RadiusBand(bands[-1].low, high, rejected, matches)
        else:
            bands.append(RadiusBand(low, high, rejected, matches))
    return tuple(bands)


def _unequal_box(
    runs: Sequence[SceneRun], link_radius: float
) -> tuple[float, float, float, float] | None:
    """Where unequal disc radii give the paper's outcome in every scene of one reading.

    Returns:
        The bounding box (r1 low, r1 high, r2 low, r2 high) [link units] of the grid points
        (step :data:`RADIUS_STEP`) that do, or None.
    """
    grid = np.arange(0.0, RADIUS_MAX + 1e-9, RADIUS_STEP)
    hits = [
        (r1, r2)
        for r1 in grid
        for r2 in grid
        if all(
            first_free(run.attempts, (r1, r2)[: len(run.scene.obstacles)], link_radius)
            == PAPER_REJECTED.get(run.scene.name)
            for run in runs
        )
    ]
    if not hits:
        return None
    r1s, r2s = zip(*hits, strict=True)
    return float(min(r1s)), float(max(r1s)), float(min(r2s)), float(max(r2s))


def curve_lengths(
    start: np.ndarray, target: np.ndarray, shift: float, n: int, k: int
) -> tuple[float, float]:
    """Shortest and longest curve over the paper's ``k`` levels of P1 at this shift [link units].

    The length is the paper's own estimate (section III.D, step 2), the polyline through ``n``
    equally spaced curve parameters. Joints sit on the curve at chord distances, and a chord is
    never longer than its arc, so a level whose curve is shorter than the chain cannot hold it.
    """
    x1, y1 = float(start[-1, 0]) + shift, float(start[-1, 1])
    t = np.linspace(0.0, 1.0, n)
    lengths = []
    for y in np.linspace(float(start[0, 1]), y1, k):
        points = quadratic_bezier([start[0], (x1, y), target], t)
        lengths.append(float(np.hypot(*np.diff(points, axis=0).T).sum()))
    return min(lengths), max(lengths)


@dataclass(frozen=True)
class ObstacleStudy:
    """Everything :func:`run_obstacles` measured.

    Attributes:
        options: The paper mode's options (n, k).
        runs: One per reading and scene, readings in the order of :data:`READINGS`.
        sweep: Scene (b)'s attempts over :data:`SWEEP_SHIFTS` (distances to both discs).
        lengths: Shift -> (shortest, longest) curve over the levels, for every reading's shift.
        bands: Reading key -> :func:`radius_bands` over the sum of the discs' common radius
            and the link radius (only the sum decides a disc-link contact).
        unequal: Reading key -> the bounding box of unequal sums (disc radius + link radius)
            that give the paper's outcome in both scenes (s1 low, s1 high, s2 low, s2 high),
            or None.
    """

    options: Mapping[str, Any]
    runs: tuple[SceneRun, ...]
    sweep: tuple[Attempt, ...]
    lengths: Mapping[float, tuple[float, float]]
    bands: Mapping[str, tuple[RadiusBand, ...]]
    unequal: Mapping[str, tuple[float, float, float, float] | None]

    def reading_runs(self, key: str) -> tuple[SceneRun, ...]:
        """The runs of one reading, scenes in order."""
        return tuple(run for run in self.runs if run.reading.key == key)


def run_obstacles(
    options: Mapping[str, Any], *, sweep: Sequence[float] = SWEEP_SHIFTS
) -> ObstacleStudy:
    """Measure the paper's obstacle procedure in its own mode (``options``: n and k).

    Raises:
        ValueError: The paper's scenes differ in start pose or target (they share both).
    """
    first = PAPER_OBSTACLE_SCENES[0]
    for scene in PAPER_OBSTACLE_SCENES:
        same = np.array_equal(scene.joints, first.joints)
        if not (same and np.array_equal(scene.target, first.target)):
            raise ValueError(f"scene {scene.name}: expected the start and target of {first.name}")
    solves = Solves(first.joints, first.target, options)
    runs = tuple(
        SceneRun(
            scene,
            reading,
            tuple(
                solves.attempt(scene.obstacles, s)
                for s in reading.shifts[: PAPER_REJECTED[scene.name] + 1]
            ),
        )
        for reading in READINGS
        for scene in PAPER_OBSTACLE_SCENES
    )
    widest = max(PAPER_OBSTACLE_SCENES, key=lambda s: len(s.obstacles))
    swept = tuple(solves.attempt(widest.obstacles, s) for s in sweep)
    n, k = int(options.get("n", 4101)), int(options.get("k", 800))
    shifts = sorted({s for reading in READINGS for s in reading.shifts})
    lengths = {s: curve_lengths(first.joints, first.target, s, n, k) for s in shifts}
    study_runs = {r.key: tuple(run for run in runs if run.reading is r) for r in READINGS}
    return ObstacleStudy(
        dict(options),
        runs,
        swept,
        lengths,
        # Link radius 0: the bands and boxes are over radius sums, disc radius + link radius.
        {key: radius_bands(rs, 0.0) for key, rs in study_runs.items()},
        {key: _unequal_box(rs, 0.0) for key, rs in study_runs.items()},
    )


def reading_verdict(study: ObstacleStudy) -> dict[str, Any]:
    """What the measurements say about the paper's words, as data for the report.

    Returns:
        ``reproduces``: reading keys whose outcome is the paper's in every scene at our radii;
        ``scene``: scene name -> reading keys that reproduce that scene at our radii;
        ``windows``: reading key -> equal-radius bands [link units] that reproduce both scenes.
    """
    scenes = [s.name for s in PAPER_OBSTACLE_SCENES]
    per_scene = {
        name: [r.reading.key for r in study.runs if r.scene.name == name and r.matches_paper]
        for name in scenes
    }
    both = [r.key for r in READINGS if all(r.key in per_scene[name] for name in scenes)]
    windows = {
        key: [(b.low, b.high) for b in bands if b.matches] for key, bands in study.bands.items()
    }
    return {"reproduces": both, "scene": per_scene, "windows": windows}
