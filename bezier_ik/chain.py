"""Planar serial chains: validation, link lengths, angles, forward kinematics, reach.

A chain is given by its joint positions, an (m, 2) array: row 0 is the fixed base, row m-1
the end effector; link lengths are the distances between consecutive rows.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from .errors import InvalidChainError, InvalidTargetError

__all__ = [
    "absolute_angles",
    "as_joints",
    "as_lengths",
    "chain_and_lengths",
    "as_point",
    "checked_chain",
    "checked_point",
    "forward_kinematics",
    "link_lengths",
    "max_link_error",
    "reach_limits",
    "relative_angles",
    "stretched_pose",
]

# A link shorter than this fraction of the chain's length is treated as zero-length.
_MIN_LINK_FRACTION = 1e-9


def as_joints(joints: npt.ArrayLike, *, name: str = "joints") -> np.ndarray:
    """Validate joint positions and return them as a new float (m, 2) array.

    Args:
        joints: Joint positions, shape (m, 2) with m >= 2 [link units].
        name: Argument name used in error messages.

    Returns:
        A float64 copy of shape (m, 2).

    Raises:
        InvalidChainError: Wrong shape, fewer than two joints, NaN/inf, or a zero-length link.
    """
    return chain_and_lengths(joints, name=name)[0]


def chain_and_lengths(
    joints: npt.ArrayLike, *, name: str = "joints"
) -> tuple[np.ndarray, list[float]]:
    """:func:`as_joints`, also returning the link lengths as Python floats."""
    array, _, lengths, _ = checked_chain(joints, name=name)
    return array, lengths


def checked_chain(
    joints: npt.ArrayLike, *, name: str = "joints"
) -> tuple[np.ndarray, list[list[float]], list[float], float]:
    """:func:`chain_and_lengths`, with what its checks computed on the way.

    Returns:
        ``(array, rows, lengths, total)``: the (m, 2) copy, its rows as Python floats
        (``array.tolist()``), the link lengths and their sum (``math.fsum``) [link units].
    """
    try:
        array = np.array(joints, dtype=float, copy=True)
    except (TypeError, ValueError) as exc:
        raise InvalidChainError(
            f"{name}: expected an (m, 2) array of numbers, got {joints!r} ({exc})", joints
        ) from exc
    if array.ndim != 2 or array.shape[1] != 2:
        raise InvalidChainError(
            f"{name}: expected shape (m, 2) with m >= 2 joint positions, got shape {array.shape}",
            joints,
        )
    if array.shape[0] < 2:
        raise InvalidChainError(
            f"{name}: expected at least 2 joints (one link), got {array.shape[0]}", joints
        )
    rows = array.tolist()
    isfinite = math.isfinite
    largest = 0.0  # the largest |coordinate|, found on the way (every solve runs this)
    for i, (x, y) in enumerate(rows):
        if not (isfinite(x) and isfinite(y)):
            raise InvalidChainError(
                f"{name}: expected finite coordinates, got ({x}, {y}) at row {i}", joints
            )
        if abs(x) > largest:  # noqa: PLR1730 (max() calls cost more on this per-call path)
            largest = abs(x)
        if abs(y) > largest:  # noqa: PLR1730
            largest = abs(y)
    hypot = math.hypot
    lengths = [hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(rows, rows[1:], strict=False)]
    total = math.fsum(lengths)
    scale = max(largest, total, 1.0)
    bound = _MIN_LINK_FRACTION * scale
    for i, length in enumerate(lengths):
        if length <= bound:
            raise InvalidChainError(
                f"{name}: expected links of positive length, longer than {_MIN_LINK_FRACTION:g} x "
                f"the chain's scale "
                f"(max(|coordinate|, total length, 1) = {scale:.3g}), got length {length:.3g} "
                f"between joints {i} and {i + 1}",
                joints,
            )
    return array, rows, lengths, total


def as_point(point: npt.ArrayLike, *, name: str = "target") -> np.ndarray:
    """Validate a 2-D point and return it as a new float array of shape (2,).

    Raises:
        InvalidTargetError: Not two finite numbers.
    """
    return checked_point(point, name=name)[0]


def checked_point(
    point: npt.ArrayLike, *, name: str = "target"
) -> tuple[np.ndarray, tuple[float, float]]:
    """:func:`as_point`, also returning the point as Python floats ``(x, y)``."""
    try:
        array = np.array(point, dtype=float, copy=True)
    except (TypeError, ValueError) as exc:
        raise InvalidTargetError(
            f"{name}: expected a 2-D point (x, y), got {point!r} ({exc})", point
        ) from exc
    if array.shape != (2,):
        raise InvalidTargetError(
            f"{name}: expected a 2-D point of shape (2,), got shape {array.shape}", point
        )
    x, y = array.tolist()
    if not (math.isfinite(x) and math.isfinite(y)):
        raise InvalidTargetError(f"{name}: expected finite coordinates, got ({x}, {y})", point)
    return array, (x, y)


def _lengths(array: np.ndarray) -> list[float]:
    # Python floats: for the short chains IK deals with this beats numpy's per-call overhead.
    rows = array.tolist()
    return [math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(rows, rows[1:], strict=False)]


def link_lengths(joints: npt.ArrayLike) -> np.ndarray:
    """Link lengths of a chain, shape (m-1,) [link units].

    Raises:
        InvalidChainError: Not a valid chain (see :func:`as_joints`).
    """
    return np.array(chain_and_lengths(joints)[1])


def max_link_error(joints: npt.ArrayLike, lengths: npt.ArrayLike) -> float:
    """Largest |link length - expected length| of a pose [link units].

    ``joints`` may be ``joints.tolist()`` and ``lengths`` a list of floats already (the
    per-call path has them; the values are the same either way).
    """
    rows = joints if type(joints) is list else np.asarray(joints, dtype=float).tolist()
    expected = lengths if type(lengths) is list else np.asarray(lengths, dtype=float).tolist()
    if len(rows) - 1 != len(expected):
        raise ValueError(
            f"max_link_error: expected {len(rows) - 1} lengths (one per link), got {len(expected)}"
        )
    hypot = math.hypot
    worst = None
    for (ax, ay), (bx, by), e in zip(rows, rows[1:], expected, strict=False):
        gap = abs(hypot(bx - ax, by - ay) - e)
        if worst is None or gap > worst:  # max()'s rule, NaN included
            worst = gap
    if worst is None:
        raise ValueError("max_link_error: expected a pose of at least one link, got none")
    return worst


def as_lengths(lengths: npt.ArrayLike, *, name: str = "lengths") -> np.ndarray:
    """Validate link lengths: a non-empty 1-D array of finite positive numbers (a copy).

    Raises:
        InvalidChainError: Wrong shape, empty, NaN/inf, or a length <= 0.
    """
    try:
        array = np.array(lengths, dtype=float, copy=True)
    except (TypeError, ValueError) as exc:
        raise InvalidChainError(
            f"{name}: expected a 1-D array of positive numbers, got {lengths!r}", lengths
        ) from exc
    if array.ndim != 1 or array.size == 0:
        raise InvalidChainError(
            f"{name}: expected a non-empty 1-D array of link lengths, got shape {array.shape}",
            lengths,
        )
    if not (np.isfinite(array).all() and (array > 0).all()):
        raise InvalidChainError(
            f"{name}: expected finite positive link lengths, got {array.tolist()}", lengths
        )
    return array


def reach_limits(lengths: npt.ArrayLike) -> tuple[float, float]:
    """Inner and outer radius of the reachable annulus around the base.

    A planar chain reaches every distance in ``[max(0, 2 * l_max - L), L]``, where ``L`` is the
    sum of the link lengths and ``l_max`` the longest link.

    Returns:
        ``(r_min, r_max)`` [link units].

    Raises:
        InvalidChainError: Lengths that are not finite and positive.
    """
    array = as_lengths(lengths)
    total = float(array.sum())
    return max(0.0, 2.0 * float(array.max()) - total), total


def absolute_angles(joints: npt.ArrayLike) -> np.ndarray:
    """Direction of each link from the x axis, shape (m-1,) [rad].

    Raises:
        InvalidChainError: Not a valid chain (see :func:`as_joints`).
    """
    delta = np.diff(as_joints(joints), axis=0)
    return np.arctan2(delta[:, 1], delta[:, 0])


def relative_angles(joints: npt.ArrayLike, *, base_angle: float = math.pi / 2) -> np.ndarray:
    """Relative joint angles of a pose, wrapped to (-pi, pi] [rad].

    Angle 0 of the first joint points along ``base_angle`` (the paper's arm stands straight up
    at zero); each later angle is measured from the previous link. Positive is counter-clockwise.
    """
    absolute = absolute_angles(joints)
    relative = np.diff(np.concatenate([[base_angle], absolute]))
    wrapped = (relative + math.pi) % (2.0 * math.pi) - math.pi  # in [-pi, pi)
    return np.where(wrapped <= -math.pi, wrapped + 2.0 * math.pi, wrapped)


def forward_kinematics(
    base: npt.ArrayLike,
    lengths: npt.ArrayLike,
    angles: npt.ArrayLike,
    *,
    base_angle: float = math.pi / 2,
) -> np.ndarray:
    """Joint positions from relative angles; the inverse of :func:`relative_angles`.

    Args:
        base: Base position (2,) [link units].
        lengths: Link lengths (m-1,) [link units].
        angles: Relative joint angles (m-1,) [rad].
        base_angle: Direction of the first link at zero angle [rad].

    Returns:
        Joint positions (m, 2) [link units].

    Raises:
        InvalidChainError: Bad base, lengths, or angles (shape or non-finite values).
    """
    try:
        origin = as_point(base, name="base")
    except InvalidTargetError as exc:
        raise InvalidChainError(str(exc), base) from exc
    lengths = as_lengths(lengths)
    try:
        theta = np.array(angles, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidChainError(f"angles: expected numbers [rad], got {angles!r}", angles) from exc
    if theta.shape != lengths.shape or not np.isfinite(theta).all():
        raise InvalidChainError(
            f"angles: expected {lengths.size} finite angles (one per link) [rad], got "
            f"{theta.tolist()}",
            angles,
        )
    absolute = base_angle + np.cumsum(theta)
    steps = lengths[:, None] * np.column_stack([np.cos(absolute), np.sin(absolute)])
    return np.vstack([origin, origin + np.cumsum(steps, axis=0)])


def stretched_pose(base: np.ndarray, lengths: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """The chain stretched straight from ``base`` along unit ``direction``, shape (m, 2)."""
    offsets = np.concatenate([[0.0], np.cumsum(lengths)])
    return base + offsets[:, None] * direction
