"""The physics wrapper: setpoints in, steps, tip position and classified contacts out.

:class:`Arm` wraps a model from :mod:`sim.model` (or any MJCF that follows its names: hinge
joints with position actuators, link geoms ``link*``, ``floor``, ``obstacle*``, site ``tip``).

Contacts. Geoms have no contact margin (:mod:`sim.model`), so MuJoCo makes a contact, and a
force, only where geoms touch. The wrapper follows each link pair over time: one interval in
which a pair stays within ``near_gap`` (default :data:`~sim.model.NEAR_MISS_GAP`) of touching is
one :class:`Contact` event, with its start time, duration and deepest penetration. Touching is
read from MuJoCo's contacts after every physics step; closeness without touching is measured
with ``mj_geomDistance`` (link-obstacle for enabled obstacles, link-floor, and links that do not
share a joint) once per :meth:`Arm.step` call, so a near miss is sampled at the caller's control
period (a graze shorter than that, which never touches, can go unseen) and an event ends at
the first such sample that finds the pair neither touching nor near. An event deeper than
``collision_depth`` (default :data:`COLLISION_DEPTH`) is a collision; every other event is a
near miss. Pairs are classified as ``"obstacle"`` (link-obstacle), ``"floor"`` (link-floor) or
``"self"`` (two links; adjacent links, which share a joint, never count).

MuJoCo warnings (unstable step, bad acceleration, full contact buffer) raise ``RuntimeError``
naming the warning: MuJoCo would otherwise reset the state silently and go on.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from . import _gl

_gl.configure()

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import numpy.typing as npt  # noqa: E402

from .model import NEAR_MISS_GAP  # noqa: E402

__all__ = ["COLLISION_DEPTH", "KINDS", "Arm", "Contact"]

COLLISION_DEPTH = 1e-5
"""Penetration beyond which a contact is a collision [link units]: the reach tolerance, since a
touch shallower than the arm's own positioning error cannot be told from grazing."""

KINDS = ("obstacle", "floor", "self")
"""Contact kinds, by what a link touched."""

_LINK, _FLOOR, _OBSTACLE = 0, 1, 2


@dataclass(frozen=True)
class Contact:
    """One contact event: one geom pair, close or touching for an interval of time.

    Attributes:
        time: Simulated time the pair was first seen touching or within the near-miss gap [s].
        kind: ``"obstacle"``, ``"floor"`` or ``"self"``.
        geoms: Names of the two geoms, link first.
        depth: Deepest penetration over the event [link units]; negative when the pair never
            touched (then ``-depth`` is its closest gap).
        duration: How long the pair stayed within the gap, between the first and last time it
            was seen there [s].
    """

    time: float
    kind: str
    geoms: tuple[str, str]
    depth: float
    duration: float = 0.0


class _Event:
    __slots__ = ("depth", "first", "kind", "last", "pair")

    def __init__(self, pair: tuple[str, str], kind: str, time: float, depth: float) -> None:
        self.pair, self.kind, self.first, self.last, self.depth = pair, kind, time, time, depth

    def close(self) -> Contact:
        return Contact(self.first, self.kind, self.pair, self.depth, self.last - self.first)


