"""The scene's naming contract, in one place: which geom is a link, an obstacle or the floor.

Every model the harness drives (the shipped ``sim/models/arm5/scene.xml``, or any scene of
:func:`sim.pipeline.scene.build_scene`) follows these names:

| part                      | name                         |
|---------------------------|------------------------------|
| link bodies               | ``link1`` .. ``linkN``       |
| hinges and their servos   | ``joint1`` .. ``jointN``     |
| link collision geoms      | ``link1`` .. ``linkN``       |
| link visual geoms         | ``link1_visual`` ..          |
| tip site                  | ``tip``                      |
| floor geom                | ``floor``                    |
| obstacle bodies and geoms | ``obstacle0`` ..             |
| target mocap body, site   | ``target``                   |
| cameras                   | ``side``, ``overview``       |
| keyframe                  | ``home``                     |

A geom is a **link** when it can collide (``contype`` or ``conaffinity`` set) and sits on a
link body; an **obstacle** when it is named ``obstacle<k>`` (an empty slot has contype 0 but is
still an obstacle slot); the **floor** when it is named ``floor``. :class:`SceneIndex` resolves
the names once per model; :func:`set_obstacles` and :func:`set_target` move the scene's parts in
place, so one compiled model serves every trial and episode.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import numpy as np
import numpy.typing as npt

from bezier_ik.chain import as_point
from bezier_ik.obstacles import Capsule, as_obstacles

from .params import OBSTACLE_HALF_WIDTH, to_world

__all__ = [
    "FLOOR",
    "KINDS",
    "LINK",
    "OBSTACLE",
    "OTHER",
    "PARKED",
    "SceneIndex",
    "as_capsules",
    "obstacle_pose",
    "set_obstacles",
    "set_target",
]

OTHER, LINK, OBSTACLE, FLOOR = 0, 1, 2, 3
"""Geom roles."""

KINDS = ("self", "obstacle", "floor")
"""Contact kinds, by what a link touched (a link, an obstacle, the floor)."""

_KIND_OF_ROLE = {LINK: "self", OBSTACLE: "obstacle", FLOOR: "floor"}

PARKED = (0.0, 1000.0, -1000.0)
"""Where an empty obstacle slot waits: far outside any arm's reach [world]."""


def as_capsules(obstacles: Sequence[Capsule], name: str = "obstacles") -> tuple[Capsule, ...]:
    """Validate scene obstacles: capsules only (the floor is part of every scene).

    Args:
        obstacles: Obstacles in the paper plane.
        name: How the error message names the argument.

    Returns:
        The obstacles as a tuple.

    Raises:
        ValueError: Not a sequence of obstacles, or an item that is not a
            :class:`bezier_ik.Capsule` (a ``Floor`` included).
    """
    try:
        items = as_obstacles(obstacles)
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from exc
    wrong = [item for item in items if not isinstance(item, Capsule)]
    if wrong:
        raise ValueError(
            f"{name}: expected Capsule items (the floor is part of the scene), got {wrong[0]!r}"
        )
    return tuple(items)  # type: ignore[arg-type]


class SceneIndex:
    """Ids of a scene's named parts and the role of every geom, resolved once per model.

    Args:
        model: A compiled scene that follows the naming contract (module doc).

    Attributes:
        n_links: Number of links (hinges with one position servo each).
        bodies: Body ids of ``link1..linkN`` (N,).
        tip_site: Site id of ``tip``.
        floor: Geom id of ``floor``, -1 without one.
        slots: ``(body id, geom id)`` of every obstacle slot, in order.
        target_body: Body id of the mocap body ``target``, -1 without one.
        role: Role of every geom (:data:`LINK`, :data:`OBSTACLE`, :data:`FLOOR`,
            :data:`OTHER`), shape (ngeom,).
        link_of: Link index of every link geom, -1 for other geoms (ngeom,).
        names: Every geom's name.

    Raises:
        ValueError: A link body or the tip site is missing.
    """

    def __init__(self, model: mujoco.MjModel) -> None:
        n = int(model.njnt)
        body = mujoco.mjtObj.mjOBJ_BODY
        found = [mujoco.mj_name2id(model, body, f"link{k + 1}") for k in range(n)]
        missing = [f"link{k + 1}" for k, i in enumerate(found) if i < 0]
        if missing:
            raise ValueError(f"scene model: missing link bodies {missing} (one per joint)")
        self.n_links = n
        self.bodies = np.array(found, dtype=int)
        self.tip_site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "tip")
        if self.tip_site < 0:
            raise ValueError("scene model: expected a site named 'tip' at the end of the chain")
        self.floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        self.slots = self._slots(model)
        self.target_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "target")
        self.names = [model.geom(i).name for i in range(model.ngeom)]
        self.role = np.full(model.ngeom, OTHER)
        self.link_of = np.full(model.ngeom, -1)
        collidable = (model.geom_contype != 0) | (model.geom_conaffinity != 0)
        for k, body in enumerate(self.bodies):
            on_link = np.flatnonzero((model.geom_bodyid == body) & collidable)
            self.role[on_link], self.link_of[on_link] = LINK, k
        for _, geom in self.slots:
            self.role[geom] = OBSTACLE
        if self.floor >= 0:
            self.role[self.floor] = FLOOR

    @staticmethod
    def _slots(model: mujoco.MjModel) -> list[tuple[int, int]]:
        ids = []
        while True:
            name = f"obstacle{len(ids)}"
            bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
            gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)
            if bid < 0 or gid < 0:
                return ids
            ids.append((bid, gid))

    def floor_height(self, model: mujoco.MjModel) -> float:
        """Paper y of the floor's top surface [link units]; ``-inf`` without a floor.

        The floor is a box (its top face) or a plane, horizontal in the world.
        """
        if self.floor < 0:
            return -math.inf
        top = float(model.geom_pos[self.floor, 2])
        if model.geom_type[self.floor] == mujoco.mjtGeom.mjGEOM_BOX:
            top += float(model.geom_size[self.floor, 2])
        return top

    @property
    def link_geoms(self) -> np.ndarray:
        """Geom ids of the link capsules, in link order."""
        geoms = np.flatnonzero(self.role == LINK)
        return geoms[np.argsort(self.link_of[geoms], kind="stable")]

    @property
    def obstacle_geoms(self) -> np.ndarray:
        """Geom ids of every obstacle slot, in slot order."""
        return np.array([g for _, g in self.slots], dtype=int)

    def kind(self, g1: int, g2: int) -> tuple[str, tuple[int, int]] | None:
        """What a contact between two geoms is: ``(kind, (link geom, other geom))``, or None.

        None unless one geom is a link and the other a link, an obstacle or the floor.
        """
        r1, r2 = self.role[g1], self.role[g2]
        if r1 != LINK:
            r1, r2, g1, g2 = r2, r1, g2, g1
        if r1 != LINK or r2 == OTHER:
            return None
        if r2 == LINK:
            g1, g2 = min(g1, g2), max(g1, g2)
        return _KIND_OF_ROLE[r2], (int(g1), int(g2))

    def collision_kind(self, data: mujoco.MjData, depth: float) -> str:
        """The kind of the first contact deeper than ``depth`` in ``data``, or "" if none."""
        n = data.ncon
        for i in np.flatnonzero(data.contact.dist[:n] < -depth):
            found = self.kind(*data.contact.geom[i])
            if found is not None:
                return found[0]
        return ""

    def chain(self, data: mujoco.MjData) -> np.ndarray:
        """Joint positions in the solver's plane, base first, tip last (n+1, 2).

        Reads ``xpos`` and ``site_xpos``: current after ``mj_kinematics`` (or ``mj_forward``).
        """
        points = np.vstack([data.xpos[self.bodies], data.site_xpos[self.tip_site]])
        return points[:, [0, 2]].copy()

    def tip(self, data: mujoco.MjData) -> np.ndarray:
        """Tip position in the solver's plane (2,)."""
        return data.site_xpos[self.tip_site, [0, 2]].copy()


