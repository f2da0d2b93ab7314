"""Poses of many rows as ``solve`` places them, and their tip error and link drift, bit for bit.

The boundary poses (:func:`bezier_ik.families.straight_candidate` and
:func:`~bezier_ik.families.folded_candidate`) and the paper's parabola pose
(:func:`bezier_ik.quadratic._quadratic_pose`) over rows, with the same operations in the same
order as the scalar code, so that each row's joints are ``solve``'s to the last bit. The
circular arc's pose is :func:`bezier_ik.batch_arc.arc_pose`. :func:`tip_and_drift` is the tip
error and link drift of :func:`bezier_ik.problem.finish` with ``math.hypot``'s own algorithm
(:func:`bezier_ik.batch_libm.hypot`).
"""

from __future__ import annotations

import numpy as np

from .batch_frame import Rows, world
from .batch_libm import hypot

__all__ = ["folded_pose", "parabola_pose", "straight_pose", "tip_and_drift"]


def _links(rows: Rows) -> np.ndarray:
    """Link lengths (k, n): each row's, or the shared chain's broadcast [link units]."""
    return rows.link_array()


def straight_pose(rows: Rows) -> np.ndarray:
    """The chain stretched from the base toward the target (k, m, 2) (``stretched_pose``)."""
    offsets = np.zeros((len(rows), rows.n_links + 1))
    offsets[:, 1:] = np.cumsum(_links(rows), axis=1)  # sequential sums, as np.cumsum of one row
    return _along(rows, offsets)


def folded_pose(rows: Rows) -> np.ndarray:
    """The chain folded flat toward the target (k, m, 2): the longest link out, the rest back."""
    links = _links(rows)
    signs = -np.ones_like(links)
    signs[np.arange(len(rows)), np.argmax(links, axis=1)] = 1.0
    offsets = np.zeros((len(rows), rows.n_links + 1))
    offsets[:, 1:] = np.cumsum(signs * links, axis=1)
    return _along(rows, offsets)


def _along(rows: Rows, offsets: np.ndarray) -> np.ndarray:
    """``base + offsets[:, None] * u`` per row: points on the base->target line."""
    joints = np.empty((len(rows), offsets.shape[1], 2))
    joints[..., 0] = rows.ox[:, None] + offsets * rows.ux[:, None]
    joints[..., 1] = rows.oy[:, None] + offsets * rows.uy[:, None]
    return joints


def parabola_pose(
    rows: Rows, side: np.ndarray, height: np.ndarray, ts: list[np.ndarray]
) -> tuple[np.ndarray, np.ndarray]:
    """Joints (k, m, 2) and control points (k, 3, 2) on each row's parabola (P1 centred).

    Args:
        rows: The rows.
        side: Bend side per row (+1 left, -1 right).
        height: P1's height per row [link units].
        ts: Curve parameter of each joint, one array per joint.
    """
    dist = rows.dist
    px = 0.5 * dist
    joints = np.empty((len(rows), len(ts), 2))
    for j, t in enumerate(ts):
        b = 2 * t * (1 - t)
        x, y = world(rows, side, b * px + t * t * dist, b * height)
        joints[:, j, 0], joints[:, j, 1] = x, y
    joints[:, 0, 0], joints[:, 0, 1] = rows.ox, rows.oy  # the base is fixed exactly
    control = np.empty((len(rows), 3, 2))
    cx, cy = world(rows, side, px, height)
    control[:, 0, 0], control[:, 0, 1] = rows.ox, rows.oy
    control[:, 1, 0], control[:, 1, 1] = cx, cy
    control[:, 2, 0], control[:, 2, 1] = rows.tx, rows.ty
    return joints, control


def tip_and_drift(rows: Rows, joints: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Tip-to-target distance and largest |link length - given length| per row [link units]."""
    xs = np.ascontiguousarray(joints[:, :, 0].T)  # (m, k): one contiguous row per joint
    ys = np.ascontiguousarray(joints[:, :, 1].T)
    error = hypot(xs[-1] - rows.tx, ys[-1] - rows.ty)
    drift = np.zeros(len(rows))
    for i, given in enumerate(rows.lengths):
        gap = hypot(xs[i + 1] - xs[i], ys[i + 1] - ys[i])
        gap -= given
        np.abs(gap, out=gap)
        drift = gap if i == 0 else np.where(gap > drift, gap, drift)  # max() keeps the first
    return error, drift
