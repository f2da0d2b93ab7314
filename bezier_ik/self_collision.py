"""Self-collision of a pose: the gap between non-adjacent link capsules.

Links are capsules of ``link_radius`` around the segments between consecutive joints. Adjacent
links share a joint and always touch there, so only non-adjacent pairs (links ``i`` and ``j``
with ``j >= i + 2``) count: the self-clearance of a pose is the smallest distance between two
such segments minus twice the link radius, ``inf`` for chains of fewer than three links.

A pose is free of self-collision when its self-clearance is positive: with ``link_radius > 0``
the capsules do not overlap, with ``link_radius = 0`` the segments neither cross nor touch (a
crossing is a distance of exactly 0, so the strict rule is the only one that rejects it).

The check runs on every solve, so the small chains IK deals with are measured in Python floats
(numpy's per-call overhead exceeds the arithmetic there) and pairs whose bounding discs are
already farther apart than the closest pair so far are skipped; long chains are vectorised.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from .chain import as_joints
from .obstacles import as_link_radius, segment_distances

__all__ = ["closest_pair", "self_clearance"]

_VECTORISE_LINKS = 40
"""Chains with more links than this are measured with numpy (the pair count grows as n^2)."""


def _link_table(rows: list[list[float]]) -> list[tuple[float, ...]]:
    """Per link: ends, direction, squared length, midpoint and half length (Python floats)."""
    links = []
    for (px, py), (qx, qy) in zip(rows, rows[1:], strict=False):
        ux, uy = qx - px, qy - py
        uu = ux * ux + uy * uy
        links.append(
            (px, py, qx, qy, ux, uy, uu, px + 0.5 * ux, py + 0.5 * uy, 0.5 * math.sqrt(uu))
        )
    return links


def closest_pair(rows: list[list[float]]) -> tuple[float, int, int]:
    """Smallest distance between non-adjacent link segments and the pair attaining it.

    Args:
        rows: Joint positions as Python floats, ``joints.tolist()`` of an (m, 2) pose.

    Returns:
        ``(distance, i, j)`` with ``j >= i + 2``; ``(inf, -1, -1)`` for fewer than three links.
    """
    n = len(rows) - 1
    if n < 3:
        return math.inf, -1, -1
    if n > _VECTORISE_LINKS:
        return _closest_pair_numpy(np.asarray(rows, dtype=float))
    links = _link_table(rows)
    hypot = math.hypot
    best, best2, bi, bj = math.inf, math.inf, -1, -1
    for i in range(n - 2):
        px, py, qx, qy, ux, uy, uu, xi, yi, hi = links[i]
        for j in range(i + 2, n):
            ax, ay, bx, by, vx, vy, vv, xj, yj, hj = links[j]
            # Each link lies within half its length of its midpoint: a lower bound that skips
            # most pairs of a spread-out arm once a close pair is known.
            if hypot(xi - xj, yi - yj) - hi - hj >= best:
                continue
            d1 = ux * (ay - py) - uy * (ax - px)
            d2 = ux * (by - py) - uy * (bx - px)
            if d1 * d2 < 0.0:
                d3 = vx * (py - ay) - vy * (px - ax)
                d4 = vx * (qy - ay) - vy * (qx - ax)
                if d3 * d4 < 0.0:
                    return 0.0, i, j  # the segments cross
            # Otherwise the distance is attained at an endpoint: four endpoint-to-segment
            # squared distances, unrolled (a helper call per endpoint doubled the cost).
            d = best2
            ex, ey = px - ax, py - ay
            t = ex * vx + ey * vy
            if t > 0.0:
                if t >= vv:
                    ex, ey = ex - vx, ey - vy
                else:
                    t /= vv
                    ex, ey = ex - t * vx, ey - t * vy
            e = ex * ex + ey * ey
            if e < d:  # noqa: PLR1730 (a builtin call per endpoint costs 10 % here)
                d = e
            ex, ey = qx - ax, qy - ay
            t = ex * vx + ey * vy
            if t > 0.0:
                if t >= vv:
                    ex, ey = ex - vx, ey - vy
                else:
                    t /= vv
                    ex, ey = ex - t * vx, ey - t * vy
            e = ex * ex + ey * ey
            if e < d:  # noqa: PLR1730 (a builtin call per endpoint costs 10 % here)
                d = e
            ex, ey = ax - px, ay - py
            t = ex * ux + ey * uy
            if t > 0.0:
                if t >= uu:
                    ex, ey = ex - ux, ey - uy
                else:
                    t /= uu
                    ex, ey = ex - t * ux, ey - t * uy
            e = ex * ex + ey * ey
            if e < d:  # noqa: PLR1730 (a builtin call per endpoint costs 10 % here)
                d = e
            ex, ey = bx - px, by - py
            t = ex * ux + ey * uy
            if t > 0.0:
                if t >= uu:
                    ex, ey = ex - ux, ey - uy
                else:
                    t /= uu
                    ex, ey = ex - t * ux, ey - t * uy
            e = ex * ex + ey * ey
            if e < d:  # noqa: PLR1730 (a builtin call per endpoint costs 10 % here)
                d = e
            if d < best2:
                best2, best, bi, bj = d, math.sqrt(d), i, j
    return best, bi, bj


def _closest_pair_numpy(joints: np.ndarray) -> tuple[float, int, int]:
    n = len(joints) - 1
    i, j = np.triu_indices(n, k=2)
    d = segment_distances(joints[i], joints[i + 1], joints[j], joints[j + 1])
    k = int(np.argmin(d))
    return float(d[k]), int(i[k]), int(j[k])


def self_clearance(joints: npt.ArrayLike, link_radius: float = 0.0) -> float:
    """Smallest gap between non-adjacent link capsules of a pose [link units].

    Args:
        joints: A pose (m, 2) [link units].
        link_radius: Radius of the link capsules, >= 0 [link units].

    Returns:
        The gap; negative when two capsules overlap, 0 when two segments (``link_radius``
        0) cross or touch, ``inf`` for chains of fewer than three links.

    Raises:
        InvalidChainError: Bad joints.
        InvalidObstacleError: Negative or non-finite ``link_radius``.
    """
    pose = as_joints(joints)
    radius = as_link_radius(link_radius)
    return closest_pair(pose.tolist())[0] - 2.0 * radius
