"""Measuring many poses at once: tip error, link drift, clearance, and the status rule.

The vectorised twin of :func:`bezier_ik.problem.finish`, for batch backends: the same
measures (|tip - target|, the largest |link length - given length|, the smallest gap between
a link capsule and an obstacle, the floor's gap ignoring the base joint, which stands on it)
and the same order of statuses, so that a vectorised row and the reference row it replaces
get the same status from the same pose. Values agree with ``finish`` to a few ulps (numpy's
``hypot`` for Python's), not bit for bit.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .batch_result import STATUS_CODES
from .obstacles import Capsule, Floor, Obstacle, segment_distances
from .result import Status

__all__ = ["clearances", "measure", "self_clearances", "status_codes"]

_PASS_ROWS = 4096
# Rows per pass of the capsule distances: their temporaries are ~40 floats per row, link and
# capsule, so a pass stays within a few MB whatever the chunk size.


def clearances(
    joints: np.ndarray, obstacles: Sequence[Obstacle], link_radius: float = 0.0
) -> np.ndarray:
    """Smallest link-obstacle gap of each pose (k,) [link units]; ``inf`` without obstacles.

    Args:
        joints: Poses (k, m, 2) [link units].
        obstacles: Validated capsules and floors.
        link_radius: Radius of the link capsules [link units].
    """
    gap = np.full(len(joints), np.inf)
    floors = [o.height for o in obstacles if isinstance(o, Floor)]
    if floors and joints.shape[1] > 1:
        gap = joints[:, 1:, 1].min(axis=1) - link_radius - max(floors)
    capsules = [o for o in obstacles if isinstance(o, Capsule)]
    if not capsules:
        return gap
    a = np.array([c.a for c in capsules])[None, None]  # (1, 1, K, 2)
    b = np.array([c.b for c in capsules])[None, None]
    reach = np.array([c.radius for c in capsules]) + link_radius
    for start in range(0, len(joints), _PASS_ROWS):
        rows = slice(start, start + _PASS_ROWS)
        p, q = joints[rows, :-1, None, :], joints[rows, 1:, None, :]
        nearest = segment_distances(p, q, a, b).min(axis=1)  # (rows, K): nearest link
        gap[rows] = np.minimum(gap[rows], (nearest - reach).min(axis=1))
    return gap


def _point_segment_squared(px, py, ax, ay, abx, aby, denom) -> np.ndarray:
    """Squared distances from points ``p`` to segments ``a``-``a + ab`` (1-D columns).

    ``clip((ap . ab) / denom, 0, 1)`` (0 where ``denom`` is not positive), then ``|ap - t ab|^2``,
    in place in that order.
    """
    apx, apy = px - ax, py - ay
    t = apx * abx
    tmp = apy * aby
    t += tmp
    with np.errstate(divide="ignore", invalid="ignore"):
        t /= denom
        np.clip(t, 0.0, 1.0, out=t)
    if denom.size and not denom.min() > 0.0:
        t[~(denom > 0.0)] = 0.0
    np.multiply(t, abx, out=tmp)
    apx -= tmp  # dx = apx - t abx
    np.multiply(t, aby, out=tmp)
    apy -= tmp
    apx *= apx
    apy *= apy
    apx += apy
    return apx


def self_clearances(joints: np.ndarray, link_radius: float = 0.0) -> np.ndarray:
    """Smallest gap between non-adjacent link capsules of each pose (k,) [link units].

    The vectorised :func:`bezier_ik.self_clearance` (to a few ulps: squared distances on
    contiguous coordinate columns, one square root at the end): 0 where two segments cross or
    touch with ``link_radius`` 0, negative where capsules overlap, ``inf`` below three links.
    """
    links = joints.shape[1] - 1
    best = np.full(len(joints), np.inf)
    if links < 3:
        return best
    xs = np.ascontiguousarray(joints[:, :, 0].T)  # (m, k): one contiguous row per joint
    ys = np.ascontiguousarray(joints[:, :, 1].T)
    ux = [xs[j + 1] - xs[j] for j in range(links)]
    uy = [ys[j + 1] - ys[j] for j in range(links)]
    uu = [ux[j] * ux[j] + uy[j] * uy[j] for j in range(links)]
    for i in range(links):
        for j in range(i + 2, links):
            # In the plane the distance is 0 (a crossing) or at an end of one of the two.
            ends = ((j, i), (j + 1, i), (i, j), (i + 1, j))  # (point, segment)
            d = None
            for k, g in ends:
                far = _point_segment_squared(xs[k], ys[k], xs[g], ys[g], ux[g], uy[g], uu[g])
                d = far if d is None else np.minimum(d, far, out=d)
            # The segments cross: each one's ends on opposite sides of the other.
            d1 = ux[i] * (ys[j] - ys[i]) - uy[i] * (xs[j] - xs[i])
            d2 = ux[i] * (ys[j + 1] - ys[i]) - uy[i] * (xs[j + 1] - xs[i])
            d3 = ux[j] * (ys[i] - ys[j]) - uy[j] * (xs[i] - xs[j])
            d4 = ux[j] * (ys[i + 1] - ys[j]) - uy[j] * (xs[i + 1] - xs[j])
            crossing = (d1 * d2 < 0.0) & (d3 * d4 < 0.0)
            best = np.minimum(best, np.where(crossing, 0.0, d))
    return np.sqrt(best) - 2.0 * link_radius


def measure(
    joints: np.ndarray,
    targets: np.ndarray,
    lengths: np.ndarray,
    obstacles: Sequence[Obstacle],
    link_radius: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Tip error, link drift and clearance of each pose, as ``finish`` measures them.

    Args:
        joints: Poses (k, m, 2) [link units].
        targets: Targets (k, 2) [link units].
        lengths: Given link lengths (k, m-1), or (m-1,) shared [link units].
        obstacles: Validated obstacles.
        link_radius: Radius of the link capsules [link units].

    Returns:
        ``(error, link_error, clearance)``, each (k,) [link units].
    """
    tip = joints[:, -1]
    error = np.hypot(tip[:, 0] - targets[:, 0], tip[:, 1] - targets[:, 1])
    step = np.diff(joints, axis=1)
    drift = np.abs(np.hypot(step[..., 0], step[..., 1]) - lengths).max(axis=1)
    return error, drift, clearances(joints, obstacles, link_radius)


def status_codes(
    error: np.ndarray,
    drift: np.ndarray,
    gap: np.ndarray,
    tol: np.ndarray | float,
    *,
    unreachable: np.ndarray,
    converged: np.ndarray,
    min_clearance: float = 0.0,
    self_gap: np.ndarray | None = None,
    touching: np.ndarray | None = None,
) -> np.ndarray:
    """Status codes (k,) int8 by ``finish``'s rule, in its order.

    UNREACHABLE first; then NOT_CONVERGED unless converged with tip and links within ``tol``;
    then BLOCKED unless the pose is admissible (:mod:`bezier_ik.admissible`: the clearance at
    least ``min_clearance``, a positive ``self_gap``, not ``touching`` — a target within two
    link radii of the base of a chain of three or more links; a NaN measure proves nothing);
    else REACHED.
    """
    close = converged & (error <= tol) & (drift <= tol)
    free = gap >= min_clearance
    if self_gap is not None:
        free &= self_gap > 0.0
    if touching is not None:
        free &= ~touching
    code = STATUS_CODES
    return np.select(
        [unreachable, ~close, ~free],
        [code[Status.UNREACHABLE], code[Status.NOT_CONVERGED], code[Status.BLOCKED]],
        default=code[Status.REACHED],
    ).astype(np.int8)
