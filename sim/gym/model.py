"""The env's MuJoCo model: the compiled scene or an MJCF file, checked; render settings; camera.

An MJCF file for ``PlanarArmReachEnv(xml_file=...)`` must be a planar chain in this project's
form (:mod:`sim.pipeline.index` names it): hinges ``joint1..jointN`` on bodies ``link1..linkN``
turning about the world axis ``(0, -1, 0)``, one position servo per hinge, a site ``tip`` at the
end, the links standing straight up in the world x-z plane at ``qpos = 0``, and a mocap body
``target``; a ``floor`` geom, obstacle slots ``obstacle0..`` and the cameras are optional.
:func:`load_scene` checks each of these and says which one fails.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import numpy.typing as npt

from bezier_ik.chain import as_joints
from bezier_ik.scenes import PAPER_JOINTS

from .. import _checks
from ..pipeline.index import SceneIndex
from ..pipeline.params import LINK_RADIUS
from ..pipeline.scene import build_scene
from ..pipeline.setpoints import HINGE_AXIS

__all__ = [
    "FAST_RENDER_FLAGS",
    "PLANE_TOLERANCE",
    "SceneFacts",
    "check_camera",
    "env_model",
    "fast_render",
    "load_scene",
    "scene_facts",
    "side_view",
]

PLANE_TOLERANCE = 1e-6
"""How far a file's chain may stray from the x-z plane, or from straight up [link units]."""

FAST_RENDER_FLAGS = (
    mujoco.mjtRndFlag.mjRND_SHADOW,
    mujoco.mjtRndFlag.mjRND_SKYBOX,
    mujoco.mjtRndFlag.mjRND_REFLECTION,
)
"""Scene render flags :func:`fast_render` turns off (software GL pays most for these)."""


def fast_render(model: mujoco.MjModel) -> None:
    """Model settings for fast off-screen frames: no shadow map, no multisampling.

    With the scene flags of :data:`FAST_RENDER_FLAGS` off as well (the env sets them on its
    viewer), a 480x480 frame renders several times faster in software GL (``scripts/bench_env.py``).
    Must run before the first render: the GL context copies these at creation.
    """
    model.vis.quality.offsamples = 0
    model.vis.quality.shadowsize = 0
    model.light_castshadow[:] = False


def env_model(
    joints: npt.ArrayLike | None,
    xml_file: str | os.PathLike[str] | None,
    obstacle_slots: int | None,
    link_radius: float | None,
) -> mujoco.MjModel:
    """The env's model: ``build_scene`` of ``joints``, or the checked model of ``xml_file``.

    Args:
        joints: Home chain (m, 2) [link units]; None: the paper's arm. Only without a file.
        xml_file: An MJCF file in this project's form (module doc), or None.
        obstacle_slots: Slots to compile (default 3); with a file, the file's count them.
        link_radius: Link capsule radius [link units] (default 0.05); only without a file.

    Raises:
        FileNotFoundError: ``xml_file`` does not exist.
        TypeError, ValueError: A bad argument, ``joints`` or ``link_radius`` with a file, or a
            file that breaks the form.
    """
    if xml_file is None:
        home = as_joints(PAPER_JOINTS if joints is None else joints, name="joints")
        slots = _checks.count("obstacle_slots", 3 if obstacle_slots is None else obstacle_slots)
        radius = LINK_RADIUS if link_radius is None else link_radius
        radius = _checks.number("link_radius", radius, low=0.0, open_low=True)
        return build_scene(home, link_radius=radius, obstacle_slots=slots)
    for name, value in (("joints", joints), ("link_radius", link_radius)):
        if value is not None:
            raise ValueError(
                f"{name}: expected None with xml_file (the file gives the chain and its link "
                f"radius), got {value!r}"
            )
    return load_scene(xml_file)


def check_camera(model: mujoco.MjModel, camera_name: str | None) -> None:
    """Refuse a camera name the model lacks (gymnasium would fall back to a free camera).

    Raises:
        ValueError: No camera of that name (lists the model's cameras).
    """
    if camera_name is None:
        return
    if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera_name) < 0:
        names = [model.camera(i).name for i in range(model.ncam)]
        raise ValueError(f"camera_name: expected one of {names}, got {camera_name!r}")


