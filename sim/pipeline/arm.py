"""The physics wrapper: setpoints in, steps, tip position and classified contacts out.

:class:`Arm` wraps a scene of :mod:`sim.pipeline.scene` (or any MJCF that follows the names of
:mod:`sim.pipeline.index`: hinge joints with one position actuator each, link geoms, ``floor``,
``obstacle*``, site ``tip``). Contacts are logged by :class:`sim.pipeline.contacts.ContactLog`;
an event deeper than ``collision_depth`` (default :data:`COLLISION_DEPTH`) is a collision, every
other event a near miss.

MuJoCo warnings (unstable step, bad acceleration, full contact buffer) raise ``RuntimeError``
naming the warning: MuJoCo would otherwise reset the state silently and go on. They are read
from MuJoCo's own counters (``data.warning.number``), not counted in Python.

Two ways to advance: :meth:`Arm.step` (Python between the physics steps, for any model), and
:meth:`Arm.rollout` + :meth:`Arm.accept` (whole stretches of control periods in one
``mujoco.rollout`` call, for scenes with the trial sensors of :mod:`sim.pipeline.sensors`):
the same trajectory, contacts and near misses, bit for bit.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cached_property

import mujoco
import numpy as np
import numpy.typing as npt

from .. import _checks
from .contacts import Contact, ContactLog
from .index import SceneIndex
from .limits import model_limits
from .params import NEAR_MISS_GAP
from .servo import Feedforward
from .stretch import FULL_STATE, Roller, Stretch

__all__ = ["COLLISION_DEPTH", "Arm"]

COLLISION_DEPTH = 1e-5
"""Penetration beyond which a contact is a collision [link units]: the reach tolerance, since a
touch shallower than the arm's own positioning error cannot be told from grazing."""


