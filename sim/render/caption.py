"""A small caption stamped into the corner of a clip's frames: solver, target, status, time.

Text is rasterised by FreeType through matplotlib's ``ft2font`` (a core dependency; the font is
the DejaVu Sans Mono that matplotlib ships) and composited onto the frame with numpy: white
text on a translucent dark box, so it reads on the sky and the floor alike. No GL involved.
Lines that do not change are rasterised once per clip. The caption sits in the top right
corner: with the scene's ``side`` camera that is outside the disc the arm can reach, so it
hides neither the arm nor its trail.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["Caption", "time_line", "trial_lines"]

_BOX_ALPHA = 0.6
"""Opacity of the dark box behind the text (0-1)."""


def _font_file() -> str:
    import matplotlib  # noqa: PLC0415 (only clips with captions need it)

    shipped = Path(matplotlib.get_data_path()) / "fonts" / "ttf" / "DejaVuSansMono.ttf"
    if shipped.is_file():
        return str(shipped)
    from matplotlib.font_manager import FontProperties, findfont  # noqa: PLC0415

    return findfont(FontProperties(family="monospace"))


@lru_cache(maxsize=8)
def _font(size_px: int) -> Any:
    from matplotlib import ft2font  # noqa: PLC0415 (only clips with captions need it)

    font = ft2font.FT2Font(_font_file())
    font.set_size(size_px, 72)  # 72 dpi: one point is one pixel
    return font


@lru_cache(maxsize=256)
def _rasterise(text: str, size_px: int) -> np.ndarray:
    """Coverage (rows, cols) in [0, 1] of one line, its baseline at the same row for any text."""
    font = _font(size_px)
    font.clear()
    font.set_text(text, 0.0)
    font.draw_glyphs_to_bitmap(antialiased=True)
    image = np.asarray(font.get_image(), dtype=np.float32) / 255.0
    descent = int(round(font.get_descent() / 64.0))  # FreeType's 26.6 fixed point
    rows, baseline = int(math.ceil(1.3 * size_px)), int(math.ceil(1.0 * size_px))
    top = baseline - (image.shape[0] - descent)
    out = np.zeros((rows, image.shape[1]), dtype=np.float32)
    src = image[max(0, -top) :]
    start = max(0, top)
    take = min(len(src), rows - start)
    out[start : start + take] = src[:take]
    return out


class Caption:
    """Stamps lines of text into the top-right corner of frames of one size.

    Args:
        height: Frame height [px]; the text is about 1/40 of it (9 to 24 px per em).
    """

    def __init__(self, height: int) -> None:
        self.size = int(np.clip(round(height / 40), 9, 24))
        self.pad = max(2, self.size // 3)

    def coverage(self, lines: Sequence[str]) -> np.ndarray:
        """The text's coverage (rows, cols) in [0, 1], lines stacked top to bottom."""
        images = [_rasterise(line, self.size) for line in lines if line]
        if not images:
            return np.zeros((0, 0), dtype=np.float32)
        width = max(image.shape[1] for image in images)
        return np.vstack([np.pad(im, ((0, 0), (0, width - im.shape[1]))) for im in images])

    def stamp(self, frame: np.ndarray, lines: Sequence[str]) -> np.ndarray:
        """Draw ``lines`` onto ``frame`` (height, width, 3) uint8 in place; returns it.

        Text wider or taller than the frame is cut at its edge.
        """
        text = self.coverage(lines)
        if text.size == 0:
            return frame
        pad = self.pad
        rows = min(text.shape[0] + 2 * pad, frame.shape[0])
        cols = min(text.shape[1] + 2 * pad, frame.shape[1])
        region = frame[:rows, frame.shape[1] - cols :]
        box = region.astype(np.float32) * (1.0 - _BOX_ALPHA)
        ink = np.zeros((rows, cols), dtype=np.float32)
        inner = text[: max(0, rows - pad), : max(0, cols - pad)]
        ink[pad : pad + inner.shape[0], pad : pad + inner.shape[1]] = inner
        box += (255.0 - box) * ink[..., None]
        region[:] = np.clip(box, 0, 255).astype(np.uint8)
        return frame


def trial_lines(trial: Any) -> tuple[str, str]:
    """The caption's fixed lines for a trial: what was asked, and what the solver and MuJoCo said.

    Returns:
        ``("<solver>  target (x, y)[  +k obstacles]", "IK <status>  trial <outcome>")``.
    """
    ik = getattr(trial, "ik", None)
    first = str(getattr(trial, "solver", None) or getattr(ik, "solver", ""))
    if getattr(trial, "target", None) is not None:
        target = ", ".join(f"{v:.3g}" for v in np.asarray(trial.target, dtype=float))
        first += f"  target ({target})"
    obstacles = len(getattr(trial, "obstacles", ()) or ())
    if obstacles:
        first += f"  +{obstacles} obstacle{'s' if obstacles > 1 else ''}"
    status = getattr(trial, "status", None) or getattr(ik, "status", "")
    second = f"IK {getattr(status, 'value', status)}"
    if getattr(trial, "outcome", None):
        second += f"  trial {trial.outcome}"
    return first, second


def time_line(t: float, end: float, reach_error: float, settle_time: float | None = None) -> str:
    """The caption's changing line: reach error [link units] and simulated time [s].

    The clock stops at ``end`` (the clip then holds the final pose) and says ``settled`` from
    ``settle_time`` on.
    """
    line = f"reach error {reach_error:.1e}  " if math.isfinite(reach_error) else ""
    line += f"t {min(t, end):.2f} s"
    if settle_time is not None and math.isfinite(settle_time) and t >= settle_time:
        line += "  settled"
    return line
