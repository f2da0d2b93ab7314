"""Off-screen frames and clips of trials: MuJoCo's renderer, overlays, mp4/gif files.

The OpenGL backend is fixed when ``mujoco`` is first imported (``sim._gl`` picks ``egl`` unless
the user set ``MUJOCO_GL``). :func:`backend_status` checks, once per process and in a
subprocess, that the backend really renders, and falls back to ``osmesa`` when the user chose
none. This module imports ``mujoco`` only inside functions, so that it loads (and can explain
what is wrong) even when MuJoCo's import fails on a bad ``MUJOCO_GL``.

Fast settings (the default) turn shadows, reflections and multisampling off: in software GL they
cost about ten times the frame time. ``quality=True`` turns them back on.

(The scene's floor is a wide box rather than an infinite plane, see :mod:`sim.model`: MuJoCo
draws an infinite plane as 40 000 quads, which cost about 40 % of a fast frame in software GL.)
"""

from __future__ import annotations

import os
import subprocess
import sys
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import imageio.v2 as iio
import imageio.v3 as iio3
import numpy as np
import numpy.typing as npt

from . import _gl, overlay

_gl.configure()

if TYPE_CHECKING:
    import mujoco

__all__ = [
    "CLIP_FORMATS",
    "FrameRenderer",
    "RenderUnavailableError",
    "backend_status",
    "check_backend",
    "frame_times",
    "project",
    "render_trial",
    "trial_frames",
    "write_clip",
]

CLIP_FORMATS = (".mp4", ".gif")
"""Clip file extensions :func:`write_clip` understands."""

FALLBACK_BACKENDS = ("egl", "osmesa")
"""Backends tried, in order, when the user did not set ``MUJOCO_GL``."""

FAST_SLICES = 12
"""Slices of MuJoCo's built-in capsule and sphere meshes in fast mode (its default is 28)."""

FAST_STACKS = 6
"""Stacks of MuJoCo's built-in meshes in fast mode (its default is 16)."""


_PROBE = """
import mujoco
model = mujoco.MjModel.from_xml_string(
    "<mujoco><worldbody><light pos='0 0 2'/><geom type='sphere' size='0.1'/></worldbody></mujoco>"
)
model.vis.quality.offsamples = 0
data = mujoco.MjData(model)
mujoco.mj_forward(model, data)
with mujoco.Renderer(model, 16, 16) as renderer:
    renderer.update_scene(data)
    image = renderer.render()
assert image.shape == (16, 16, 3), image.shape
"""

_STATUS: dict[str, str | None] = {}


def _mujoco() -> Any:
    # On demand: importing mujoco fails outright on a bad MUJOCO_GL, which backend_status reports.
    import mujoco  # noqa: PLC0415

    return mujoco


class RenderUnavailableError(RuntimeError):
    """Off-screen rendering does not work here; the message says why in one sentence."""


def _probe(backend: str, timeout: float = 90.0) -> str | None:
    """Render a tiny model under ``backend`` in a subprocess; None if it works, else why not."""
    env = dict(os.environ, MUJOCO_GL=backend)
    try:
        done = subprocess.run(
            [sys.executable, "-c", _PROBE],
            env=env,
            capture_output=True,
            text=True,
            timeout=timeout,
            check=False,
        )
    except subprocess.TimeoutExpired:
        return f"the test render did not finish within {timeout:.0f} s"
    if done.returncode == 0:
        return None
    lines = [line.strip() for line in done.stderr.strip().splitlines() if line.strip()]
    return lines[-1] if lines else f"the test render exited with status {done.returncode}"


def _user_backend() -> str | None:
    """The ``MUJOCO_GL`` the user set, or None when ``sim._gl`` supplied the default."""
    return _gl.USER_BACKEND


def backend_status() -> str | None:
    """Whether MuJoCo can render off-screen here; probed once per process.

    When the user set ``MUJOCO_GL``, only that backend is tried. Otherwise ``egl`` then
    ``osmesa`` are tried, and a working fallback is selected (if ``mujoco`` is not imported yet).

    Returns:
        None when rendering works, else one sentence saying why not and what to do.
    """
    key = os.environ.get("MUJOCO_GL", "")
    if key in _STATUS:
        return _STATUS[key]
    user = _user_backend()
    if user is not None:
        reason = _probe(user)
        status = (
            None
            if reason is None
            else f"Off-screen rendering is unavailable: MUJOCO_GL={user} cannot render "
            f"({reason}); set MUJOCO_GL to egl or osmesa, or unset it."
        )
    else:
        reasons = {}
        status = None
        for backend in FALLBACK_BACKENDS:
            reasons[backend] = _probe(backend)
            if reasons[backend] is None:
                break
        working = [b for b, r in reasons.items() if r is None]
        current = os.environ.get("MUJOCO_GL", _gl.DEFAULT_BACKEND)
        if not working:
            detail = "; ".join(f"{b}: {r}" for b, r in reasons.items())
            status = (
                f"Off-screen rendering is unavailable: neither egl nor osmesa can render ({detail})"
                "; install Mesa's EGL (libegl1) or OSMesa (libosmesa6)."
            )
        elif working[0] != current:
            if "mujoco" not in sys.modules:
                os.environ["MUJOCO_GL"] = working[0]
            else:
                status = (
                    f"Off-screen rendering is unavailable in this process: MuJoCo was imported "
                    f"with MUJOCO_GL={current}, which cannot render, but {working[0]} can; "
                    f"run again with MUJOCO_GL={working[0]}."
                )
    _STATUS[key] = status
    _STATUS[os.environ.get("MUJOCO_GL", "")] = status
    return status


