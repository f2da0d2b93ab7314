"""The paper's method figures, drawn from what was measured: Figs. 5, 7, 9/10 and the radii.

Fig. 9/10 is drawn in the paper's own mode; the radius figure shows the obstacle radius the
paper left open.

Each builder returns a matplotlib ``Figure`` (so tests can read its legend and colours); the
report saves it with :func:`sim.reports.paper_draw.save`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from bezier_ik.result import Status
from bezier_ik.scenes import PAPER_LINK_RADIUS, PAPER_OBSTACLE_RADIUS

from ..studies.paper_obstacles import PAPER_REJECTED, ObstacleStudy, SceneRun
from ..studies.paper_reflection import Reflection
from ..studies.paper_smoothing import SmoothingStudy, SmoothPose
from .common import figure
from .paper_draw import (
    attempt_colour,
    draw_curve,
    draw_obstacles,
    draw_pose,
    draw_start,
    draw_target,
    frame,
    kind_handles,
    legend,
)

__all__ = [
    "attempt_label",
    "figure5",
    "figure7",
    "figure9_paper",
    "figure_radius",
    "outcome",
    "point_text",
]


def attempt_label(index: int, shift: float, status: Status, reflected: bool = False) -> str:
    """Legend text of attempt ``index`` (0 for the first): its number, shift and status."""
    move = f"reflected, shift {shift:+g}" if reflected else f"shift {shift:+g}"
    return f"attempt {index + 1}: {move}, {status.value}"


def point_text(point: Any) -> str:
    """A point as ``(x, y)`` with three significant digits, or ``-`` for None."""
    return "-" if point is None else f"({point[0]:.3g}, {point[1]:.3g})"


def outcome(rejected: int | None) -> str:
    """Words for the number of attempts rejected before the first success."""
    if rejected is None:
        return "no attempt reaches collision-free"
    return f"attempt {rejected + 1} reaches ({rejected} rejected)"


def _scene_panel(ax: Any, run: SceneRun, letter: str) -> None:
    scene = run.scene
    radii = [o.radius for o in scene.obstacles]
    draw_obstacles(ax, scene.obstacles)
    draw_start(ax, scene.joints)
    for j, attempt in enumerate(run.attempts):
        colour = attempt_colour(j)
        status = attempt.status(radii, scene.link_radius)
        draw_curve(ax, attempt.result, color=colour, alpha=0.7, labels=False)
        draw_pose(
            ax, attempt.result.joints, color=colour, label=attempt_label(j, attempt.shift, status)
        )
    draw_target(ax, scene.target)
    paper = PAPER_REJECTED.get(scene.name)
    frame(
        ax,
        scene.joints,
        title=f"({letter}) {scene.name}, reading '{run.reading.key}': {outcome(run.rejected)}; "
        f"paper: attempt {paper + 1 if paper is not None else '?'}",
    )
    legend(ax, extra=kind_handles(), loc="lower right")


def figure9_paper(study: ObstacleStudy, readings: Sequence[str] = ("+x", "-x")) -> Any:
    """Fig. 9/10 in the paper's own mode: one row per reading of the shift, one column per scene.

    Attempt ``j`` is drawn in :func:`attempt_colour` ``(j)`` (the paper's purple, blue, black).
    """
    rows = [study.reading_runs(key) for key in readings]
    cols = max(len(r) for r in rows)
    fig = figure(figsize=(5.2 * cols, 5.0 * len(rows)), layout="constrained")
    for i, runs in enumerate(rows):
        for j, run in enumerate(runs):
            ax = fig.add_subplot(len(rows), cols, i * cols + j + 1)
            _scene_panel(ax, run, chr(97 + i * cols + j))
    n, k = study.options.get("n"), study.options.get("k")
    fig.suptitle(
        f"Fig. 9/10 in the paper's mode (bezier-paper-linear, n={n}, k={k}): P1,1 shifted in x "
        f"per attempt; obstacle radius {PAPER_OBSTACLE_RADIUS:g}, link radius "
        f"{PAPER_LINK_RADIUS:g} [link units]",
        fontsize=10,
    )
    return fig


def figure_radius(study: ObstacleStudy) -> Any:
    """Attempts rejected before the first success, per scene, as the radius sum grows.

    Only the sum of disc and link radius decides whether a link touches a disc.
    """
    scenes = [run.scene for run in study.reading_runs(study.runs[0].reading.key)]
    fig = figure(figsize=(5.2 * len(scenes) + 1.6, 3.6), layout="constrained")
    none = 3.0  # where "no attempt succeeds" is drawn
    axes = []
    for s, scene in enumerate(scenes):
        ax = fig.add_subplot(1, len(scenes), s + 1)
        for r, (key, bands) in enumerate(study.bands.items()):
            offset = 0.06 * (r - 1.5)  # readings that agree would hide each other
            xs = [b.low for b in bands] + [bands[-1].high]
            ys = [none if b.rejected[s] is None else b.rejected[s] for b in bands]
            ax.step(xs, [y + offset for y in [*ys, ys[-1]]], where="post", lw=1.6, label=key)
        paper = PAPER_REJECTED.get(scene.name)
        if paper is not None:
            ax.axhline(paper, color="black", ls="--", lw=0.8, label="paper's outcome")
        ours = PAPER_OBSTACLE_RADIUS + PAPER_LINK_RADIUS
        ax.axvline(ours, color="tab:red", ls=":", lw=1, label=f"ours ({ours:g})")
        ax.set_yticks([0, 1, 2, none], ["0", "1", "2", "none\nreaches"])
        ax.set_xlabel("disc radius + link radius [link units]", fontsize=8)
        ax.set_ylabel("attempts rejected before success", fontsize=8)
        ax.set_title(f"({chr(97 + s)}) {scene.name}: {len(scene.obstacles)} disc(s)", fontsize=9)
        ax.grid(True, lw=0.3)
        axes.append(ax)
    legend(fig, *axes, title="reading", loc="outside right")
    fig.suptitle(
        "The paper's attempt sequence over the radii it does not give (equal discs)", fontsize=10
    )
    return fig


def _reflection_paper(ax: Any, reflection: Reflection) -> None:
    scene = reflection.scene
    radii = [o.radius for o in scene.obstacles]
    draw_obstacles(ax, scene.obstacles)
    draw_start(ax, scene.joints)
    for j, attempt in enumerate(reflection.attempts):
        if j == reflection.winner:
            continue
        kind = "reflected and shifted" if attempt.reflected else "shifted, not reflected"
        colour = "tab:blue" if attempt.reflected else "tab:purple"
        draw_pose(
            ax, attempt.result.joints, color=colour, lw=1.0, alpha=0.5, label=f"{kind}: collides"
        )
    if reflection.winner is not None:
        win = reflection.attempts[reflection.winner]
        status = win.status(radii, scene.link_radius)
        draw_curve(ax, win.result, color="black")
        draw_pose(
            ax, win.result.joints, color="black", lw=2.4,
            label=attempt_label(reflection.winner, win.shift, status, win.reflected),
        )  # fmt: skip
    draw_target(ax, scene.target)
    tried = sum(not a.reflected for a in reflection.attempts)
    frame(
        ax,
        scene.joints,
        below=0.85,
        title=f"(a) paper's mode: {tried} shifts without reflection, then reflected shifts",
    )
    legend(ax, loc="upper right")


def _reflection_exact(ax: Any, reflection: Reflection) -> None:
    scene, result = reflection.scene, reflection.exact
    draw_obstacles(ax, scene.obstacles)
    draw_start(ax, scene.joints)
    for attempt in result.info.get("attempts", ()) or ():
        reflected = "side=-1" in attempt["label"] or "reflected" in attempt["label"]
        colour = "tab:blue" if reflected else "tab:purple"
        kind = "rejected, reflected side" if reflected else "rejected, first side"
        draw_pose(ax, attempt["joints"], color=colour, lw=1.0, alpha=0.5, label=kind)
    draw_curve(ax, result, color="black")
    draw_pose(ax, result.joints, color="black", lw=2.4, label=f"final: {result.status.value}")
    draw_target(ax, scene.target)
    chosen = result.info.get("chosen", "default")
    frame(ax, scene.joints, below=0.85, title=f"(b) exact mode's automatic search: {chosen}")
    legend(ax, loc="upper right")


def figure7(reflection: Reflection) -> Any:
    """Fig. 7: shifting fails, reflecting P1,1 and shifting succeeds; paper's mode and exact."""
    fig = figure(figsize=(10.4, 6.6), layout="constrained")
    _reflection_paper(fig.add_subplot(1, 2, 1), reflection)
    _reflection_exact(fig.add_subplot(1, 2, 2), reflection)
    fig.suptitle(
        f"Fig. 7 reproduced on our scene {reflection.scene.name!r}: target "
        f"{tuple(float(v) for v in reflection.scene.target)}",
        fontsize=10,
    )
    return fig


def _smooth_panel(ax: Any, study: SmoothingStudy, pose: SmoothPose, title: str) -> None:
    draw_start(ax, study.joints)
    draw_curve(ax, pose.result)
    draw_pose(ax, pose.result.joints, color="black", label="final pose")
    draw_target(ax, study.target)
    frame(
        ax,
        study.joints,
        title=f"{title}\nlargest bend {pose.max_bend:.1f} deg, spread {pose.spread:.1f} deg",
    )


def figure5(study: SmoothingStudy) -> Any:
    """Fig. 5: unshifted and shifted P1,1 in the paper's mode and exact, and the sweep."""
    fig = figure(figsize=(12.0, 7.2), layout="constrained")
    grid = fig.add_gridspec(2, 3)
    for row, (poses, mode) in enumerate(((study.paper, "paper's mode"), (study.exact, "exact"))):
        for col, pose in enumerate(poses):
            what = "P1,1 unshifted" if col == 0 else f"P1,1 shifted by {study.shift:+g} in x"
            where = f"along={pose.along:.3g}" if pose.mode == "bezier" else f"shift {pose.shift:+g}"
            ax = fig.add_subplot(grid[row, col])
            letter = chr(97 + 2 * row + col)
            _smooth_panel(ax, study, pose, f"({letter}) {mode}, {what} ({where})")
            legend(ax, loc="upper right")
    ax = fig.add_subplot(grid[:, 2])
    shifts = [p.shift for p in study.sweep]
    reached = [p.result.status is Status.REACHED for p in study.sweep]
    ax.plot(shifts, [p.max_bend for p in study.sweep], "-o", markersize=3, label="largest bend")
    ax.plot(shifts, [p.spread for p in study.sweep], "-o", markersize=3, label="spread")
    missed = [s for s, ok in zip(shifts, reached, strict=True) if not ok]
    if missed:
        ax.plot(missed, [0.0] * len(missed), "x", color="tab:red", label="not reached")
    ax.axvline(study.shift, color="black", ls=":", lw=1, label="drawn")
    ax.set_xlabel("shift of P1,1 in x [link units]", fontsize=8)
    ax.set_ylabel("bend of the interior joints [deg]", fontsize=8)
    ax.set_title("(e) paper's mode: smoothness over the shift", fontsize=8)
    ax.grid(True, lw=0.3)
    legend(ax)
    fig.suptitle(
        f"Fig. 5 reproduced: target {tuple(float(v) for v in study.target)}, smoothing by "
        "shifting P1,1 in +x",
        fontsize=10,
    )
    return fig
