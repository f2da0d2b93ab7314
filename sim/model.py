"""MuJoCo models of planar arms: the shipped paper arm and an MjSpec builder for any chain.

The solver's plane (paper x, y) is MuJoCo's world x-z plane: a paper point ``(x, y)`` is the
world point ``(x, 0, y)``. Hinges turn about the world y axis with axis ``(0, -1, 0)``, so that a
positive joint angle is counter-clockwise in the paper plane (see :mod:`sim.setpoints`).

Every numeric parameter of the models lives here, once: :func:`build_scene` uses these
constants, and ``models/arm5/*.xml`` repeats them for the paper's arm (``tests/test_model.py``
checks that the shipped files and :func:`build_scene` compile to the same model).

Values and where they come from:

- Link radius 0.05 and obstacle radius 0.1: :mod:`bezier_ik.scenes` (the paper gives none).
- Link mass 1 kg per link unit (a slender rod); the paper's arm is kinematic and gives none.
- Joint ranges: base +-100 deg (the first link may dip 10 deg below horizontal, into the floor's
  clearance), other joints +-170 deg (room for the folded poses of near-base targets).
- Servos: each joint is a position servo tuned on its own inertia ``I`` (the distal sub-chain,
  straight, about the joint, plus armature): ``kp = I w^2``, joint damping ``2 zeta I w``, with
  ``w`` = :data:`SERVO_OMEGA` (100 rad/s) and ``zeta`` = :data:`DAMPING_RATIO` (1.5;
  ``dampratio`` uses a reflected inertia and is badly underdamped on this chain). Force limit
  ``kp *``
  :data:`FORCE_LIMIT_ERROR`: the servo saturates on large jumps.
- Gravity is fully compensated on every link (``gravcomp="1"``), as a real arm's controller
  would; the servos then hold any pose with zero steady-state error.
- ``implicitfast`` at 2 ms: stiff servo damping is integrated implicitly.
- Contacts: margin = gap = 0 on every geom, so there is a contact (and a force) only where geoms
  touch; near misses (closer than :data:`NEAR_MISS_GAP`) are measured by :class:`sim.arm.Arm`
  with ``mj_geomDistance``, not by MuJoCo's contact margin (which would exert forces).
- Obstacle slots are static bodies with one capsule each; :func:`set_obstacles` moves them and
  refreshes their collision bounds (``geom_rbound``, ``geom_aabb``, the body's BVH), so the
  mid-phase stays on and a filled slot collides like a compiled obstacle.
- A gradient skybox (:data:`SKYBOX_RGB`), so renders above the horizon are not black.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

from . import _checks, _gl

_gl.configure()

import mujoco  # noqa: E402
import numpy as np  # noqa: E402
import numpy.typing as npt  # noqa: E402

from bezier_ik.chain import as_joints, as_point, link_lengths  # noqa: E402
from bezier_ik.obstacles import Capsule, as_obstacles  # noqa: E402

from .setpoints import HINGE_AXIS  # noqa: E402

__all__ = [
    "ARM5_DIR",
    "ARM5_SCENE",
    "ARM5_XML",
    "ARMATURE",
    "BASE_RANGE",
    "DAMPING_RATIO",
    "FLOOR_CLEARANCE",
    "FLOOR_HALF_SIZE",
    "FLOOR_THICKNESS",
    "FORCE_LIMIT_ERROR",
    "INTEGRATOR",
    "JOINT_RANGE",
    "LINK_MASS_PER_LENGTH",
    "LINK_RADIUS",
    "NEAR_MISS_GAP",
    "OBSTACLE_HALF_WIDTH",
    "SERVO_OMEGA",
    "SKYBOX_RGB",
    "SKYBOX_SIZE",
    "TIMESTEP",
    "as_capsules",
    "build_scene",
    "camera_poses",
    "floor_height",
    "joint_ranges",
    "load_arm5",
    "servo_parameters",
    "set_obstacles",
    "set_target",
    "to_world",
]

ARM5_DIR = Path(__file__).resolve().parent.parent / "models" / "arm5"
"""Folder of the paper's arm: ``arm5.xml`` (robot), ``scene.xml`` (robot + world)."""
ARM5_XML = ARM5_DIR / "arm5.xml"
ARM5_SCENE = ARM5_DIR / "scene.xml"