def check_backend() -> None:
    """Raise :class:`RenderUnavailableError` unless off-screen rendering works.

    Raises:
        RenderUnavailableError: With the sentence from :func:`backend_status`.
    """
    status = backend_status()
    if status is not None:
        raise RenderUnavailableError(status)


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
        mujoco = _mujoco()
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
        mujoco = _mujoco()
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
    mujoco = _mujoco()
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
    mujoco = _mujoco()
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
    mujoco = _mujoco()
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


def write_clip(frames: Iterable[np.ndarray], path: str | os.PathLike[str], fps: float = 30) -> Path:
    """Write frames to an mp4 (H.264 through imageio-ffmpeg) or gif file, chosen by extension.

    Args:
        frames: Images (height, width, 3) uint8, all the same size; mp4 needs even sizes.
        path: Output file ending in ``.mp4`` or ``.gif``; parent folders are created.
        fps: Frame rate [1/s].

    Returns:
        The path written.

    Raises:
        ValueError: Unknown extension, no frames, or an odd size for mp4.
    """
    out = Path(path)
    suffix = out.suffix.lower()
    if suffix not in CLIP_FORMATS:
        raise ValueError(f"path: expected a file ending in {' or '.join(CLIP_FORMATS)}, got {out}")
    if not np.isfinite(fps) or fps <= 0:
        raise ValueError(f"fps: expected a positive frame rate, got {fps!r}")
    out.parent.mkdir(parents=True, exist_ok=True)
    iterator = iter(frames)
    first = next(iterator, None)
    if first is None:
        raise ValueError("frames: expected at least one frame, got none")
    if suffix == ".gif":
        stack = np.stack([first, *iterator])
        iio3.imwrite(out, stack, extension=".gif", duration=1000.0 / fps, loop=0)
        return out
    height, width = first.shape[:2]
    if width % 2 or height % 2:
        raise ValueError(f"size: mp4 needs an even width and height, got {width}x{height}")
    with iio.get_writer(
        out,
        format="FFMPEG",
        mode="I",
        fps=fps,
        codec="libx264",
        pixelformat="yuv420p",
        macro_block_size=2,
        ffmpeg_log_level="error",
        output_params=["-preset", "veryfast"],
    ) as writer:
        writer.append_data(first)
        for frame in iterator:
            writer.append_data(frame)
    return out


def render_trial(
    trial: Any,
    path: str | os.PathLike[str],
    *,
    fps: float = 30,
    width: int = 640,
    height: int = 480,
    quality: bool = False,
    overlays: bool = True,
    camera: str = "side",
) -> Path:
    """Render a trial's recorded motion to a clip (mp4 or gif, by extension).

    The model is rebuilt from the trial with
    ``sim.model.build_scene(trial.start, trial.obstacles, link_radius=..., target=...)``.

    Args:
        trial: A :class:`sim.trial.TrialResult`.
        path: Output file ending in ``.mp4`` or ``.gif``.
        fps: Frame rate [1/s]; the recording is resampled to it.
        width: Image width [px].
        height: Image height [px].
        quality: Shadows, reflections and multisampling on (slower).
        overlays: Draw the curve, control polygon, target, trail, attempts and contacts.
        camera: Camera name.

    Returns:
        The path written.

    Raises:
        RenderUnavailableError: Off-screen rendering does not work here.
        ValueError: Bad size, frame rate or extension.
    """
    from .model import build_scene  # noqa: PLC0415 (imports mujoco)

    check_backend()
    model = build_scene(
        trial.start, trial.obstacles, link_radius=trial.link_radius, target=trial.target
    )
    frames = trial_frames(
        trial,
        model,
        fps=fps,
        width=width,
        height=height,
        quality=quality,
        overlays=overlays,
        camera=camera,
    )
    return write_clip(frames, path, fps)
