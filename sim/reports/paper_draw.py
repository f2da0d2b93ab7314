"""Drawing in the paper's plane for its figures: poses, curves, control polygons, obstacles.

Every panel of the paper report is drawn with these, so the figures share one look: the start
pose dashed grey, the curve dashed, the control polygon dotted with P1 a square, the target an
orange ring (as in the paper), obstacles red; axes in link units, a legend that names each kind
of line once. Attempts of an obstacle search take :data:`ATTEMPT_COLOURS` in order: the
paper's purple, blue and black for its first, second and third attempt.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Polygon

from bezier_ik.chain import link_lengths
from bezier_ik.curves import sample_curve

__all__ = [
    "ATTEMPT_COLOURS",
    "attempt_colour",
    "draw_curve",
    "draw_obstacles",
    "draw_pose",
    "draw_start",
    "draw_target",
    "frame",
    "kind_handles",
    "legend",
    "save",
]

ATTEMPT_COLOURS = ("tab:purple", "tab:blue", "black", "tab:green", "tab:olive", "tab:brown")
"""Colour of attempt 1, 2, 3, ...: the paper's (Fig. 9: purple, blue, black), then ours."""

START_COLOUR = "0.55"
"""The start pose (the paper draws it black; grey here keeps it apart from attempt 3)."""


def attempt_colour(index: int) -> str:
    """Colour of the attempt at ``index`` (0 for the first)."""
    return ATTEMPT_COLOURS[index % len(ATTEMPT_COLOURS)]


def draw_pose(ax: Any, joints: Any, *, label: str | None = None, **style: Any) -> Any:
    """Links as lines, joints as dots; returns the line."""
    array = np.asarray(joints, dtype=float)
    style = {"lw": 2.0, "ls": "-", "marker": "o", "markersize": 3, **style}
    (line,) = ax.plot(array[:, 0], array[:, 1], label=label, **style)
    return line


def draw_start(ax: Any, joints: Any) -> Any:
    """The start pose, dashed grey, labelled."""
    return draw_pose(ax, joints, label="start pose", color=START_COLOUR, lw=1.2, ls="--")


def draw_curve(
    ax: Any, result: Any, *, color: str = "tab:blue", alpha: float = 1.0, labels: bool = True
) -> None:
    """The result's curve (dashed), control polygon (dotted) and P1 (square), if it has one."""
    cp = getattr(result, "control_points", None)
    curve = sample_curve(getattr(result, "info", {}) or {}, cp, 100)
    if curve is not None:
        ax.plot(
            curve[:, 0], curve[:, 1], "--", color=color, lw=1, alpha=alpha,
            label="curve" if labels else None,
        )  # fmt: skip
    if cp is not None:
        cp = np.asarray(cp, dtype=float)
        ax.plot(
            cp[:, 0], cp[:, 1], ":", color=color, lw=1, alpha=alpha,
            label="control polygon" if labels else None,
        )  # fmt: skip
        ax.plot(
            cp[1, 0], cp[1, 1], "s", color=color, markersize=5, alpha=alpha,
            label="P1" if labels else None,
        )  # fmt: skip


def draw_target(ax: Any, target: Any) -> None:
    """The target: an orange ring, as in the paper."""
    x, y = np.asarray(target, dtype=float)
    ax.plot(x, y, "o", color="tab:orange", markersize=9, mfc="none", mew=2, label="target")


def _outline(a: np.ndarray, b: np.ndarray, radius: float, n: int = 24) -> np.ndarray:
    """Vertices of the capsule a-b of this radius: two half circles joined by straight sides."""
    axis = b - a
    angle = float(np.arctan2(axis[1], axis[0])) if np.any(axis) else 0.0
    half = np.linspace(-np.pi / 2, np.pi / 2, n)
    ends = [
        b + radius * np.column_stack([np.cos(angle + half), np.sin(angle + half)]),
        a + radius * np.column_stack([np.cos(angle + np.pi + half), np.sin(angle + np.pi + half)]),
    ]
    return np.vstack(ends)


def draw_obstacles(ax: Any, obstacles: Sequence[Any], *, label: str = "obstacle") -> None:
    """Capsule obstacles, filled red, true to size; the first carries the legend label."""
    for i, obstacle in enumerate(obstacles):
        name = label if i == 0 else None
        a, b = np.asarray(obstacle.a, dtype=float), np.asarray(obstacle.b, dtype=float)
        if np.array_equal(a, b):
            patch = Circle(tuple(a), obstacle.radius, color="tab:red", alpha=0.8, label=name)
        else:
            patch = Polygon(_outline(a, b, obstacle.radius), color="tab:red", alpha=0.8, label=name)
        ax.add_patch(patch)


def frame(
    ax: Any, joints: Any, *, title: str | None = None, below: float = 0.1, fontsize: int = 8
) -> None:
    """Equal axes around the arm's reach, labelled in link units.

    ``below`` is the share of the chain's length shown under the base.
    """
    chain = np.asarray(joints, dtype=float)
    total = float(link_lengths(chain).sum())
    ax.set_xlim(chain[0, 0] - 0.5 * total, chain[0, 0] + 1.05 * total)
    ax.set_ylim(chain[0, 1] - below * total, chain[0, 1] + 1.15 * total)
    ax.set_aspect("equal")
    ax.grid(True, lw=0.3)
    ax.set_xlabel("x [link units]", fontsize=fontsize)
    ax.set_ylabel("y [link units]", fontsize=fontsize)
    ax.tick_params(labelsize=fontsize - 1)
    if title:
        ax.set_title(title, fontsize=fontsize)


def kind_handles() -> list[tuple[Any, str]]:
    """Legend entries for the curve, control polygon and P1 when each attempt has its colour."""
    grey = "0.3"
    return [
        (Line2D([], [], ls="--", color=grey, lw=1), "curve (attempt's colour)"),
        (Line2D([], [], ls=":", color=grey, lw=1), "control polygon"),
        (Line2D([], [], ls="", marker="s", color=grey, markersize=5), "P1"),
    ]


def legend(target: Any, *axes: Any, extra: Sequence[tuple[Any, str]] = (), **options: Any) -> Any:
    """A legend on ``target`` (an axis or the figure) naming each label of ``axes`` once.

    Args:
        target: Where the legend goes.
        *axes: Axes whose labelled artists it lists (default: ``target``).
        extra: More (handle, label) entries, after those.
        **options: Passed to matplotlib's ``legend``.

    Returns:
        The legend.
    """
    seen: dict[str, Any] = {}
    for ax in axes or (target,):
        handles, labels = ax.get_legend_handles_labels()
        for handle, text in zip(handles, labels, strict=True):
            seen.setdefault(text, handle)
    for handle, text in extra:
        seen.setdefault(text, handle)
    return target.legend(list(seen.values()), list(seen), fontsize=7, **options)


def save(fig: Any, path: str | os.PathLike[str], *, dpi: int = 110) -> Path:
    """Write the figure as PNG atomically (temporary name, then rename); returns the path."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = out.with_name(f".{out.name}.partial")
    fig.savefig(partial, dpi=dpi, format="png")
    os.replace(partial, out)
    return out