LINK_RADIUS = 0.05
"""Radius of the link capsules [link units] (``bezier_ik.scenes.PAPER_LINK_RADIUS``)."""
LINK_MASS_PER_LENGTH = 1.0
"""Mass of a link per unit of length [kg / link unit]."""
TIMESTEP = 0.002
"""Physics step [s]."""
INTEGRATOR = "implicitfast"
"""MuJoCo integrator: implicit in velocity, so stiff damping stays stable at 2 ms."""
BASE_RANGE = math.radians(100.0)
"""Half range of the base joint [rad]."""
JOINT_RANGE = math.radians(170.0)
"""Half range of every other joint [rad]."""
ARMATURE = 0.05
"""Rotor inertia added to every joint [kg m^2]; keeps the distal joints' inertia well posed."""
SERVO_OMEGA = 100.0
"""Natural frequency of every joint servo on its own inertia [rad/s]."""
DAMPING_RATIO = 1.5
"""Damping ratio of every joint servo on its own inertia: overdamped, because the coupled chain
rings at 1.0 (a floor-level target then dips the tip 0.07 below it; 0.024 at 1.5)."""
FORCE_LIMIT_ERROR = 0.25
"""Force limit of each servo, as the angle error at which it saturates [rad]."""
FLOOR_CLEARANCE = 0.05
"""Gap between the floor and a link capsule lying on the paper's x axis [link units]."""
FLOOR_HALF_SIZE = 20.0
"""Smallest half width of the (box) floor [link units]; at least four chain lengths."""
FLOOR_THICKNESS = 0.1
"""Thickness of the floor box [link units]; its top face is the floor surface."""
OBSTACLE_HALF_WIDTH = 0.25
"""Half length of a disc obstacle's capsule across the arm's plane (world y) [link units]."""
NEAR_MISS_GAP = 0.01
"""Distance within which a link pair counts as a near miss [link units]. Not a contact margin:
every geom has margin = gap = 0, so MuJoCo makes contacts (and forces) only when geoms touch;
:class:`sim.arm.Arm` measures near misses with ``mj_geomDistance`` instead. (A margin would push
the arm away: MuJoCo adds both geoms' margins and ``gap`` does not lower the pair's
``includemargin``, so margin = gap = 0.01 made pairs 0.02 apart exert forces.)"""
SKYBOX_RGB = ((0.3, 0.5, 0.7), (0.0, 0.0, 0.0))
"""Top and bottom colours of the gradient skybox."""
SKYBOX_SIZE = 64
"""Width of the skybox texture [px] (height 6x): a smooth gradient needs few pixels."""

# A disabled obstacle slot is parked here, far outside any arm's reach.
_PARKED = (0.0, 1000.0, -1000.0)
_SIG_DIGITS = 4


def _round(x: float) -> float:
    """Round to a few significant digits, so the shipped MJCF can state the same numbers."""
    if x == 0:
        return 0.0
    return float(f"{x:.{_SIG_DIGITS}g}")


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


def to_world(point: npt.ArrayLike) -> np.ndarray:
    """A paper-plane point (x, y) as a MuJoCo world point (x, 0, y), shape (3,)."""
    p = np.asarray(point, dtype=float)
    return np.array([p[0], 0.0, p[1]])


def floor_height(link_radius: float = LINK_RADIUS) -> float:
    """World z of the floor surface: a link lying on paper y = 0 clears it [link units]."""
    return -(float(link_radius) + FLOOR_CLEARANCE)


def joint_ranges(n_links: int) -> np.ndarray:
    """Joint ranges (n_links, 2) [rad]: base +-BASE_RANGE, others +-JOINT_RANGE."""
    half = np.full(n_links, JOINT_RANGE)
    half[0] = BASE_RANGE
    return np.column_stack([-half, half])