def load_scene(path: str | os.PathLike[str]) -> mujoco.MjModel:
    """Compile an MJCF file and check that it is a planar chain in this project's form.

    Args:
        path: The MJCF file (``~`` expanded; relative to the current folder).

    Returns:
        The compiled model.

    Raises:
        FileNotFoundError: No such file.
        ValueError: MuJoCo cannot compile it, or it breaks the form (module doc): the message
            names the part.
    """
    file = Path(path).expanduser()
    if not file.is_file():
        raise FileNotFoundError(
            f"xml_file: expected an MJCF file, got {str(path)!r} (no such file)"
        )
    try:
        model = mujoco.MjModel.from_xml_path(str(file))
    except ValueError as exc:
        raise ValueError(f"xml_file {str(file)!r}: MuJoCo cannot compile it: {exc}") from exc
    scene_facts(model, name=f"xml_file {str(file)!r}")
    return model


class SceneFacts:
    """What the env reads off a checked model at ``qpos = 0``.

    Attributes:
        index: The model's :class:`sim.pipeline.index.SceneIndex`.
        home: Joint positions at ``qpos = 0``, base first, tip last (n+1, 2) [link units].
        link_radius: Largest radius of the link capsules [link units].
        camera: ``default_camera_config`` of a free camera that sees what ``side`` sees
            (empty without a ``side`` camera).
    """

    def __init__(
        self, index: SceneIndex, home: np.ndarray, link_radius: float, camera: dict[str, Any]
    ) -> None:
        self.index = index
        self.home = home
        self.link_radius = link_radius
        self.camera = camera


def scene_facts(model: mujoco.MjModel, *, name: str = "scene model") -> SceneFacts:
    """Check the form (module doc) and read the home chain, link radius and side view.

    Raises:
        ValueError: The model breaks the form; the message names the part.
    """
    try:
        index = SceneIndex(model)
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from exc
    hinge = mujoco.mjtJoint.mjJNT_HINGE
    if np.any(model.jnt_type != hinge) or model.nu != model.njnt:
        raise ValueError(
            f"{name}: expected {model.njnt} hinges with one servo each, got joint types "
            f"{model.jnt_type.tolist()} and {model.nu} actuators"
        )
    if index.target_body < 0 or model.body_mocapid[index.target_body] < 0:
        raise ValueError(f"{name}: expected a mocap body named 'target'")
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    mujoco.mj_camlight(model, data)
    world = np.vstack([data.xpos[index.bodies], data.site_xpos[index.tip_site]])
    off_plane = float(np.max(np.abs(world[:, 1])))
    axes = data.xaxis
    if off_plane > PLANE_TOLERANCE or not np.allclose(axes, HINGE_AXIS, atol=PLANE_TOLERANCE):
        raise ValueError(
            f"{name}: expected the chain in the world x-z plane with hinge axes {HINGE_AXIS}, "
            f"got bodies up to {off_plane:.3g} off the plane and axes {axes.round(6).tolist()}"
        )
    home = index.chain(data)
    steps = np.diff(home, axis=0)
    if np.any(np.abs(steps[:, 0]) > PLANE_TOLERANCE) or np.any(steps[:, 1] <= 0.0):
        raise ValueError(
            f"{name}: expected the links straight up (+z) at qpos = 0, got joint positions "
            f"{home.round(6).tolist()}"
        )
    radius = float(np.max(model.geom_size[index.link_geoms, 0], initial=0.0))
    if radius <= 0.0 or len(index.link_geoms) < index.n_links:
        raise ValueError(f"{name}: expected a collision capsule on every link body")
    return SceneFacts(index, home, radius, side_view(model, data))


def side_view(model: mujoco.MjModel, data: mujoco.MjData) -> dict[str, Any]:
    """A free camera's ``default_camera_config`` that frames what the ``side`` camera frames.

    The free camera looks along the side camera's axis at the point where that axis meets the
    arm's plane (world y = 0), from a distance scaled so that its field of view
    (``model.vis.global_.fovy``) covers the same width there. ``data`` must be current
    (``mj_kinematics`` and ``mj_camlight``).

    Returns:
        ``lookat``, ``distance``, ``azimuth``, ``elevation`` [m, deg]; empty when the model has
        no ``side`` camera or it does not face the plane.
    """
    cam = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, "side")
    if cam < 0:
        return {}
    pos = data.cam_xpos[cam].copy()
    forward = -data.cam_xmat[cam].reshape(3, 3)[:, 2]
    if abs(forward[1]) < 1e-9 or -pos[1] / forward[1] <= 0.0:
        return {}
    along = -pos[1] / forward[1]
    scale = math.tan(math.radians(model.cam_fovy[cam]) / 2) / math.tan(
        math.radians(model.vis.global_.fovy) / 2
    )
    return {
        "lookat": pos + along * forward,
        "distance": float(along * scale),
        "azimuth": math.degrees(math.atan2(forward[1], forward[0])),
        "elevation": math.degrees(math.asin(float(np.clip(forward[2], -1.0, 1.0)))),
    }
