"""Obstacles in the arm's plane: capsules and the floor, and the clearance of a pose.

A :class:`Capsule` is a segment ``a``-``b`` swept by a disc of ``radius`` (``a == b`` is a
disc, the paper's round obstacle). Links are capsules of ``link_radius`` around the segments
between consecutive joints, so the clearance of a pose is an exact capsule-capsule gap.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .errors import InvalidChainError, InvalidObstacleError

__all__ = [
    "Capsule",
    "ClearanceFunction",
    "Floor",
    "Obstacle",
    "as_link_radius",
    "as_obstacles",
    "clearance",
    "link_clearances",
    "point_segment_distance",
    "segment_distances",
]


_MAX_COORDINATE = 1e100


def _point(value: npt.ArrayLike, name: str) -> np.ndarray:
    try:
        array = np.array(value, dtype=float, copy=True)
    except (TypeError, ValueError) as exc:
        raise InvalidObstacleError(f"{name}: expected a 2-D point, got {value!r}", value) from exc
    if array.shape != (2,) or not np.all(np.isfinite(array)):
        raise InvalidObstacleError(
            f"{name}: expected a finite 2-D point of shape (2,), got {value!r}", value
        )
    if np.abs(array).max() > _MAX_COORDINATE:
        # Squared distances of larger coordinates overflow double precision.
        raise InvalidObstacleError(
            f"{name}: expected coordinates within +-{_MAX_COORDINATE:g}, got {value!r}", value
        )
    array.setflags(write=False)
    return array


@dataclass(frozen=True, eq=False)
class Capsule:
    """A capsule obstacle: segment ``a``-``b`` with a radius; ``a == b`` is a disc.

    Attributes:
        a: First end of the axis (2,) [link units].
        b: Second end of the axis (2,) [link units].
        radius: Radius, >= 0 [link units].
    """

    a: np.ndarray
    b: np.ndarray
    radius: float

    def __init__(self, a: npt.ArrayLike, b: npt.ArrayLike, radius: float) -> None:
        object.__setattr__(self, "a", _point(a, "Capsule.a"))
        object.__setattr__(self, "b", _point(b, "Capsule.b"))
        try:
            r = float(radius)
        except (TypeError, ValueError) as exc:
            raise InvalidObstacleError(
                f"Capsule.radius: expected a number >= 0, got {radius!r}", radius
            ) from exc
        if not np.isfinite(r) or r < 0 or r > _MAX_COORDINATE:
            raise InvalidObstacleError(
                f"Capsule.radius: expected a finite number >= 0 (at most {_MAX_COORDINATE:g}), "
                f"got {radius!r}",
                radius,
            )
        object.__setattr__(self, "radius", r)

    @classmethod
    def disc(cls, center: npt.ArrayLike, radius: float) -> Capsule:
        """A round obstacle (the paper's): a capsule of zero axis length."""
        return cls(center, center, radius)

    @property
    def is_disc(self) -> bool:
        """Whether the axis has zero length."""
        return bool(np.array_equal(self.a, self.b))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Capsule):
            return NotImplemented
        return (
            np.array_equal(self.a, other.a)
            and np.array_equal(self.b, other.b)
            and self.radius == other.radius
        )

    def __hash__(self) -> int:
        return hash((tuple(self.a), tuple(self.b), self.radius))

    def __repr__(self) -> str:
        a, b = (tuple(float(v) for v in p) for p in (self.a, self.b))
        return f"Capsule(a={a}, b={b}, radius={self.radius})"


@dataclass(frozen=True)
class Floor:
    """The ground: everything below ``height`` (paper y) is solid.

    The base joint stands on the floor; its own contact is not a collision.

    Attributes:
        height: Height of the floor surface [link units].
    """

    height: float = 0.0

    def __post_init__(self) -> None:
        try:
            height = float(self.height)
        except (TypeError, ValueError):
            height = math.nan
        if isinstance(self.height, bool) or not math.isfinite(height):
            raise InvalidObstacleError(
                f"Floor.height: expected a finite number, got {self.height!r}", self.height
            )
        object.__setattr__(self, "height", height)


Obstacle = Capsule | Floor


