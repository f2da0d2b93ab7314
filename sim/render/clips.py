"""Clips of trials: frames written to mp4 (H.264 through imageio-ffmpeg) or gif files.

Every clip is written to a temporary name beside its path and renamed into place when it is
complete (:func:`sim._files.atomic_path`): an interrupted render leaves no truncated file.

A gif has 256 colours. One palette serves the whole clip: Pillow's median cut over a sample of
its frames for the scene, plus reserved shades of every overlay colour (lighting darkens them,
highlights saturate them), so that the small orange target and the thin curve keep their
colours instead of being merged into the scene's greys. Frame delays are whole centiseconds in
a gif: they are distributed so that the clip plays at the requested rate on average (30 fps:
30, 40, 30 ms).
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import imageio.v2 as iio
import numpy as np

from .._files import atomic_path
from .backend import check_backend
from .frames import HOLD_AFTER, trial_frames
from .overlay import OverlayStyle

__all__ = ["CLIP_FORMATS", "GIF_MAX_FPS", "gif_delays", "render_trial", "write_clip"]

CLIP_FORMATS = (".mp4", ".gif")
"""Clip file extensions :func:`write_clip` understands."""

GIF_MAX_FPS = 50.0
"""Highest gif frame rate [1/s]: delays are whole centiseconds, and viewers slow down delays
shorter than 2 cs."""

_SHADES = np.linspace(0.3, 1.6, 12)
"""Brightness factors of the reserved shades of each overlay colour (above 1: highlights)."""


def _reserved_colours(style: OverlayStyle | None = None) -> np.ndarray:
    """Palette entries (K, 3) uint8 kept for the overlays: shades of each overlay colour."""
    style = style or OverlayStyle()
    colours = [style.target, style.curve, style.polygon, style.points, style.trail, style.contact]
    rgb = np.array([c[:3] for c in colours], dtype=float)
    shades = np.concatenate([rgb * k for k in _SHADES])
    return np.unique(np.clip(np.round(255 * shades), 0, 255).astype(np.uint8), axis=0)


def gif_delays(count: int, fps: float) -> list[int]:
    """Delays [ms] of ``count`` gif frames, whole centiseconds, averaging ``1000 / fps``."""
    ticks = np.round(np.arange(count + 1) * 100.0 / fps).astype(int)
    return (10 * np.maximum(np.diff(ticks), 1)).tolist()


def _write_gif(frames: Sequence[np.ndarray], path: Path, fps: float) -> None:
    from PIL import Image  # noqa: PLC0415 (Pillow: imageio's own image library)

    reserved = _reserved_colours()
    step = max(1, len(frames) // 8)
    sample = Image.fromarray(np.concatenate(list(frames[::step]), axis=0))
    scene = sample.quantize(256 - len(reserved), method=Image.Quantize.MEDIANCUT)
    entries = (scene.getpalette() or [])[: 3 * (256 - len(reserved))]
    palette = Image.new("P", (1, 1))
    palette.putpalette(entries + reserved.ravel().tolist())
    images = [
        Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in frames
    ]
    images[0].save(
        path,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=gif_delays(len(images), fps),
        loop=0,
    )


def write_clip(frames: Iterable[np.ndarray], path: str | os.PathLike[str], fps: float = 30) -> Path:
    """Write frames to an mp4 (H.264 through imageio-ffmpeg) or gif file, chosen by extension.

    Args:
        frames: Images (height, width, 3) uint8, all the same size; mp4 needs even sizes.
        path: Output file ending in ``.mp4`` or ``.gif``; parent folders are created.
        fps: Frame rate [1/s].

    Returns:
        The path written.

    Raises:
        ValueError: Unknown extension, no frames, an odd size for mp4, or more than
            :data:`GIF_MAX_FPS` for gif.
    """
    out = Path(path)
    suffix = out.suffix.lower()
    if suffix not in CLIP_FORMATS:
        raise ValueError(f"path: expected a file ending in {' or '.join(CLIP_FORMATS)}, got {out}")
    if not np.isfinite(fps) or fps <= 0:
        raise ValueError(f"fps: expected a positive frame rate, got {fps!r}")
    if suffix == ".gif" and fps > GIF_MAX_FPS:
        raise ValueError(f"fps: expected at most {GIF_MAX_FPS:g} for a gif, got {fps!r}")
    iterator = iter(frames)
    first = next(iterator, None)
    if first is None:
        raise ValueError("frames: expected at least one frame, got none")
    height, width = first.shape[:2]
    if suffix == ".mp4" and (width % 2 or height % 2):
        raise ValueError(f"size: mp4 needs an even width and height, got {width}x{height}")
    with atomic_path(out) as temporary:
        if suffix == ".gif":
            _write_gif([first, *iterator], temporary, fps)
        else:
            _write_mp4(first, iterator, temporary, fps)
    return out


def _write_mp4(first: np.ndarray, rest: Iterable[np.ndarray], path: Path, fps: float) -> None:
    writer = iio.get_writer(
        path,
        format="FFMPEG",
        mode="I",
        fps=fps,
        codec="libx264",
        pixelformat="yuv420p",
        macro_block_size=2,
        ffmpeg_log_level="error",
        output_params=["-preset", "veryfast"],
    )
    try:
        writer.append_data(first)
        for frame in rest:
            writer.append_data(frame)
    finally:
        # Also on an exception: imageio's own __exit__ then leaves ffmpeg running, and it
        # would write the file after the caller has removed it.
        writer.close()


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
    hold: float = HOLD_AFTER,
    caption: bool = True,
) -> Path:
    """Render a trial's recorded motion to a clip (mp4 or gif, by extension).

    The model is rebuilt from the trial with
    ``sim.pipeline.scene.build_scene(trial.start, trial.obstacles, link_radius=..., target=...)``.

    Args:
        trial: A :class:`sim.pipeline.result.TrialResult`.
        path: Output file ending in ``.mp4`` or ``.gif``.
        fps: Frame rate [1/s]; the recording is resampled to it.
        width: Image width [px].
        height: Image height [px].
        quality: Shadows, reflections and multisampling on (slower).
        overlays: Draw the curve, control polygon, target, trail, attempts and contacts.
        camera: Camera name (moved back if the target or the arm would leave the picture).
        hold: How long the final pose stays on screen after the recording ends [s].
        caption: Stamp solver, target, IK status, outcome, reach error and time in a corner.

    Returns:
        The path written.

    Raises:
        RenderUnavailableError: Off-screen rendering does not work here.
        ValueError: Bad size, frame rate or extension.
    """
    from ..pipeline.scene import build_scene  # noqa: PLC0415 (imports mujoco)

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
        hold=hold,
        caption=caption,
    )
    return write_clip(frames, path, fps)