def _link_inertial(length: float, radius: float) -> tuple[float, np.ndarray]:
    """Mass [kg] and principal inertia (3,) [kg m^2] about the centre of a link along z."""
    mass = LINK_MASS_PER_LENGTH * length
    transverse = mass * (3.0 * radius**2 + length**2) / 12.0
    axial = mass * radius**2 / 2.0
    return _round(mass), np.array([_round(transverse), _round(transverse), _round(axial)])


def servo_parameters(
    lengths: npt.ArrayLike, link_radius: float = LINK_RADIUS
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Position-servo gains tuned on each joint's own inertia.

    Joint ``k`` sees the sub-chain of links ``k..n`` standing straight (its largest inertia)
    plus :data:`ARMATURE`; its servo is a second-order system of natural frequency
    :data:`SERVO_OMEGA` and damping ratio :data:`DAMPING_RATIO` (overdamped) on that inertia.

    Args:
        lengths: Link lengths (n,) [link units].
        link_radius: Link capsule radius [link units].

    Returns:
        ``(kp, damping, force_limit)``, each (n,): stiffness [N m / rad], joint damping
        [N m s / rad] and actuator force limit [N m], rounded to 4 significant digits.
    """
    lengths = np.asarray(lengths, dtype=float)
    n = len(lengths)
    inertia = np.full(n, ARMATURE)
    for k in range(n):
        offset = 0.0
        for j in range(k, n):
            mass, principal = _link_inertial(lengths[j], link_radius)
            inertia[k] += principal[0] + mass * (offset + lengths[j] / 2.0) ** 2
            offset += lengths[j]
    kp = np.array([_round(i * SERVO_OMEGA**2) for i in inertia])
    damping = np.array([_round(2.0 * DAMPING_RATIO * i * SERVO_OMEGA) for i in inertia])
    force = np.array([_round(k * FORCE_LIMIT_ERROR) for k in kp])
    return kp, damping, force


def _look_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Camera ``xyaxes`` (6,) for a camera at ``eye`` looking at ``target``, world z up."""
    forward = target - eye
    forward /= np.linalg.norm(forward)
    x = np.cross(forward, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(x, forward)
    return np.round(np.concatenate([x, y]), 4)


def camera_poses(joints: npt.ArrayLike) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Positions and ``xyaxes`` of the cameras ``side`` and ``overview``, scaled to the chain.

    ``side`` looks along +y at the arm's plane, framing the half disc the arm can reach;
    ``overview`` looks at the same centre from the front left, above.

    Returns:
        Mapping from camera name to ``(pos (3,), xyaxes (6,))`` [link units].
    """
    chain = np.asarray(joints, dtype=float)
    total = float(link_lengths(chain).sum())
    centre = to_world(chain[0] + np.array([0.3, 0.5]) * total)
    side = np.round(centre + np.array([0.0, -1.7, 0.0]) * total, 4)
    over = np.round(centre + np.array([-0.9, -1.5, 0.8]) * total, 4)
    return {
        "side": (side, np.array([1.0, 0.0, 0.0, 0.0, 0.0, 1.0])),
        "overview": (over, _look_at(over, centre)),
    }


def _defaults(spec: mujoco.MjSpec) -> None:
    visual = spec.add_default("visual", spec.default)
    visual.geom.contype = 0
    visual.geom.conaffinity = 0
    visual.geom.group = 2
    visual.geom.density = 0.0
    collision = spec.add_default("collision", spec.default)
    collision.geom.group = 3
    collision.geom.type = mujoco.mjtGeom.mjGEOM_CAPSULE
    collision.geom.density = 0.0
    obstacle = spec.add_default("obstacle", spec.default)
    obstacle.geom.group = 1
    obstacle.geom.type = mujoco.mjtGeom.mjGEOM_CAPSULE
    obstacle.geom.rgba = [0.85, 0.35, 0.2, 1.0]
    obstacle.geom.density = 0.0


def _obstacle_pose(obstacle: Capsule) -> tuple[np.ndarray, np.ndarray, float, float]:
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


def build_scene(
    joints: npt.ArrayLike,
    obstacles: Sequence[Capsule] = (),
    *,
    link_radius: float = LINK_RADIUS,
    target: npt.ArrayLike | None = None,
    obstacle_slots: int | None = None,
    floor: bool = True,
) -> mujoco.MjModel:
    """Build, with MjSpec, a scene for any planar chain: arm, floor, light, cameras, obstacles.

    The arm's home pose (all joint angles zero) is the chain's links standing straight up from
    ``joints[0]``, whatever pose ``joints`` is in; only its base and link lengths are used.

    Names: bodies ``link1..linkN``, hinges ``joint1..jointN``, position actuators named like their
    joints, link geoms ``link1..linkN`` (class ``collision``) and ``link1_visual..``, site
    ``tip``, floor geom ``floor``, obstacle geoms ``obstacle0..``, mocap body and site
    ``target``, cameras ``side`` and ``overview``, keyframe ``home``.

    Args:
        joints: Joint positions (m, 2) [link units]: the base and link lengths.
        obstacles: Capsule obstacles in the paper plane.
        link_radius: Radius of the link capsules [link units], > 0.
        target: Where to put the target marker (2,) [link units]; default: the chain's tip at
            the home pose.
        obstacle_slots: Number of obstacle geoms to create (>= len(obstacles)); extra slots are
            disabled and can be filled later with :func:`set_obstacles`.
        floor: Whether to add the floor plane.

    Returns:
        The compiled model.

    Raises:
        ValueError: Bad chain, obstacle, radius, target or slot count.
    """
    chain = as_joints(joints)
    items = as_capsules(obstacles)
    radius = _checks.number("link_radius", link_radius, low=0.0, open_low=True)
    slots = len(items) if obstacle_slots is None else obstacle_slots
    if isinstance(slots, bool) or not isinstance(slots, int | np.integer) or slots < len(items):
        raise ValueError(
            f"obstacle_slots: expected an integer >= len(obstacles) = {len(items)}, "
            f"got {obstacle_slots!r}"
        )
    lengths = link_lengths(chain)
    n = len(lengths)
    base = chain[0]
    marker = base + np.array([0.0, lengths.sum()]) if target is None else as_point(target)

    spec = mujoco.MjSpec()
    spec.modelname = f"arm{n}_scene"
    spec.compiler.degree = False
    spec.compiler.autolimits = True
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    centre, _ = camera_poses(chain)["side"]
    spec.stat.center = [centre[0], 0.0, centre[2]]
    spec.stat.extent = _round(1.2 * float(lengths.sum()))
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 960
    _defaults(spec)

    sky = spec.add_texture()
    sky.name = "skybox"
    sky.type = mujoco.mjtTexture.mjTEXTURE_SKYBOX
    sky.builtin = mujoco.mjtBuiltin.mjBUILTIN_GRADIENT
    sky.rgb1, sky.rgb2 = SKYBOX_RGB
    sky.width = SKYBOX_SIZE
    sky.height = 6 * SKYBOX_SIZE
    tex = spec.add_texture()
    tex.name = "groundplane"
    tex.type = mujoco.mjtTexture.mjTEXTURE_2D
    tex.builtin = mujoco.mjtBuiltin.mjBUILTIN_CHECKER
    tex.mark = mujoco.mjtMark.mjMARK_EDGE
    tex.rgb1 = [0.2, 0.3, 0.4]
    tex.rgb2 = [0.1, 0.2, 0.3]
    tex.markrgb = [0.8, 0.8, 0.8]
    tex.width = 300
    tex.height = 300
    mat = spec.add_material()
    mat.name = "groundplane"
    mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "groundplane"
    mat.texuniform = True
    mat.texrepeat = [5.0, 5.0]
    mat.reflectance = 0.0
    link_mat = spec.add_material()
    link_mat.name = "link"
    link_mat.rgba = [0.82, 0.82, 0.82, 1.0]

    world = spec.worldbody
    light = world.add_light()
    light.name = "top"
    light.pos = to_world(base) + [0.0, -1.0, 2.0 * lengths.sum()]
    light.dir = [0.0, 0.5, -1.0]
    light.type = mujoco.mjtLightType.mjLIGHT_DIRECTIONAL
    for name, (pos, xyaxes) in camera_poses(chain).items():
        cam = world.add_camera()
        cam.name = name
        cam.pos = pos
        cam.alt.type = mujoco.mjtOrientation.mjORIENTATION_XYAXES
        cam.alt.xyaxes = xyaxes
    if floor:
        ground = world.add_geom()
        ground.name = "floor"
        # A wide box, not an infinite plane: MuJoCo draws an infinite plane as 40 000 quads,
        # about 40 % of a frame in software GL; the box's top face looks and collides the same.
        half = max(FLOOR_HALF_SIZE, 4.0 * float(lengths.sum()))
        ground.type = mujoco.mjtGeom.mjGEOM_BOX
        ground.size = [half, half, FLOOR_THICKNESS / 2]
        ground.pos = to_world(base) + [0.0, 0.0, floor_height(radius) - FLOOR_THICKNESS / 2]
        ground.material = "groundplane"
    pedestal = world.add_geom(spec.find_default("visual"))
    pedestal.name = "base"
    pedestal.type = mujoco.mjtGeom.mjGEOM_CYLINDER
    pedestal.fromto = np.concatenate(
        [to_world(base) + [0, 0, floor_height(radius)], to_world(base)]
    )
    pedestal.size = [1.6 * radius, 0.0, 0.0]
    pedestal.rgba = [0.3, 0.3, 0.3, 1.0]

    kp, damping, force = servo_parameters(lengths, radius)
    ranges = joint_ranges(n)
    parent, pos = world, to_world(base)
    for k in range(n):
        name = f"link{k + 1}"
        body = parent.add_body()
        body.name = name
        body.pos = pos
        body.gravcomp = 1.0
        mass, principal = _link_inertial(lengths[k], radius)
        body.explicitinertial = True
        body.mass = mass
        body.ipos = [0.0, 0.0, lengths[k] / 2.0]
        body.inertia = principal
        joint = body.add_joint()
        joint.name = f"joint{k + 1}"
        joint.type = mujoco.mjtJoint.mjJNT_HINGE
        joint.axis = HINGE_AXIS
        joint.range = ranges[k]
        joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        joint.armature = ARMATURE
        joint.damping = [damping[k], 0.0, 0.0]
        geom = body.add_geom(spec.find_default("collision"))
        geom.name = name
        geom.type = mujoco.mjtGeom.mjGEOM_CAPSULE
        geom.fromto = [0.0, 0.0, 0.0, 0.0, 0.0, lengths[k]]
        geom.size = [radius, 0.0, 0.0]
        vis = body.add_geom(spec.find_default("visual"))
        vis.name = f"{name}_visual"
        vis.type = mujoco.mjtGeom.mjGEOM_CAPSULE
        vis.fromto = [0.0, 0.0, 0.0, 0.0, 0.0, lengths[k]]
        vis.size = [radius, 0.0, 0.0]
        vis.material = "link"
        if k == n - 1:
            tip = body.add_site()
            tip.name = "tip"
            tip.pos = [0.0, 0.0, lengths[k]]
            tip.size = [radius / 2.0, 0.005, 0.005]  # MJCF default for unused sizes
        parent, pos = body, np.array([0.0, 0.0, lengths[k]])

    # Each obstacle is a static body holding one capsule at its origin, so that
    # set_obstacles can move it in place (a body's collision bounds are in its own frame).
    for k in range(slots):
        body = world.add_body()
        body.name = f"obstacle{k}"
        body.pos = _PARKED
        geom = body.add_geom(spec.find_default("obstacle"))
        geom.name = f"obstacle{k}"
        geom.type = mujoco.mjtGeom.mjGEOM_CAPSULE
        geom.size = [0.1, OBSTACLE_HALF_WIDTH, 0.0]

    mocap = world.add_body()
    mocap.name = "target"
    mocap.mocap = True
    mocap.pos = to_world(marker)
    site = mocap.add_site()
    site.name = "target"
    site.type = mujoco.mjtGeom.mjGEOM_SPHERE
    site.size = [1.2 * radius, 0.005, 0.005]
    site.rgba = [0.1, 0.8, 0.2, 0.6]

    for k in range(n):
        act = spec.add_actuator()
        act.name = f"joint{k + 1}"
        act.target = f"joint{k + 1}"
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.set_to_position(kp=kp[k])
        act.ctrlrange = ranges[k]
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-force[k], force[k]]
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE

    key = spec.add_key()
    key.name = "home"
    key.qpos = np.zeros(n)
    key.ctrl = np.zeros(n)
    key.mpos = to_world(marker)
    model = spec.compile()
    set_obstacles(model, items)
    return model


def load_arm5() -> mujoco.MjModel:
    """Compile the shipped scene of the paper's arm, ``models/arm5/scene.xml``."""
    return mujoco.MjModel.from_xml_path(str(ARM5_SCENE))


def _slot_ids(model: mujoco.MjModel) -> list[tuple[int, int]]:
    ids = []
    while True:
        name = f"obstacle{len(ids)}"
        bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
        gid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)
        if bid < 0 or gid < 0:
            return ids
        ids.append((bid, gid))


def set_obstacles(model: mujoco.MjModel, obstacles: Sequence[Capsule]) -> None:
    """Move and resize the model's obstacle slots in place; disable the unused ones.

    Takes effect at the next ``mj_forward``/``mj_step`` of any data of this model.

    Args:
        model: A model from :func:`build_scene` with ``obstacle_slots`` obstacle bodies.
        obstacles: At most as many capsules as the model has slots.

    Raises:
        ValueError: More obstacles than slots, or an item that is not a Capsule.
    """
    items = as_capsules(obstacles)
    ids = _slot_ids(model)
    if len(items) > len(ids):
        raise ValueError(
            f"obstacles: the model has {len(ids)} obstacle slots, got {len(items)} obstacles"
        )
    for k, (bid, gid) in enumerate(ids):
        if k < len(items):
            pos, quat, radius, half = _obstacle_pose(items[k])
            enabled = True
        else:
            pos, quat = np.array(_PARKED), np.array([1.0, 0.0, 0.0, 0.0])
            radius, half, enabled = 0.1, OBSTACLE_HALF_WIDTH, False
        model.body_pos[bid] = pos
        model.body_quat[bid] = quat
        model.geom_size[gid] = [radius, half, 0.0]
        # Collision bounds were computed at compile time for the old size: refresh them, or the
        # broad phase misses a slot that grew (tests/test_model.py checks it).
        model.geom_rbound[gid] = radius + half
        model.geom_aabb[gid] = [0.0, 0.0, 0.0, radius, radius, radius + half]
        if model.body_bvhnum[bid] == 1:
            model.bvh_aabb[model.body_bvhadr[bid]] = model.geom_aabb[gid]
        model.geom_contype[gid] = 1 if enabled else 0
        model.geom_conaffinity[gid] = 1 if enabled else 0
        model.geom_rgba[gid, 3] = 1.0 if enabled else 0.0


def set_target(model: mujoco.MjModel, data: mujoco.MjData, target: npt.ArrayLike) -> None:
    """Move the target marker (mocap body ``target``) to a paper-plane point.

    Raises:
        ValueError: Not a finite 2-D point, or the model has no ``target`` body.
    """
    point = as_point(target)
    bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "target")
    if bid < 0 or model.body_mocapid[bid] < 0:
        raise ValueError("set_target: the model has no mocap body named 'target'")
    world = to_world(point)
    data.mocap_pos[model.body_mocapid[bid]] = world
    model.body_pos[bid] = world