def as_obstacles(obstacles: Iterable[object] | None) -> tuple[Obstacle, ...]:
    """Validate a collection of obstacles.

    Raises:
        InvalidObstacleError: An item is neither a :class:`Capsule` nor a :class:`Floor`.
    """
    if obstacles is None or (type(obstacles) is tuple and not obstacles):
        return ()
    if isinstance(obstacles, Obstacle):
        return (obstacles,)
    try:
        items = tuple(obstacles)
    except TypeError as exc:
        raise InvalidObstacleError(
            f"obstacles: expected an iterable of Capsule or Floor, got {obstacles!r}", obstacles
        ) from exc
    for item in items:
        if not isinstance(item, Obstacle):
            raise InvalidObstacleError(
                f"obstacles: expected Capsule or Floor items, got {type(item).__name__}: {item!r}",
                item,
            )
    return items


def point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances from points ``p`` to segments ``a``-``b`` (broadcast over leading axes)."""
    ab = b - a
    ap = p - a
    denom = ab[..., 0] ** 2 + ab[..., 1] ** 2
    dot = ap[..., 0] * ab[..., 0] + ap[..., 1] * ab[..., 1]
    t = np.clip(np.divide(dot, denom, out=np.zeros_like(dot), where=denom > 0), 0.0, 1.0)
    return np.hypot(ap[..., 0] - t * ab[..., 0], ap[..., 1] - t * ab[..., 1])


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def segment_distances(p: np.ndarray, q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Exact distances between segments ``p``-``q`` and ``a``-``b`` (broadcast).

    In the plane two segments either cross (distance 0) or their distance is attained at an
    endpoint of one of them; the four endpoint-to-segment distances are taken in one pass.
    """
    p, q, a, b = np.broadcast_arrays(p, q, a, b)
    points = np.stack([p, q, a, b])
    starts = np.stack([a, a, p, p])
    ends = np.stack([b, b, q, q])
    d = point_segment_distance(points, starts, ends).min(axis=0)
    d1 = _cross(q - p, a - p)
    d2 = _cross(q - p, b - p)
    d3 = _cross(b - a, p - a)
    d4 = _cross(b - a, q - a)
    crossing = (d1 * d2 < 0) & (d3 * d4 < 0)
    return np.where(crossing, 0.0, d)


