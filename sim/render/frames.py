"""Frames of trials, rendered off-screen by MuJoCo with the overlays drawn in.

Fast settings (the default) turn shadows, reflections and multisampling off: in software GL they
cost about ten times the frame time. ``quality=True`` turns them back on. (The floor is a box,
not an infinite plane: see :mod:`sim.pipeline.scene`.)

A trial's clip holds its final pose for :data:`HOLD_AFTER` seconds after the recording ends (a
clip that stops as the arm arrives is over before anyone has looked), carries a caption
(:mod:`sim.render.caption`), and moves the camera back when the target, an obstacle or the arm
would leave the picture (:func:`fit_camera`: an unreachable target stays in frame).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from bezier_ik.chain import forward_kinematics, link_lengths

from .._gl import close_at_exit
from . import overlay
from .backend import check_backend, mujoco_module
from .caption import Caption, time_line, trial_lines

if TYPE_CHECKING:
    import mujoco

__all__ = [
    "FAST_SLICES",
    "FAST_STACKS",
    "FRAME_MARGIN",
    "HOLD_AFTER",
    "FrameRenderer",
    "fit_camera",
    "frame_times",
    "keep_in_frame",
    "project",
    "trial_frames",
]

FAST_SLICES = 12
"""Slices of MuJoCo's built-in capsule and sphere meshes in fast mode (its default is 28)."""

FAST_STACKS = 6
"""Stacks of MuJoCo's built-in meshes in fast mode (its default is 16)."""

HOLD_AFTER = 1.0
"""How long a trial's clip shows the final pose after the recording ends [s]."""

FRAME_MARGIN = 0.06
"""Fraction of the image's half width and height kept free around what must stay in frame."""


def frame_times(times: npt.ArrayLike, fps: float, hold: float = 0.0) -> np.ndarray:
    """Frame instants [s] covering a recording's ``times`` [s] at ``fps`` [1/s], plus ``hold``.

    Args:
        times: Recorded instants [s], increasing.
        fps: Frame rate [1/s], > 0.
        hold: Time after the last recorded instant that frames still cover [s], >= 0.

    Raises:
        ValueError: ``fps`` not positive, ``hold`` negative, or ``times`` empty.
    """
    t = np.asarray(times, dtype=float).ravel()
    if not np.isfinite(fps) or fps <= 0:
        raise ValueError(f"fps: expected a positive frame rate, got {fps!r}")
    if not np.isfinite(hold) or hold < 0:
        raise ValueError(f"hold: expected a duration >= 0 [s], got {hold!r}")
    if t.size == 0:
        raise ValueError("times: expected at least one recorded sample, got none")
    count = int(np.floor((t[-1] - t[0] + hold) * fps + 1e-9)) + 1
    return t[0] + np.arange(count) / fps


def fit_camera(
    model: mujoco.MjModel,
    points: npt.ArrayLike,
    *,
    camera: str = "side",
    width: int = 640,
    height: int = 480,
    margin: float = FRAME_MARGIN,
) -> bool:
    """Move a fixed world camera so that every point is in its image, if one is not now.

    The camera keeps its orientation; it moves sideways to centre the points and back just far
    enough to fit them (never closer than it was). Cameras on moving bodies are left alone.

    Args:
        model: The model (``cam_pos`` changed in place).
        points: World points (N, 3) to keep in frame [m].
        camera: Camera name.
        width: Image width [px].
        height: Image height [px].
        margin: Fraction of the half width and height kept free at the edges.

    Returns:
        Whether the camera moved.
    """
    mujoco = mujoco_module()
    cid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
    fixed = mujoco.mjtCamLight.mjCAMLIGHT_FIXED
    if cid < 0 or model.cam_bodyid[cid] != 0 or model.cam_mode[cid] != fixed:
        return False
    rot = np.empty(9)
    mujoco.mju_quat2Mat(rot, model.cam_quat[cid])
    rot = rot.reshape(3, 3)  # columns: the camera's x, y, z axes in the world
    rel = (np.asarray(points, dtype=float).reshape(-1, 3) - model.cam_pos[cid]) @ rot
    ty = np.tan(0.5 * np.deg2rad(model.cam_fovy[cid])) * (1.0 - margin)
    reach = np.array([ty * width / height, ty])
    depth = -rel[:, 2]  # the camera looks along its -z axis
    if np.all(depth > 0) and np.all(np.abs(rel[:, :2]) <= reach * depth[:, None]):
        return False
    centre = 0.5 * (rel[:, :2].min(axis=0) + rel[:, :2].max(axis=0))
    back = np.max(np.abs(rel[:, :2] - centre) / reach - depth[:, None])
    shift = np.array([centre[0], centre[1], max(0.0, float(back))])
    model.cam_pos[cid] += rot @ shift
    return True


