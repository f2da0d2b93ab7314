"""MuJoCo scenes of planar arms: the shipped paper arm, and an MjSpec builder for any chain.

The solver's plane (paper x, y) is MuJoCo's world x-z plane: a paper point ``(x, y)`` is the
world point ``(x, 0, y)``. Hinges turn about the world y axis with axis ``(0, -1, 0)``, so that
a positive joint angle is counter-clockwise in the paper plane (:mod:`sim.pipeline.setpoints`).
Every number comes from :mod:`sim.pipeline.params`; every name follows
:mod:`sim.pipeline.index`.

The MJCF of the paper's arm ships inside the package (``sim/models/arm5``, loaded with
``importlib.resources``), so an installed copy needs no checkout. Obstacle slots are static
bodies with one capsule each; :func:`sim.pipeline.index.set_obstacles` moves them and refreshes
their collision bounds, so the mid-phase stays on and a filled slot collides like a compiled
obstacle.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from importlib import resources
from pathlib import Path

import mujoco
import numpy as np
import numpy.typing as npt

from bezier_ik.chain import as_joints, as_point, link_lengths
from bezier_ik.obstacles import Capsule

from .. import _checks
from .index import PARKED, as_capsules, set_obstacles
from .params import (
    ARMATURE,
    FLOOR_HALF_SIZE,
    FLOOR_THICKNESS,
    LINK_RADIUS,
    OBSTACLE_HALF_WIDTH,
    SKYBOX_RGB,
    SKYBOX_SIZE,
    TIMESTEP,
    camera_poses,
    floor_height,
    joint_ranges,
    link_inertial,
    rounded,
    servo_parameters,
    to_world,
)
from .setpoints import HINGE_AXIS

__all__ = ["ARM5_SCENE", "ARM5_XML", "build_scene", "load_arm5", "model_file"]

_MODELS = resources.files("sim") / "models"

ARM5_SCENE = Path(str(_MODELS / "arm5" / "scene.xml"))
"""The paper's arm in its world (floor, light, cameras, target, the two discs of Fig. 10 b)."""
ARM5_XML = Path(str(_MODELS / "arm5" / "arm5.xml"))
"""The paper's arm alone (included by :data:`ARM5_SCENE`)."""


def model_file(name: str = "scene.xml", robot: str = "arm5") -> Path:
    """Path of a shipped MJCF file.

    Raises:
        FileNotFoundError: No such shipped file (the message lists the shipped ones).
    """
    folder = _MODELS / robot
    path = folder / name
    if not path.is_file():
        shipped = sorted(p.name for p in folder.iterdir()) if folder.is_dir() else []
        raise FileNotFoundError(f"no shipped model {robot}/{name}; shipped: {shipped}")
    return Path(str(path))


def load_arm5() -> mujoco.MjModel:
    """Compile the shipped scene of the paper's arm (:data:`ARM5_SCENE`)."""
    return mujoco.MjModel.from_xml_path(str(ARM5_SCENE))


