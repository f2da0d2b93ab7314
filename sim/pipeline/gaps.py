"""Distances between segments and from points to segments: Python floats and numpy arrays.

The exact capsule geometry of :mod:`bezier_ik.obstacles` (crossing segments are 0 apart, else
the distance is attained at an endpoint), written for the path checker's two uses
(:mod:`sim.pipeline.clearance`): one configuration at a time in Python floats, with the clamp
and the minimum as comparisons (its innermost loop), and many at once in numpy without the
library's stacking.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["point_to_segment", "segment_distances", "segment_to_segment"]


def point_to_segment(px: float, py: float, ax: float, ay: float, bx: float, by: float) -> float:
    """Distance from point p to segment a-b, in Python floats.

    The arithmetic of :func:`bezier_ik.obstacles._point_segment`, bit for bit, with the clamp
    written as comparisons (the planner's innermost call).
    """
    abx, aby = bx - ax, by - ay
    apx, apy = px - ax, py - ay
    denom = abx * abx + aby * aby
    t = 0.0
    if denom > 0.0:
        t = (apx * abx + apy * aby) / denom
        if t > 1.0:
            t = 1.0
        elif not t > 0.0:
            t = 0.0
    return math.hypot(apx - t * abx, apy - t * aby)


def segment_to_segment(
    px: float, py: float, qx: float, qy: float, ax: float, ay: float, bx: float, by: float
) -> float:
    """Distance between segments p-q and a-b: :func:`bezier_ik.obstacles._segment_distance`."""
    ux, uy, vx, vy = qx - px, qy - py, bx - ax, by - ay
    if (ux * (ay - py) - uy * (ax - px)) * (ux * (by - py) - uy * (bx - px)) < 0.0 and (
        vx * (py - ay) - vy * (px - ax)
    ) * (vx * (qy - ay) - vy * (qx - ax)) < 0.0:
        return 0.0
    # Comparisons, not min() calls: this is the planner's innermost loop.
    d = point_to_segment(px, py, ax, ay, bx, by)
    e = point_to_segment(qx, qy, ax, ay, bx, by)
    if e < d:  # noqa: PLR1730
        d = e
    e = point_to_segment(ax, ay, px, py, qx, qy)
    if e < d:  # noqa: PLR1730
        d = e
    e = point_to_segment(bx, by, px, py, qx, qy)
    return e if e < d else d


def _point_segment(px, py, ax, ay, dx, dy, dd):  # noqa: ANN001, ANN202 (hot path: arrays)
    """Distances from points p to segments a + t d (|d|^2 = dd), all arrays broadcast."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.clip(np.where(dd > 0.0, ((px - ax) * dx + (py - ay) * dy) / dd, 0.0), 0.0, 1.0)
    return np.hypot(px - ax - t * dx, py - ay - t * dy)


def segment_distances(p: np.ndarray, q: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances between segments p-q and a-b (arrays of points, last axis x-y, broadcast).

    The same rule as :func:`bezier_ik.obstacles.segment_distances` (crossing segments are 0
    apart, else the distance is attained at an endpoint), without its stacking: this runs in
    the planner's innermost loop.
    """
    px, py, qx, qy = p[..., 0], p[..., 1], q[..., 0], q[..., 1]
    ax, ay, bx, by = a[..., 0], a[..., 1], b[..., 0], b[..., 1]
    ux, uy, vx, vy = qx - px, qy - py, bx - ax, by - ay
    uu, vv = ux * ux + uy * uy, vx * vx + vy * vy
    on_ab = np.minimum(
        _point_segment(px, py, ax, ay, vx, vy, vv), _point_segment(qx, qy, ax, ay, vx, vy, vv)
    )
    on_pq = np.minimum(
        _point_segment(ax, ay, px, py, ux, uy, uu), _point_segment(bx, by, px, py, ux, uy, uu)
    )
    d = np.minimum(on_ab, on_pq)
    d1 = ux * (ay - py) - uy * (ax - px)
    d2 = ux * (by - py) - uy * (bx - px)
    d3 = vx * (py - ay) - vy * (px - ax)
    d4 = vx * (qy - ay) - vy * (qx - ax)
    return np.where((d1 * d2 < 0.0) & (d3 * d4 < 0.0), 0.0, d)
