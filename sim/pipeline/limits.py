"""The arm model's joint limits, as the solvers take them (``joint_limits``).

A solver's ``joint_limits`` are one ``(low, high)`` pair per link on the relative joint angles
of :func:`bezier_ik.relative_angles` (the first from straight up): the same angles as the
actuators' setpoints (:func:`sim.pipeline.setpoints.joint_angles`). The harness reads them from
the compiled model, so that a solver never proposes a pose the servos cannot hold: each hinge's
range (where the joint is limited) intersected with its position actuator's ``ctrlrange``
(where the control is limited), within [-pi, pi].

The arm's measured pose may stand a hair outside a limit (a servo holding a joint at its end
overshoots by its own compliance); a solver refuses a start pose outside its limits, so the
warm start of a re-solve is the measured pose with its angles clipped into the limits
(:func:`clip_pose`).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import numpy.typing as npt

from bezier_ik.chain import link_lengths

from .setpoints import joint_angles, joint_positions

__all__ = ["clip_pose", "model_limits"]


def model_limits(model: mujoco.MjModel) -> np.ndarray:
    """The joint limits of a planar arm's model (njnt, 2) [rad], in joint order.

    Args:
        model: A compiled model whose joints are the arm's hinges (as :class:`sim.Arm` needs).

    Returns:
        Per joint ``(low, high)``: its range (when ``jnt_limited``) intersected with the
        ``ctrlrange`` of every position actuator driving it (when ``actuator_ctrllimited``),
        clipped to [-pi, pi]; ``(-pi, pi)`` for a joint limited by neither.

    Raises:
        ValueError: The model's limits leave some joint no angle (``low > high``).
    """
    n = int(model.njnt)
    limits = np.tile([-math.pi, math.pi], (n, 1))
    for k in np.flatnonzero(model.jnt_limited):
        limits[k] = _intersect(limits[k], model.jnt_range[k])
    for a in range(int(model.nu)):
        joint = int(model.actuator_trnid[a, 0])
        if model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT and model.actuator_ctrllimited[a]:
            limits[joint] = _intersect(limits[joint], model.actuator_ctrlrange[a])
    empty = np.flatnonzero(limits[:, 0] > limits[:, 1])
    if len(empty):
        k = int(empty[0])
        raise ValueError(
            f"model: expected joint ranges and ctrlranges that overlap, got joint {k + 1} with "
            f"range {model.jnt_range[k].tolist()} and no angle left by its actuators' ctrlrange"
        )
    return limits


def _intersect(pair: np.ndarray, other: npt.ArrayLike) -> np.ndarray:
    low, high = np.asarray(other, dtype=float)
    return np.array([max(pair[0], low), min(pair[1], high)])


def clip_pose(joints: npt.ArrayLike, limits: np.ndarray | None) -> np.ndarray:
    """The pose (m, 2) with every relative angle clipped into its limits [link units].

    Args:
        joints: Joint positions (m, 2) [link units].
        limits: One ``(low, high)`` pair per link (m-1, 2) [rad], or ``None`` (no change).

    Returns:
        The same pose when it is within the limits (a copy), else the pose by forward
        kinematics from the clipped angles, same base and link lengths.
    """
    chain = np.array(joints, dtype=float)
    if limits is None:
        return chain
    angles = joint_angles(chain)
    clipped = np.clip(angles, limits[:, 0], limits[:, 1])
    if np.array_equal(clipped, angles):
        return chain
    return joint_positions(clipped, link_lengths(chain), base=chain[0])