class Arm:
    """A planar arm in MuJoCo: position setpoints, stepping, tip, joints and contacts.

    Args:
        model: Compiled model (for example from :func:`sim.model.build_scene`).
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
        if not (np.isfinite(collision_depth) and collision_depth >= 0):
            raise ValueError(f"collision_depth: expected a number >= 0, got {collision_depth!r}")
        if not (np.isfinite(near_gap) and near_gap >= 0):
            raise ValueError(f"near_gap: expected a number >= 0, got {near_gap!r}")
        if model.nu != model.njnt or model.nu == 0:
            raise ValueError(
                f"model: expected one actuator per joint, got {model.njnt} joints and "
                f"{model.nu} actuators"
            )
        if np.any(model.jnt_type != mujoco.mjtJoint.mjJNT_HINGE):
            raise ValueError("model: expected hinge joints only")
        self.model = model
        self.data = mujoco.MjData(model) if data is None else data
        self.collision_depth = float(collision_depth)
        self.near_gap = float(near_gap)
        self._tip = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "tip")
        if self._tip < 0:
            raise ValueError("model: expected a site named 'tip' at the end of the chain")
        names = [model.geom(i).name for i in range(model.ngeom)]
        self._names = names
        category = np.full(model.ngeom, -1)
        for i, name in enumerate(names):
            if name == "floor":
                category[i] = _FLOOR
            elif name.startswith("obstacle"):
                category[i] = _OBSTACLE
            elif name.startswith("link") and not name.endswith("_visual"):
                category[i] = _LINK
        self._category = category
        self.ctrl_range = model.actuator_ctrlrange.copy()
        self._limited = model.actuator_ctrllimited.astype(bool).copy()
        self._link_geoms = np.flatnonzero(category == _LINK)
        self._obstacle_geoms = np.flatnonzero(category == _OBSTACLE)
        self._joint_dofs = model.jnt_dofadr.copy()
        self._pairs = self._near_pairs()
        self._bounded = model.geom_type[self._pairs[:, 1]] != mujoco.mjtGeom.mjGEOM_PLANE
        self._warnings = self.data.warning.number.copy()
        self.reset()

    # --- state -------------------------------------------------------------------------------
    @property
    def n_joints(self) -> int:
        """Number of actuated hinges (links)."""
        return int(self.model.nu)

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
        self._active: dict[tuple[int, int], _Event] = {}
        self._closed: list[Contact] = []
        self._seen: set[tuple[int, int]] = set()
        now = float(self.data.time)
        self._record_touching(now)
        self._sample(now)

    def _angles(self, angles: npt.ArrayLike) -> np.ndarray:
        q = np.asarray(angles, dtype=float)
        if q.shape != (self.n_joints,):
            raise ValueError(
                f"angles: expected shape ({self.n_joints},) for {self.n_joints} joints, "
                f"got {q.shape}"
            )
        if not np.all(np.isfinite(q)):
            raise ValueError(f"angles: expected finite values [rad], got {q.tolist()}")
        return q

    # --- control -----------------------------------------------------------------------------
    def out_of_range(self, angles: npt.ArrayLike) -> tuple[int, ...]:
        """Indices of setpoints outside their actuator's ``ctrlrange`` (MuJoCo would clamp)."""
        q = self._angles(angles)
        low, high = self.ctrl_range.T
        bad = self._limited & ((q < low) | (q > high))
        return tuple(int(i) for i in np.flatnonzero(bad))

    def set_setpoints(self, angles: npt.ArrayLike) -> tuple[int, ...]:
        """Send joint-angle setpoints to the position actuators.

        Args:
            angles: Setpoints (n,) [rad], as from :func:`sim.setpoints.joint_angles`.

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
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise ValueError(f"n: expected a positive integer number of steps, got {n!r}")
        model, data = self.model, self.data
        dt = model.opt.timestep
        for _ in range(n):
            mujoco.mj_step(model, data)
            if data.ncon:
                # mj_step detects contacts before it integrates: they belong to t - dt.
                self._record_touching(float(data.time) - dt)
        self._check_warnings()
        self._sample(float(data.time))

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
        p = self.data.site_xpos[self._tip]
        return np.array([p[0], p[2]])

    def joint_positions(self) -> np.ndarray:
        """Joint positions in the paper plane (n+1, 2) [link units], from MuJoCo.

        The hinge anchors, then the tip site.
        """
        self._kinematics()
        anchors = self.data.xanchor[: self.n_joints]
        tip = self.data.site_xpos[self._tip]
        return np.vstack([anchors[:, [0, 2]], [[tip[0], tip[2]]]])

    # --- contacts ----------------------------------------------------------------------------
    def _kind(self, g1: int, g2: int) -> tuple[str, tuple[int, int]] | None:
        c1, c2 = self._category[g1], self._category[g2]
        if c1 != _LINK:
            c1, c2, g1, g2 = c2, c1, g2, g1
        if c1 != _LINK or c2 < 0:
            return None
        return ("self", "floor", "obstacle")[c2], (g1, g2)

    def _near_pairs(self) -> np.ndarray:
        """Geom pairs (P, 2) whose distance is measured, each (link, other).

        Link-obstacle, link-floor, and links on bodies that are not parent and child (MuJoCo
        never collides those).
        """
        model = self.model
        links = [int(g) for g in self._link_geoms]
        others = [int(g) for g in np.flatnonzero(self._category == _FLOOR)]
        others += [int(g) for g in self._obstacle_geoms]
        pairs = [(a, b) for a in links for b in others]
        parent = model.body_parentid
        for i, a in enumerate(links):
            for b in links[i + 1 :]:
                ba, bb = model.geom_bodyid[a], model.geom_bodyid[b]
                if ba != bb and parent[ba] != bb and parent[bb] != ba:
                    pairs.append((min(a, b), max(a, b)))
        return np.array(pairs, dtype=int).reshape(-1, 2)

    def _near(self) -> list[tuple[tuple[int, int], float]]:
        """Pairs closer than ``near_gap`` at the current kinematics, with distances.

        Returns:
            ``((geom1, geom2), signed distance [link units])`` per pair, negative if touching.
        """
        model, data = self.model, self.data
        if not len(self._pairs):
            return []
        g1, g2 = self._pairs[:, 0], self._pairs[:, 1]
        # Bounding spheres first: most pairs are far apart (planes have no bound).
        diff = data.geom_xpos[g1] - data.geom_xpos[g2]
        reach = model.geom_rbound[g1] + model.geom_rbound[g2] + self.near_gap
        live = ~self._bounded | (np.einsum("ij,ij->i", diff, diff) < reach * reach)
        ct, ca = model.geom_contype, model.geom_conaffinity  # disabled obstacle slots are 0
        live &= ((ct[g1] & ca[g2]) | (ct[g2] & ca[g1])) != 0
        out = []
        for a, b in self._pairs[live].tolist():
            dist = mujoco.mj_geomDistance(model, data, a, b, self.near_gap, None)
            if dist < self.near_gap:
                out.append(((a, b), float(dist)))
        return out

    def _open(self, pair: tuple[int, int], kind: str, time: float, depth: float) -> None:
        self._seen.add(pair)
        event = self._active.get(pair)
        if event is None:
            names = (self._names[pair[0]], self._names[pair[1]])
            self._active[pair] = _Event(names, kind, time, depth)
        else:
            event.last = max(event.last, time)
            event.depth = max(event.depth, depth)

    def _record_touching(self, time: float) -> None:
        """Log the link pairs in MuJoCo's contact list (touching: geoms have no margin)."""
        data = self.data
        if not data.ncon:
            return
        for (g1, g2), dist in zip(
            data.contact.geom.tolist(), data.contact.dist.tolist(), strict=True
        ):
            if dist >= self.near_gap and dist >= 0:
                continue
            found = self._kind(g1, g2)
            if found is None:
                continue
            kind, pair = found
            if kind == "self":
                pair = (min(pair), max(pair))
            self._open(pair, kind, time, -dist)

    def _sample(self, time: float) -> None:
        """Sample near pairs now, and end events of pairs neither near nor touched since."""
        self._kinematics()
        for pair, dist in self._near():
            kind = ("self", "floor", "obstacle")[self._category[pair[1]]]
            self._open(pair, kind, time, -dist)
        for pair in [p for p in self._active if p not in self._seen]:
            self._closed.append(self._active.pop(pair).close())
        self._seen = set()

    def events(self) -> tuple[Contact, ...]:
        """Every contact event so far (closed and ongoing), in order of start time."""
        events = self._closed + [e.close() for e in self._active.values()]
        return tuple(sorted(events, key=lambda c: (c.time, c.geoms)))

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
        out = []
        for (a, b), dist in self._near():
            kind = ("self", "floor", "obstacle")[self._category[b]]
            out.append(Contact(self.time, kind, (self._names[a], self._names[b]), -dist))
        return tuple(out)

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
                raise ValueError(f"geom: no geom named {name!r}; geoms: {', '.join(self._names)}")
            ids.append(gid)
        self._kinematics()
        return float(mujoco.mj_geomDistance(self.model, self.data, ids[0], ids[1], distmax, None))

    def obstacle_distances(self, distmax: float = 100.0) -> np.ndarray:
        """Distance of every link capsule to every enabled obstacle [link units].

        The physics counterpart of :func:`bezier_ik.obstacles.link_clearances`, shape
        (links, obstacles), from ``mj_geomDistance``.
        """
        self._kinematics()
        obstacles = [g for g in self._obstacle_geoms if self.model.geom_contype[g]]
        out = np.empty((len(self._link_geoms), len(obstacles)))
        for i, link in enumerate(self._link_geoms):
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
