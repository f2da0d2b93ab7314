"""Clips of trials: frames written to mp4 (H.264 through imageio-ffmpeg) or gif files."""

from __future__ import annotations

import os
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import imageio.v2 as iio
import imageio.v3 as iio3
import numpy as np

from .backend import check_backend
from .frames import trial_frames

__all__ = ["CLIP_FORMATS", "render_trial", "write_clip"]

CLIP_FORMATS = (".mp4", ".gif")
"""Clip file extensions :func:`write_clip` understands."""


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
    ``sim.pipeline.scene.build_scene(trial.start, trial.obstacles, link_radius=..., target=...)``.

    Args:
        trial: A :class:`sim.pipeline.result.TrialResult`.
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
    )
    return write_clip(frames, path, fps)
