"""Joint positions <-> actuator setpoints: the one place where the paper plane meets MuJoCo.

The paper's plane (x, y) is MuJoCo's world x-z plane. A rotation about world +y turns z toward
x, which in the paper plane is *clockwise*; every hinge therefore uses the axis
:data:`HINGE_AXIS` = ``(0, -1, 0)``, and a MuJoCo joint angle equals the paper's
counter-clockwise relative angle. All zero is the home pose: the chain straight up.

numpy only; no MuJoCo import.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from bezier_ik.chain import forward_kinematics, relative_angles

__all__ = ["HINGE_AXIS", "joint_angles", "joint_positions"]

HINGE_AXIS = (0.0, -1.0, 0.0)
"""World axis of every hinge: positive angles are counter-clockwise in the paper plane."""


def joint_angles(joints: npt.ArrayLike, *, base_angle: float = math.pi / 2) -> np.ndarray:
    """Relative joint angles of a pose: the setpoints of the position actuators.

    Args:
        joints: Joint positions (m, 2) [link units]; row 0 is the base.
        base_angle: Direction of the first link at zero angle, from the paper's x axis [rad];
            the default pi/2 makes zero straight up (the home pose).

    Returns:
        Relative angles (m-1,) wrapped to (-pi, pi] [rad]; counter-clockwise positive.

    Raises:
        ValueError: Not an (m, 2) array of finite numbers with positive link lengths, or a
            non-finite ``base_angle``.
    """
    angles = relative_angles(joints, base_angle=base_angle)  # validates the chain (as_joints)
    if not math.isfinite(base_angle):
        raise ValueError(f"base_angle: expected a finite angle [rad], got {base_angle!r}")
    return angles


def joint_positions(
    angles: npt.ArrayLike,
    lengths: npt.ArrayLike,
    *,
    base: npt.ArrayLike = (0.0, 0.0),
    base_angle: float = math.pi / 2,
) -> np.ndarray:
    """Joint positions of relative angles by forward kinematics; inverse of :func:`joint_angles`.

    Args:
        angles: Relative joint angles (n,) [rad].
        lengths: Link lengths (n,) [link units], > 0.
        base: Base position (2,) [link units].
        base_angle: Direction of the first link at zero angle [rad].

    Returns:
        Joint positions (n+1, 2) [link units].

    Raises:
        ValueError: Shapes that do not match, non-finite values, or non-positive lengths.
    """
    a = _vector(angles, "angles")
    lengths_ = _vector(lengths, "lengths")
    if a.shape != lengths_.shape:
        raise ValueError(
            f"angles and lengths: expected the same length, got {a.shape[0]} angles and "
            f"{lengths_.shape[0]} lengths"
        )
    if np.any(lengths_ <= 0):
        raise ValueError(f"lengths: expected positive link lengths, got {lengths_.tolist()}")
    origin = np.asarray(base, dtype=float)
    if origin.shape != (2,) or not np.all(np.isfinite(origin)):
        raise ValueError(f"base: expected a finite 2-D point, got {base!r}")
    if not math.isfinite(base_angle):
        raise ValueError(f"base_angle: expected a finite angle [rad], got {base_angle!r}")
    return forward_kinematics(origin, lengths_, a, base_angle=base_angle)


def _vector(value: npt.ArrayLike, name: str) -> np.ndarray:
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name}: expected a 1-D array of numbers, got {value!r}") from exc
    if array.ndim != 1 or array.size == 0:
        raise ValueError(f"{name}: expected a non-empty 1-D array, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name}: expected finite values, got {array.tolist()}")
    return array