class Arm:
    """A planar arm in MuJoCo: position setpoints, stepping, tip, joints and contacts.

    Args:
        model: Compiled model (for example from :func:`sim.pipeline.scene.build_scene`).
        data: Its data; a fresh one (at the ``home`` keyframe if any) by default.
        collision_depth: Penetration beyond which a contact is a collision [link units].
        near_gap: Distance within which a link pair counts as a near miss [link units], >= 0.

    Raises:
        ValueError: The model has no hinge joints with one position actuator each, no ``tip``
            site, or ``collision_depth`` or ``near_gap`` is negative.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData | None = None,
        *,
        collision_depth: float = COLLISION_DEPTH,
        near_gap: float = NEAR_MISS_GAP,
    ) -> None:
        if not isinstance(model, mujoco.MjModel):
            raise TypeError(f"model: expected a mujoco.MjModel, got {type(model).__name__}")
        self.collision_depth = _checks.number("collision_depth", collision_depth, low=0.0)
        near_gap = _checks.number("near_gap", near_gap, low=0.0)
        if model.nu != model.njnt or model.nu == 0:
            raise ValueError(
                f"model: expected one actuator per joint, got {model.njnt} joints and "
                f"{model.nu} actuators"
            )
        if np.any(model.jnt_type != mujoco.mjtJoint.mjJNT_HINGE):
            raise ValueError("model: expected hinge joints only")
        self.model = model
        self._n = int(model.nu)
        self.data = mujoco.MjData(model) if data is None else data
        self.index = SceneIndex(model)
        self.log = ContactLog(model, self.index, near_gap)
        self.ctrl_range = model.actuator_ctrlrange.copy()
        self._limited = model.actuator_ctrllimited.astype(bool).copy()
        self._warnings = self.data.warning.number.copy()
        self._roller: Roller | None = None
        self._last: Stretch | None = None
        self._cut = False
        self.reset()

    # --- state -------------------------------------------------------------------------------
    @property
    def n_joints(self) -> int:
        """Number of actuated hinges (links)."""
        return self._n

    @property
    def near_gap(self) -> float:
        """Distance within which a link pair counts as a near miss [link units]."""
        return self.log.near_gap

    @cached_property
    def joint_limits(self) -> np.ndarray:
        """The model's joint limits (n, 2) [rad], read only, made once.

        See :func:`sim.pipeline.limits.model_limits`.
        """
        limits = model_limits(self.model)
        limits.setflags(write=False)
        return limits

    @cached_property
    def feedforward(self) -> Feedforward:
        """The setpoint shaping on this arm's model, made once (its scratch data costs ~1 ms)."""
        return Feedforward(self.model)

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return float(self.data.time)

    @property
    def qpos(self) -> np.ndarray:
        """Joint angles (n,) [rad], a copy; counter-clockwise positive in the paper plane."""
        return self.data.qpos[: self.n_joints].copy()

    @property
    def qvel(self) -> np.ndarray:
        """Joint speeds (n,) [rad/s], a copy."""
        return self.data.qvel[: self.n_joints].copy()

    def reset(self, angles: npt.ArrayLike | None = None) -> None:
        """Reset to the ``home`` keyframe (or zero), optionally at ``angles`` held by the servos.

        Clears the contact log.

        Raises:
            ValueError: ``angles`` of the wrong shape or not finite.
        """
        if self.model.nkey:
            mujoco.mj_resetDataKeyframe(self.model, self.data, 0)
        else:
            mujoco.mj_resetData(self.model, self.data)
        if angles is not None:
            q = self._angles(angles)
            self.data.qpos[: self.n_joints] = q
            self.data.ctrl[:] = q
        mujoco.mj_forward(self.model, self.data)
        self._warnings = self.data.warning.number.copy()
        self._cut = False
        self.log.clear()
        now = float(self.data.time)
        self.log.touching(self.data, now)
        self.log.sample(self.data, now)

    def _angles(self, angles: npt.ArrayLike) -> np.ndarray:
        q = np.asarray(angles, dtype=float)
        if q.shape != (self.n_joints,):
            raise ValueError(
                f"angles: expected shape ({self.n_joints},) for {self.n_joints} joints, "
                f"got {q.shape}"
            )
        if not np.isfinite(q).all():
            raise ValueError(f"angles: expected finite values [rad], got {q.tolist()}")
        return q

    # --- control -----------------------------------------------------------------------------
    def out_of_range(self, angles: npt.ArrayLike) -> tuple[int, ...]:
        """Indices of setpoints outside their actuator's ``ctrlrange`` (MuJoCo would clamp)."""
        q = self._angles(angles).tolist()  # Python floats: a handful of joints
        ranges, limited = self.ctrl_range.tolist(), self._limited.tolist()
        return tuple(
            i
            for i, (x, (low, high), clamps) in enumerate(zip(q, ranges, limited, strict=True))
            if clamps and (x < low or x > high)
        )

    def set_setpoints(self, angles: npt.ArrayLike) -> tuple[int, ...]:
        """Send joint-angle setpoints to the position actuators.

        Args:
            angles: Setpoints (n,) [rad], as from :func:`sim.pipeline.setpoints.joint_angles`.

        Returns:
            Indices of setpoints outside the actuator range; MuJoCo clamps those, so the caller
            must report them.

        Raises:
            ValueError: Wrong shape or not finite.
        """
        q = self._angles(angles)
        self.data.ctrl[:] = q
        return self.out_of_range(q)

    def step(self, n: int = 1) -> None:
        """Advance the simulation ``n`` physics steps, following contacts.

        Touching pairs are read after every physics step; near misses (closer than
        ``near_gap`` without touching) are measured once, at the end: call it once per
        control period.

        Raises:
            RuntimeError: MuJoCo raised a warning (named in the message) during the steps.
            ValueError: ``n`` is not a positive integer.
        """
        n = _checks.count("n", n, low=1)
        self._check_not_cut()
        model, data, log = self.model, self.data, self.log
        dt = model.opt.timestep
        for _ in range(n):
            mujoco.mj_step(model, data)
            if data.ncon:
                # mj_step detects contacts before it integrates: they belong to t - dt.
                log.touching(data, float(data.time) - dt)
        self._check_warnings()
        self._kinematics()
        log.sample(data, float(data.time))

    def rollout(self, setpoints: npt.ArrayLike, steps: int) -> Stretch:
        """Simulate control periods ahead in one ``mujoco.rollout`` call.

        Period ``k`` holds ``setpoints[k]`` for ``steps`` physics steps, as
        ``set_setpoints(setpoints[k]); step(steps)`` would. What the arm reports (time, state,
        contacts) changes only when :meth:`accept` takes the stretch.

        Args:
            setpoints: Setpoints of each period (K, n) [rad].
            steps: Physics steps per period, >= 1.

        Returns:
            The :class:`sim.pipeline.stretch.Stretch`.

        Raises:
            ValueError: Bad setpoints or steps, or a scene without the trial sensors.
        """
        steps = _checks.count("steps", steps, low=1)
        q = np.asarray(setpoints, dtype=float)
        if q.ndim != 2 or q.shape[1] != self.n_joints or len(q) == 0:
            raise ValueError(
                f"setpoints: expected shape (K, {self.n_joints}) with K >= 1, got {q.shape}"
            )
        if not np.isfinite(q).all():
            raise ValueError(f"setpoints: expected finite values [rad], got {q.tolist()}")
        self._check_not_cut()
        if self._roller is None:
            self._roller = Roller(self.model, self.index)
        stretch = self._roller.run(self.data, q, steps)
        self._last = stretch
        self._warnings = self.data.warning.number.copy()
        return stretch

    def accept(self, stretch: Stretch, periods: int | None = None) -> None:
        """Take the first ``periods`` periods (default all) of the last :meth:`rollout`.

        Logs their contacts and near misses and leaves the arm at the end of the last one
        taken. After a stretch cut short, :meth:`reset` before simulating on (MuJoCo's warm
        start of the cut point is not recorded).

        Raises:
            RuntimeError: MuJoCo warned within the periods taken.
            ValueError: Not the last stretch, or ``periods`` out of range.
        """
        k = len(stretch) if periods is None else _checks.count("periods", periods, low=1)
        if self._roller is None or self._last is not stretch:
            raise ValueError("accept: expected the stretch of the last rollout")
        if k > len(stretch):
            raise ValueError(f"periods: expected at most {len(stretch)}, got {k}")
        if 0 <= stretch.warning < k * stretch.steps:
            time = float(stretch.states[stretch.warning, 0])
            raise RuntimeError(
                f"MuJoCo warning {', '.join(stretch.warnings)} at t = {time:.4f} s "
                "(the simulation went unstable or ran out of buffers; MuJoCo reset the state)"
            )
        self._last = None
        self._roller.absorb(self.log, stretch, k)
        if k < len(stretch):
            mujoco.mj_setState(
                self.model, self.data, stretch.states[k * stretch.steps - 1], FULL_STATE
            )
            self._cut = True
        self.data.ctrl[:] = stretch.setpoints[k - 1]
        self._kinematics()

    def _check_not_cut(self) -> None:
        if self._cut:
            raise RuntimeError("the arm was left inside a stretch: reset it before simulating on")

    def _check_warnings(self) -> None:
        counts = self.data.warning.number
        if np.any(counts > self._warnings):
            names = [mujoco.mjtWarning(i).name for i in np.flatnonzero(counts > self._warnings)]
            self._warnings = counts.copy()
            raise RuntimeError(
                f"MuJoCo warning {', '.join(names)} at t = {self.data.time:.4f} s "
                "(the simulation went unstable or ran out of buffers; MuJoCo reset the state)"
            )

    # --- kinematics --------------------------------------------------------------------------
    def _kinematics(self) -> None:
        # After mj_step, positions lag qpos by one integration step; refresh them.
        mujoco.mj_kinematics(self.model, self.data)

    def tip(self) -> np.ndarray:
        """Tip position in the paper plane (2,) [link units], from MuJoCo."""
        self._kinematics()
        return self.index.tip(self.data)

    def joint_positions(self) -> np.ndarray:
        """Joint positions in the paper plane (n+1, 2) [link units], from MuJoCo.

        The link bodies' origins (the hinge anchors), then the tip site.
        """
        self._kinematics()
        return self.index.chain(self.data)

    # --- contacts ----------------------------------------------------------------------------
    def events(self) -> tuple[Contact, ...]:
        """Every contact event so far (closed and ongoing), in order of start time."""
        return self.log.events()

    def contacts(self) -> tuple[Contact, ...]:
        """The collisions so far: events deeper than ``collision_depth``."""
        return tuple(c for c in self.events() if c.depth > self.collision_depth)

    def near_misses(self) -> tuple[Contact, ...]:
        """Events that came within the near-miss gap but never deeper than ``collision_depth``."""
        return tuple(c for c in self.events() if c.depth <= self.collision_depth)

    def current_contacts(self) -> tuple[Contact, ...]:
        """Pairs touching or within ``near_gap`` at the current pose (duration 0).

        Measured now with ``mj_geomDistance`` (also right after :meth:`set_pose`); ``depth`` is
        the penetration, negative for a gap.
        """
        self._kinematics()
        return self.log.current(self.data, self.time)

    # --- distances ---------------------------------------------------------------------------
    def geom_distance(self, geom1: str, geom2: str, distmax: float = 100.0) -> float:
        """Signed distance between two named geoms at the current pose (``mj_geomDistance``).

        Returns:
            Distance [link units], negative when they overlap; ``distmax`` if farther.

        Raises:
            ValueError: Unknown geom name.
        """
        ids = []
        for name in (geom1, geom2):
            gid = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_GEOM, name)
            if gid < 0:
                raise ValueError(
                    f"geom: no geom named {name!r}; geoms: {', '.join(self.index.names)}"
                )
            ids.append(gid)
        self._kinematics()
        return float(mujoco.mj_geomDistance(self.model, self.data, ids[0], ids[1], distmax, None))

    def obstacle_distances(self, distmax: float = 100.0) -> np.ndarray:
        """Distance of every link capsule to every enabled obstacle [link units].

        The physics counterpart of :func:`bezier_ik.obstacles.link_clearances`, shape
        (links, obstacles), from ``mj_geomDistance``.
        """
        self._kinematics()
        obstacles = [g for g in self.index.obstacle_geoms if self.model.geom_contype[g]]
        links = self.index.link_geoms
        out = np.empty((len(links), len(obstacles)))
        for i, link in enumerate(links):
            for k, obstacle in enumerate(obstacles):
                out[i, k] = mujoco.mj_geomDistance(
                    self.model, self.data, int(link), int(obstacle), distmax, None
                )
        return out

    def set_pose(self, angles: Sequence[float] | np.ndarray) -> None:
        """Put the arm at ``angles`` [rad] at rest (no dynamics), for static checks."""
        q = self._angles(angles)
        self.data.qpos[: self.n_joints] = q
        self.data.qvel[:] = 0.0
        mujoco.mj_forward(self.model, self.data)
