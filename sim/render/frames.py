"""Frames of trials, rendered off-screen by MuJoCo with the overlays drawn in.

Fast settings (the default) turn shadows, reflections and multisampling off: in software GL they
cost about ten times the frame time. ``quality=True`` turns them back on. (The scene's floor is a
wide box rather than an infinite plane, see :mod:`sim.pipeline.scene`: MuJoCo draws an infinite
plane as 40 000 quads, which cost about 40 % of a fast frame in software GL.)
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from . import overlay
from .backend import check_backend, mujoco_module

if TYPE_CHECKING:
    import mujoco

__all__ = ["FAST_SLICES", "FAST_STACKS", "FrameRenderer", "frame_times", "project", "trial_frames"]

FAST_SLICES = 12
"""Slices of MuJoCo's built-in capsule and sphere meshes in fast mode (its default is 28)."""

FAST_STACKS = 6
"""Stacks of MuJoCo's built-in meshes in fast mode (its default is 16)."""


def frame_times(times: npt.ArrayLike, fps: float) -> np.ndarray:
    """Frame instants [s] covering a recording's ``times`` [s] at ``fps`` [1/s].

    Raises:
        ValueError: ``fps`` not positive or ``times`` empty.
    """
    t = np.asarray(times, dtype=float).ravel()
    if not np.isfinite(fps) or fps <= 0:
        raise ValueError(f"fps: expected a positive frame rate, got {fps!r}")
    if t.size == 0:
        raise ValueError("times: expected at least one recorded sample, got none")
    count = int(np.floor((t[-1] - t[0]) * fps + 1e-9)) + 1
    return t[0] + np.arange(count) / fps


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
        self.renderer = mujoco.Renderer(model, height, width)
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
) -> Iterator[np.ndarray]:
    """Yield the frames (height, width, 3) of a recorded trial at ``fps``.

    Uses the trial's ``times`` (T,) [s], ``qpos`` (T, m-1) [rad], ``ik_frames`` (one IKResult per
    recorded sample for tracking motions, else the final one), ``ik``, ``target`` and
    ``contacts``. Hinge angles are interpolated linearly between recorded samples.
    """
    style = style or overlay.OverlayStyle()
    times = np.asarray(trial.times, dtype=float).ravel()
    qpos = np.asarray(trial.qpos, dtype=float).reshape(len(times), -1)
    when = frame_times(times, fps)
    angles = np.column_stack([np.interp(when, times, qpos[:, j]) for j in range(qpos.shape[1])])
    full = _hinge_qpos(model, angles) if angles.size else np.tile(model.qpos0, (len(when), 1))
    ik_frames: Sequence[Any] = tuple(getattr(trial, "ik_frames", ()) or ())
    final_ik = getattr(trial, "ik", None) or (ik_frames[-1] if ik_frames else None)
    sample = np.clip(np.searchsorted(times, when + 1e-9, side="right") - 1, 0, len(times) - 1)
    attempts = overlay.attempt_poses(final_ik)
    contacts = tuple(getattr(trial, "contacts", ()) or ())
    obstacle_ids = _obstacle_ids(model)
    hold = 1.0 / fps
    mujoco = mujoco_module()
    tip_id = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "tip")
    tips: list[np.ndarray] = []
    with FrameRenderer(model, width=width, height=height, quality=quality, camera=camera) as frames:
        offset = None
        for i, t in enumerate(when):
            frames.update(full[i])
            if tip_id >= 0:
                tips.append(frames.data.site_xpos[tip_id].copy())
            if overlays:
                if offset is None:
                    offset = frames.toward_camera(style.depth)
                scene = frames.scene
                touched = overlay.active_contact_geoms(contacts, float(t), hold)
                overlay.highlight_geoms(
                    scene, (obstacle_ids[n] for n in touched if n in obstacle_ids), style.contact
                )
                overlay.draw_attempts(scene, attempts, offset, style)
                ik = ik_frames[sample[i]] if len(ik_frames) == len(times) else final_ik
                overlay.draw_curve(scene, ik, offset, style)
                if getattr(trial, "target", None) is not None:
                    overlay.draw_target(scene, trial.target, offset, style)
                overlay.draw_trail(scene, np.asarray(tips) + offset, style)
            yield frames.render()


def _obstacle_ids(model: mujoco.MjModel) -> dict[str, int]:
    return {
        model.geom(i).name: i
        for i in range(model.ngeom)
        if model.geom(i).name.startswith("obstacle")
    }