def _point_segment(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    abx, aby = bx - ax, by - ay
    apx, apy = px - ax, py - ay
    denom = abx * abx + aby * aby
    t = 0.0
    if denom > 0.0:
        t = min(1.0, max(0.0, (apx * abx + apy * aby) / denom))
    return math.hypot(apx - t * abx, apy - t * aby)


def _segment_distance(
    px: float, py: float, qx: float, qy: float, ax: float, ay: float, bx: float, by: float
) -> float:
    """Distance between segments p-q and a-b in Python floats (same rule as the numpy one)."""
    d1 = (qx - px) * (ay - py) - (qy - py) * (ax - px)
    d2 = (qx - px) * (by - py) - (qy - py) * (bx - px)
    d3 = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
    d4 = (bx - ax) * (qy - ay) - (by - ay) * (qx - ax)
    if d1 * d2 < 0.0 and d3 * d4 < 0.0:
        return 0.0
    return min(
        _point_segment(px, py, ax, ay, bx, by),
        _point_segment(qx, qy, ax, ay, bx, by),
        _point_segment(ax, ay, px, py, qx, qy),
        _point_segment(bx, by, px, py, qx, qy),
    )


def link_clearances(
    joints: np.ndarray, obstacles: Sequence[Obstacle], link_radius: float = 0.0
) -> np.ndarray:
    """Gap between every link capsule and every obstacle, shape (links, obstacles).

    Negative entries are overlaps. The floor's entry for the first link ignores the base joint,
    which stands on the floor.
    """
    joints = np.asarray(joints, dtype=float)
    p, q = joints[:-1], joints[1:]
    out = np.empty((len(p), len(obstacles)))
    for k, obstacle in enumerate(obstacles):
        if isinstance(obstacle, Floor):
            low = np.minimum(p[:, 1], q[:, 1])
            low[0] = q[0, 1]
            out[:, k] = low - link_radius - obstacle.height
        else:
            out[:, k] = (
                segment_distances(p, q, obstacle.a, obstacle.b) - obstacle.radius - link_radius
            )
    return out


def as_link_radius(link_radius: object) -> float:
    """The link capsules' radius as a float [link units], checked: finite and >= 0.

    Raises:
        InvalidObstacleError: Not a number (a bool is not one), not finite, or negative.
    """
    try:
        radius = float(link_radius)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        radius = math.nan
    if isinstance(link_radius, bool) or not math.isfinite(radius) or radius < 0:
        raise InvalidObstacleError(
            f"link_radius: expected a finite number >= 0, got {link_radius!r}", link_radius
        )
    return radius


def clearance(
    joints: npt.ArrayLike, obstacles: Sequence[Obstacle], link_radius: float = 0.0
) -> float:
    """Smallest gap between a link capsule and an obstacle [link units]; ``inf`` if none.

    Args:
        joints: A pose (m, 2) [link units].
        obstacles: Capsules and floors.
        link_radius: Radius of the link capsules, >= 0 [link units].

    Raises:
        BezierIKError: Bad joints, obstacles or link radius (as for the solvers).
    """
    try:
        pose = np.array(joints, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidChainError(
            f"joints: expected an (m, 2) array, got {joints!r}", joints
        ) from exc
    if pose.ndim != 2 or pose.shape[0] < 2 or pose.shape[1] != 2 or not np.isfinite(pose).all():
        # A degenerate (zero-length) link is measurable; a malformed pose is not.
        raise InvalidChainError(
            f"joints: expected a finite (m, 2) array with m >= 2, got {joints!r}", joints
        )
    radius = as_link_radius(link_radius)
    items = as_obstacles(obstacles)
    if not items:
        return float("inf")
    return ClearanceFunction(items, radius)(pose)


class ClearanceFunction:
    """Clearance of many poses against one set of obstacles, vectorised over all capsules.

    Args:
        obstacles: Validated obstacles.
        link_radius: Radius of the link capsules [link units].
    """

    def __init__(self, obstacles: Sequence[Obstacle], link_radius: float = 0.0) -> None:
        capsules = [o for o in obstacles if isinstance(o, Capsule)]
        floors = [o.height for o in obstacles if isinstance(o, Floor)]
        self.link_radius = float(link_radius)
        if capsules:
            self.a = np.array([c.a for c in capsules]).reshape(-1, 2)
            self.b = np.array([c.b for c in capsules]).reshape(-1, 2)
            self.radius = np.array([c.radius for c in capsules])
        else:  # the floor alone (every solve of the harness): no arrays to gather
            self.a, self.b, self.radius = np.empty((0, 2)), np.empty((0, 2)), np.empty(0)
        self.floor = max(floors) if floors else None
        self.empty = not capsules and self.floor is None
        self._capsules = [
            (
                *c.a.tolist(),
                *c.b.tolist(),
                c.radius,
                *(0.5 * (c.a + c.b)).tolist(),
                0.5 * float(np.hypot(*(c.b - c.a))),
            )
            for c in capsules
        ]

    def per_obstacle(self, joints: np.ndarray) -> tuple[np.ndarray, float]:
        """Gaps (capsule count,) of the nearest link to each capsule, and the floor's gap."""
        p, q = joints[:-1, None, :], joints[1:, None, :]
        if len(self.radius):
            gaps = segment_distances(p, q, self.a[None], self.b[None]).min(axis=0)
            gaps = gaps - self.radius - self.link_radius
        else:
            gaps = np.empty(0)
        floor_gap = math.inf
        if self.floor is not None:
            # The base stands on the floor; every other joint (a link's lowest point is one of
            # its ends) must stay above it.
            floor_gap = float(joints[1:, 1].min()) - self.link_radius - self.floor
        return gaps, floor_gap

    def __call__(self, joints: np.ndarray) -> float:
        """Smallest gap of a pose (m, 2) [link units]; ``inf`` without obstacles."""
        if self.empty:
            return math.inf
        rows = joints.tolist()
        best = math.inf
        if self.floor is not None:
            best = min([y for _, y in rows[1:]]) - self.link_radius - self.floor
        if not self._capsules:
            return best  # the floor alone
        if len(rows) * len(self._capsules) > 256:  # large problems: vectorised
            gaps, _ = self.per_obstacle(joints)
            return min(best, float(gaps.min()))
        # Small problems (the usual case): Python floats beat numpy's per-call overhead.
        links = list(zip(rows, rows[1:], strict=False))
        for ax, ay, bx, by, r, cx, cy, half in self._capsules:
            reach = r + self.link_radius
            for (px, py), (qx, qy) in links:
                # The axis lies within `half` of its midpoint: a cheap lower bound first.
                near = _point_segment(cx, cy, px, py, qx, qy)
                if near - half - reach >= best:
                    continue
                if half == 0.0:
                    gap = near - reach  # a disc: exact already
                else:
                    gap = _segment_distance(px, py, qx, qy, ax, ay, bx, by) - reach
                best = min(best, gap)
        return best
