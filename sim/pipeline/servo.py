"""Setpoint shaping: what the arm's controller adds to a planned motion so the servos follow it.

The position servos (:mod:`sim.pipeline.params`) are tuned joint by joint on each joint's own
inertia. A moving chain couples its joints: the base's acceleration pushes on the distal links,
and the weak distal servos give way. Measured on the planned paths of the random obstacle
scenes at 4 rad/s, the executed joint angles left the commanded joint-space path by up to
0.06 rad (max norm) and the tip link cut into discs the path cleared by 0.01-0.03.

A real arm's controller feeds the planned trajectory's dynamics forward. Here the same is done
through the position actuators themselves, within their force limits: for the desired state
``(q, qdot, qddot)`` of the motion, ``mj_inverse`` gives the joint forces ``tau`` that produce
it (inertia, Coriolis and the joints' own damping; gravity is compensated by the model), and
the setpoint sent is ``q + tau / kp``, so that at ``q`` the servo exerts exactly ``tau``. At
rest ``tau`` is zero and the setpoint is the pose itself. With it the executed path stays
within about 0.002 rad of the commanded one on the same scenes (:mod:`sim.pipeline.trial`
measures and records it as ``tracking_error``).

The forces are those of the motion in free space: ``mj_inverse`` runs with MuJoCo's contacts
(and its sensors, which feed nothing back) disabled. A desired pose that touches nothing gets
the same forces, bit for bit, since MuJoCo's collision only adds contacts, and a pose that
touches something would otherwise get the contact forces that produce the desired
acceleration against it: no setpoint should push into an obstacle to follow a path. Collision
is about a fifth of an ``mj_inverse`` on the paper's arm.
"""

from __future__ import annotations

import mujoco
import numpy as np

__all__ = ["Feedforward"]

_FREE_SPACE = int(mujoco.mjtDisableBit.mjDSBL_CONTACT) | int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
"""MuJoCo stages the feedforward's ``mj_inverse`` skips: the collision and the sensors."""


class Feedforward:
    """Setpoints that make position servos exert a desired motion's joint forces.

    Args:
        model: The scene; its first ``nu`` joints are driven by position actuators with gain
            ``kp`` = ``actuator_gainprm[:, 0]``.
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        self.model = model
        self._data = mujoco.MjData(model)
        self._kp = model.actuator_gainprm[: model.nu, 0].copy()
        self._n = n = int(model.nu)
        # The driven joints' entries of the inverse dynamics' inputs and output, as views made
        # once (MjData's arrays do not move): one per access costs as much as the assignment.
        data = self._data
        self._views = data.qpos[:n], data.qvel[:n], data.qacc[:n], data.qfrc_inverse[:n]

    def setpoint(self, q: np.ndarray, qdot: np.ndarray, qddot: np.ndarray) -> np.ndarray:
        """The setpoints (n,) [rad] that track the desired angles, speeds and accelerations."""
        rows = (np.asarray(x, dtype=float)[None] for x in (q, qdot, qddot))
        return self.setpoints(*rows)[0]

    def setpoints(self, q: np.ndarray, qdot: np.ndarray, qddot: np.ndarray) -> np.ndarray:
        """:meth:`setpoint` of many desired states at once (K, n) [rad], the same floats.

        A stretch of a trial's control periods is shaped in one call: the states at rest are
        the poses themselves, and only the moving ones cost an ``mj_inverse`` each.

        Args:
            q: Desired angles (K, n) [rad].
            qdot: Desired speeds (K, n) [rad/s].
            qddot: Desired accelerations (K, n) [rad/s^2].
        """
        out = np.array(q, dtype=float)
        moving = np.flatnonzero(np.any(qdot, axis=1) | np.any(qddot, axis=1))
        if not len(moving):
            return out
        model, data = self.model, self._data
        qpos, qvel, qacc, force = self._views
        tau = np.empty((len(moving), self._n))
        flags = model.opt.disableflags
        model.opt.disableflags = flags | _FREE_SPACE  # the model is the arm's: restored below
        inverse = mujoco.mj_inverse
        try:
            for row, k in enumerate(moving.tolist()):
                qpos[...], qvel[...], qacc[...] = out[k], qdot[k], qddot[k]
                inverse(model, data)
                tau[row] = force
        finally:
            model.opt.disableflags = flags
        out[moving] += tau / self._kp
        return out