def _check_size(width: int, height: int) -> None:
    for name, value in (("width", width), ("height", height)):
        if not isinstance(value, (int, np.integer)) or value < 16:
            raise ValueError(f"{name}: expected an integer number of pixels >= 16, got {value!r}")


class FrameRenderer:
    """Renders a model from one camera, with fast or quality settings.

    Args:
        model: The model (its visual settings are changed in place).
        width: Image width [px].
        height: Image height [px].
        quality: Shadows, reflections, 4x multisampling and fine meshes on; off (fast) by
            default.
        camera: Camera name.

    Raises:
        ValueError: Unknown camera or bad size.
        RenderUnavailableError: Off-screen rendering does not work here.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        *,
        width: int = 640,
        height: int = 480,
        quality: bool = False,
        camera: str = "side",
    ) -> None:
        mujoco = mujoco_module()
        _check_size(width, height)
        check_backend()
        self.model = model
        self.data = mujoco.MjData(model)
        self.camera_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        if self.camera_id < 0:
            names = [model.camera(i).name for i in range(model.ncam)]
            raise ValueError(f"camera: expected one of {names}, got {camera!r}")
        model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
        model.vis.global_.offheight = max(model.vis.global_.offheight, height)
        model.vis.quality.offsamples = 4 if quality else 0
        if not quality:
            # Coarser built-in meshes: overlay tubes are many capsules, vertex-bound in software GL.
            model.vis.quality.numslices = min(model.vis.quality.numslices, FAST_SLICES)
            model.vis.quality.numstacks = min(model.vis.quality.numstacks, FAST_STACKS)
        # Freed at exit if never closed: a context freed during interpreter teardown fails noisily.
        self.renderer = close_at_exit(mujoco.Renderer(model, height, width))
        flags = self.renderer.scene.flags
        flags[mujoco.mjtRndFlag.mjRND_SHADOW] = quality
        flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = quality

    @property
    def scene(self) -> mujoco.MjvScene:
        """The scene of the last :meth:`update` (add overlays to it before :meth:`render`)."""
        return self.renderer.scene

    def update(self, qpos: npt.ArrayLike | None = None) -> None:
        """Set the hinge angles [rad] (all of ``data.qpos`` from the start), update the scene."""
        mujoco = mujoco_module()
        if qpos is not None:
            q = np.asarray(qpos, dtype=float).ravel()
            self.data.qpos[: q.size] = q
        mujoco.mj_forward(self.model, self.data)
        self.renderer.update_scene(self.data, self.camera_id)

    def render(self) -> np.ndarray:
        """The image (height, width, 3) uint8 of the current scene."""
        return self.renderer.render()

    def toward_camera(self, distance: float) -> np.ndarray:
        """World offset (3,) of ``distance`` [m] from the scene toward the camera."""
        forward = -self.data.cam_xmat[self.camera_id].reshape(3, 3)[:, 2]
        return -forward * distance

    def close(self) -> None:
        """Free the GL context."""
        self.renderer.close()

    def __enter__(self) -> FrameRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def project(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    points: npt.ArrayLike,
    *,
    camera: str = "side",
    width: int = 640,
    height: int = 480,
) -> np.ndarray:
    """Pixel coordinates (N, 2) as (column, row) of world points (N, 3) seen by a camera."""
    mujoco = mujoco_module()
    cam = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
    rot = data.cam_xmat[cam].reshape(3, 3)
    rel = (np.asarray(points, dtype=float) - data.cam_xpos[cam]) @ rot
    fovy = np.deg2rad(model.cam_fovy[cam])
    focal = 0.5 * height / np.tan(0.5 * fovy)
    col = 0.5 * width + focal * rel[:, 0] / -rel[:, 2]
    row = 0.5 * height - focal * rel[:, 1] / -rel[:, 2]
    return np.column_stack([col, row])


def _hinge_qpos(model: mujoco.MjModel, qpos: np.ndarray) -> np.ndarray:
    """Full ``data.qpos`` rows for recorded hinge angles (T, m-1): hinges ``joint1..``."""
    mujoco = mujoco_module()
    full = np.tile(model.qpos0, (len(qpos), 1))
    for i in range(qpos.shape[1]):
        jid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"joint{i + 1}")
        adr = model.jnt_qposadr[jid] if jid >= 0 else i
        full[:, adr] = qpos[:, i]
    return full


def keep_in_frame(trial: Any, angles: np.ndarray, style: overlay.OverlayStyle) -> np.ndarray:
    """World points (N, 3) a trial's clip must show: the arm in every frame, target, obstacles.

    Args:
        trial: The trial (``start``, ``link_radius``, ``target``, ``obstacles``).
        angles: Hinge angles of the frames (F, m-1) [rad].
        style: The overlay style (the target marker's radius).
    """
    start = np.asarray(trial.start, dtype=float)
    lengths = link_lengths(start)
    discs = [
        (forward_kinematics(start[0], lengths, a), float(trial.link_radius)) for a in angles
    ]
    target = getattr(trial, "target", None)
    if target is not None:
        discs.append((np.asarray(target, dtype=float).reshape(1, 2), style.target_radius))
    for capsule in getattr(trial, "obstacles", ()) or ():
        discs.append((np.stack([capsule.a, capsule.b]), float(capsule.radius)))
    corners = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
    plane = np.concatenate([(c[:, None, :] + r * corners).reshape(-1, 2) for c, r in discs])
    return overlay.plane_to_world(plane)


def trial_frames(
    trial: Any,
    model: mujoco.MjModel,
    *,
    fps: float = 30,
    width: int = 640,
    height: int = 480,
    quality: bool = False,
    overlays: bool = True,
    camera: str = "side",
    style: overlay.OverlayStyle | None = None,
    hold: float = 0.0,
    caption: bool = False,
) -> Iterator[np.ndarray]:
    """Yield the frames (height, width, 3) of a recorded trial at ``fps``.

    Uses the trial's ``times`` (T,) [s], ``qpos`` (T, m-1) [rad], ``ik_frames`` (one IKResult per
    recorded sample for tracking motions, else the final one), ``ik``, ``target``,
    ``obstacles``, ``start`` and ``contacts``. Hinge angles are interpolated linearly between
    recorded samples; after the last one the final pose is held for ``hold`` seconds. The
    camera is moved back when the arm, target or an obstacle would leave the picture
    (:func:`fit_camera`; ``model`` is changed in place). Clips
    (:func:`sim.render.clips.render_trial`) hold :data:`HOLD_AFTER` and carry the caption;
    the bare frames here default to neither.

    Args:
        trial: A :class:`sim.pipeline.result.TrialResult` (or anything with those fields).
        model: The trial's scene.
        fps: Frame rate [1/s].
        width: Image width [px].
        height: Image height [px].
        quality: Shadows, reflections and multisampling on (slower).
        overlays: Draw the curve, control polygon, target, trail, attempts and contacts.
        camera: Camera name.
        style: Overlay colours and sizes.
        hold: How long the final pose stays on screen after the recording ends [s].
        caption: Stamp the caption (solver, target, IK status, outcome, reach error, time).

    Raises:
        ValueError: Bad size, frame rate or hold, or an unknown camera.
    """
    _check_size(width, height)
    style = style or overlay.OverlayStyle()
    times = np.asarray(trial.times, dtype=float).ravel()
    when, angles = _frame_angles(trial, times, fps, hold)
    full = _hinge_qpos(model, angles) if angles.size else np.tile(model.qpos0, (len(when), 1))
    if angles.size and getattr(trial, "start", None) is not None:
        fit_camera(
            model, keep_in_frame(trial, angles, style), camera=camera, width=width, height=height
        )
    ik_frames: Sequence[Any] = tuple(getattr(trial, "ik_frames", ()) or ())
    final_ik = getattr(trial, "ik", None) or (ik_frames[-1] if ik_frames else None)
    sample = np.clip(np.searchsorted(times, when + 1e-9, side="right") - 1, 0, len(times) - 1)
    attempts = overlay.attempt_poses(final_ik)
    contacts = tuple(getattr(trial, "contacts", ()) or ())
    obstacle_ids = _obstacle_ids(model)
    stamp = _captioner(trial, height, float(times[-1])) if caption else None
    mujoco = mujoco_module()
    tip_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "tip")
    tips: list[np.ndarray] = []
    held: np.ndarray | None = None
    with FrameRenderer(model, width=width, height=height, quality=quality, camera=camera) as frames:
        offset = None
        for i, t in enumerate(when):
            if held is not None:  # after the recording nothing changes: render the hold once
                yield held.copy()
                continue
            frames.update(full[i])
            if tip_id >= 0:
                tips.append(frames.data.site_xpos[tip_id].copy())
            if overlays:
                if offset is None:
                    offset = frames.toward_camera(style.depth)
                touched = overlay.active_contact_geoms(contacts, float(t), 1.0 / fps)
                overlay.highlight_geoms(
                    frames.scene,
                    (obstacle_ids[n] for n in touched if n in obstacle_ids),
                    style.contact,
                )
                ik = ik_frames[sample[i]] if len(ik_frames) == len(times) else final_ik
                trail = np.asarray(tips).reshape(-1, 3)
                _draw_overlays(frames.scene, trial, ik, attempts, offset, style, trail)
            image = frames.render()
            image = image if stamp is None else stamp(image, float(t))
            if t > times[-1] + 1e-9:
                held = image
            yield image


def _frame_angles(
    trial: Any, times: np.ndarray, fps: float, hold: float
) -> tuple[np.ndarray, np.ndarray]:
    """Frame instants (F,) [s] and hinge angles (F, m-1) [rad], held after the recording."""
    qpos = np.asarray(trial.qpos, dtype=float).reshape(len(times), -1)
    when = frame_times(times, fps, hold)
    angles = np.column_stack([np.interp(when, times, qpos[:, j]) for j in range(qpos.shape[1])])
    return when, angles


def _captioner(trial: Any, height: int, end: float) -> Any:
    """``stamp(image, t)``: the trial's caption drawn on a frame at simulated time ``t``."""
    caption, lines = Caption(height), trial_lines(trial)
    settle = getattr(trial, "settle_time", None) if getattr(trial, "settled", False) else None
    reach = float(getattr(trial, "reach_error", float("nan")))

    def stamp(image: np.ndarray, t: float) -> np.ndarray:
        return caption.stamp(image, [*lines, time_line(t, end, reach, settle)])

    return stamp


def _draw_overlays(
    scene: mujoco.MjvScene,
    trial: Any,
    ik: Any,
    attempts: Sequence[tuple[np.ndarray, np.ndarray | None]],
    offset: np.ndarray,
    style: overlay.OverlayStyle,
    tips: np.ndarray,
) -> None:
    """One frame's overlays: the search's attempts, the curve, the target, the tip's trail."""
    overlay.draw_attempts(scene, attempts, offset, style)
    overlay.draw_curve(scene, ik, offset, style)
    if getattr(trial, "target", None) is not None:
        overlay.draw_target(scene, trial.target, offset, style)
    overlay.draw_trail(scene, tips + offset, style)


def _obstacle_ids(model: mujoco.MjModel) -> dict[str, int]:
    return {
        model.geom(i).name: i
        for i in range(model.ngeom)
        if model.geom(i).name.startswith("obstacle")
    }