def obstacle_pose(obstacle: Capsule) -> tuple[np.ndarray, np.ndarray, float, float]:
    """Body position (3,), quaternion (4,), radius and half length of an obstacle's capsule.

    The capsule's section in the arm's plane is exactly ``obstacle``: a segment capsule lies in
    the plane; a disc is a capsule lying across it (axis along world y).
    """
    a, b = to_world(obstacle.a), to_world(obstacle.b)
    if obstacle.is_disc:
        axis, half = np.array([0.0, 1.0, 0.0]), OBSTACLE_HALF_WIDTH
    else:
        half = float(np.linalg.norm(b - a)) / 2.0
        axis = (b - a) / (2.0 * half)
    quat = np.zeros(4)
    mujoco.mju_quatZ2Vec(quat, axis)
    return (a + b) / 2.0, quat, obstacle.radius, half


def set_obstacles(
    model: mujoco.MjModel, obstacles: Sequence[Capsule], index: SceneIndex | None = None
) -> None:
    """Move and resize the model's obstacle slots in place; disable the unused ones.

    Takes effect at the next ``mj_forward``/``mj_step`` of any data of this model.

    Args:
        model: A scene with obstacle slots ``obstacle0..``.
        obstacles: At most as many capsules as the model has slots.
        index: The model's :class:`SceneIndex` (resolved here when not given).

    Raises:
        ValueError: More obstacles than slots, or an item that is not a Capsule.
    """
    items = as_capsules(obstacles)
    slots = (index or SceneIndex(model)).slots
    if len(items) > len(slots):
        raise ValueError(
            f"obstacles: the model has {len(slots)} obstacle slots, got {len(items)} obstacles"
        )
    for k, (bid, gid) in enumerate(slots):
        if k < len(items):
            pos, quat, radius, half = obstacle_pose(items[k])
            enabled = True
        else:
            pos, quat = np.array(PARKED), np.array([1.0, 0.0, 0.0, 0.0])
            radius, half, enabled = 0.1, OBSTACLE_HALF_WIDTH, False
        model.body_pos[bid] = pos
        model.body_quat[bid] = quat
        model.geom_size[gid] = [radius, half, 0.0]
        # Collision bounds were computed at compile time for the old size: refresh them, or the
        # broad phase misses a slot that grew (tests/test_scene.py checks it).
        model.geom_rbound[gid] = radius + half
        model.geom_aabb[gid] = [0.0, 0.0, 0.0, radius, radius, radius + half]
        if model.body_bvhnum[bid] == 1:
            model.bvh_aabb[model.body_bvhadr[bid]] = model.geom_aabb[gid]
        model.geom_contype[gid] = 1 if enabled else 0
        model.geom_conaffinity[gid] = 1 if enabled else 0
        model.geom_rgba[gid, 3] = 1.0 if enabled else 0.0


def set_target(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    target: npt.ArrayLike,
    index: SceneIndex | None = None,
) -> None:
    """Move the target marker (mocap body ``target``) to a paper-plane point.

    Raises:
        ValueError: Not a finite 2-D point, or the model has no mocap body ``target``.
    """
    point = as_point(target)
    bid = (index or SceneIndex(model)).target_body
    if bid < 0 or model.body_mocapid[bid] < 0:
        raise ValueError("set_target: the model has no mocap body named 'target'")
    world = to_world(point)
    data.mocap_pos[model.body_mocapid[bid]] = world
    model.body_pos[bid] = world