def build_scene(
    joints: npt.ArrayLike,
    obstacles: Sequence[Capsule] = (),
    *,
    link_radius: float = LINK_RADIUS,
    target: npt.ArrayLike | None = None,
    obstacle_slots: int | None = None,
    floor: bool = True,
    extend: Callable[[mujoco.MjSpec], None] | None = None,
) -> mujoco.MjModel:
    """Build, with MjSpec, a scene for any planar chain: arm, floor, light, cameras, obstacles.

    The arm's home pose (all joint angles zero) is the chain's links standing straight up from
    ``joints[0]``, whatever pose ``joints`` is in; only its base and link lengths are used.
    Names follow :mod:`sim.pipeline.index`.

    Args:
        joints: Joint positions (m, 2) [link units]: the base and link lengths.
        obstacles: Capsule obstacles in the paper plane.
        link_radius: Radius of the link capsules [link units], > 0.
        target: Where to put the target marker (2,) [link units]; default: the chain's tip at
            the home pose.
        obstacle_slots: Number of obstacle geoms to create (>= len(obstacles)); extra slots are
            disabled and can be filled later with :func:`sim.pipeline.index.set_obstacles`.
        floor: Whether to add the floor.
        extend: Called with the finished spec just before it compiles, to add elements that
            only some users need (the trials' sensors: :mod:`sim.pipeline.sensors`).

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
    marker = chain[0] + np.array([0.0, lengths.sum()]) if target is None else as_point(target)

    spec = _spec(chain, lengths)
    _assets(spec)
    _world(spec, chain, lengths, radius, floor)
    _arm(spec, chain[0], lengths, radius)
    _obstacle_slots(spec, slots)
    _target(spec, marker, radius)
    _actuators(spec, lengths, radius)
    key = spec.add_key()
    key.name = "home"
    key.qpos = np.zeros(len(lengths))
    key.ctrl = np.zeros(len(lengths))
    key.mpos = to_world(marker)
    if extend is not None:
        extend(spec)
    model = spec.compile()
    set_obstacles(model, items)
    return model


def _spec(chain: np.ndarray, lengths: np.ndarray) -> mujoco.MjSpec:
    """An empty spec: compiler (radians), options, statistics, off-screen size, defaults."""
    spec = mujoco.MjSpec()
    spec.modelname = f"arm{len(lengths)}_scene"
    spec.compiler.degree = False
    spec.compiler.autolimits = True
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    centre, _ = camera_poses(chain)["side"]
    spec.stat.center = [centre[0], 0.0, centre[2]]
    spec.stat.extent = rounded(1.2 * float(lengths.sum()))
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 960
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
    return spec


def _assets(spec: mujoco.MjSpec) -> None:
    """The skybox, the checker floor material and the link material."""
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


def _world(
    spec: mujoco.MjSpec, chain: np.ndarray, lengths: np.ndarray, radius: float, floor: bool
) -> None:
    """Light, cameras, the floor (a wide box) and the base pedestal."""
    world = spec.worldbody
    base = chain[0]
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


def _arm(spec: mujoco.MjSpec, base: np.ndarray, lengths: np.ndarray, radius: float) -> None:
    """The chain of link bodies, each with a hinge, a collision capsule and a visual capsule."""
    _, damping, _ = servo_parameters(lengths, radius)
    ranges = joint_ranges(len(lengths))
    parent, pos = spec.worldbody, to_world(base)
    for k, length in enumerate(lengths):
        name = f"link{k + 1}"
        body = parent.add_body()
        body.name = name
        body.pos = pos
        body.gravcomp = 1.0
        mass, principal = link_inertial(length, radius)
        body.explicitinertial = True
        body.mass = mass
        body.ipos = [0.0, 0.0, length / 2.0]
        body.inertia = principal
        joint = body.add_joint()
        joint.name = f"joint{k + 1}"
        joint.type = mujoco.mjtJoint.mjJNT_HINGE
        joint.axis = HINGE_AXIS
        joint.range = ranges[k]
        joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
        joint.armature = ARMATURE
        joint.damping = [damping[k], 0.0, 0.0]
        _capsule(spec, body, "collision", name, length, radius)
        _capsule(spec, body, "visual", f"{name}_visual", length, radius).material = "link"
        if k == len(lengths) - 1:
            tip = body.add_site()
            tip.name = "tip"
            tip.pos = [0.0, 0.0, length]
            tip.size = [radius / 2.0, 0.005, 0.005]  # MJCF default for unused sizes
        parent, pos = body, np.array([0.0, 0.0, length])


def _capsule(
    spec: mujoco.MjSpec, body: mujoco.MjsBody, default: str, name: str, length: float, radius: float
) -> mujoco.MjsGeom:
    """A capsule of class ``default`` along the body's z axis, from its origin to ``length``."""
    geom = body.add_geom(spec.find_default(default))
    geom.name = name
    geom.type = mujoco.mjtGeom.mjGEOM_CAPSULE
    geom.fromto = [0.0, 0.0, 0.0, 0.0, 0.0, length]
    geom.size = [radius, 0.0, 0.0]
    return geom


def _obstacle_slots(spec: mujoco.MjSpec, slots: int) -> None:
    """Empty obstacle slots: static bodies holding one capsule at their origin.

    A body's collision bounds are in its own frame, so moving the body moves the capsule and
    its bounds together (:func:`sim.pipeline.index.set_obstacles`).
    """
    for k in range(slots):
        body = spec.worldbody.add_body()
        body.name = f"obstacle{k}"
        body.pos = PARKED
        geom = body.add_geom(spec.find_default("obstacle"))
        geom.name = f"obstacle{k}"
        geom.type = mujoco.mjtGeom.mjGEOM_CAPSULE
        geom.size = [0.1, OBSTACLE_HALF_WIDTH, 0.0]


def _target(spec: mujoco.MjSpec, marker: np.ndarray, radius: float) -> None:
    """The target marker: a mocap body with a translucent sphere site."""
    mocap = spec.worldbody.add_body()
    mocap.name = "target"
    mocap.mocap = True
    mocap.pos = to_world(marker)
    site = mocap.add_site()
    site.name = "target"
    site.type = mujoco.mjtGeom.mjGEOM_SPHERE
    site.size = [1.2 * radius, 0.005, 0.005]
    site.rgba = [0.1, 0.8, 0.2, 0.6]


def _actuators(spec: mujoco.MjSpec, lengths: np.ndarray, radius: float) -> None:
    """One position servo per hinge, named like its joint, with range and force limits."""
    kp, _, force = servo_parameters(lengths, radius)
    ranges = joint_ranges(len(lengths))
    for k in range(len(lengths)):
        act = spec.add_actuator()
        act.name = f"joint{k + 1}"
        act.target = f"joint{k + 1}"
        act.trntype = mujoco.mjtTrn.mjTRN_JOINT
        act.set_to_position(kp=kp[k])
        act.ctrlrange = ranges[k]
        act.ctrllimited = mujoco.mjtLimited.mjLIMITED_TRUE
        act.forcerange = [-force[k], force[k]]
        act.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
