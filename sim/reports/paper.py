"""The paper report: Fig. 8, Fig. 10, the random tests and Table 1 beside the paper's numbers.

The data is the :class:`sim.studies.paper.PaperStudy` that ``run_paper`` returns. Figures are
drawn with matplotlib in the paper's plane [link units].
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.patches import Circle, Polygon

from bezier_ik.chain import link_lengths
from bezier_ik.result import IKResult
from bezier_ik.scenes import PAPER_JOINTS, Scene

from ..render.overlay import ik_curve
from ..studies.paper import PAPER_MEAN_ERROR, PAPER_MEAN_TIME, PaperStudy, formula_iterations
from .common import figure

__all__ = ["figure8", "figure10", "write"]


def _draw_pose(ax: Any, joints: np.ndarray, **style: Any) -> None:
    ax.plot(joints[:, 0], joints[:, 1], "-o", markersize=3, **style)


def _draw_result(ax: Any, result: Any, *, color: str = "black", alpha: float = 1.0) -> None:
    curve = ik_curve(result, 100)
    if curve is not None:
        ax.plot(curve[:, 0], curve[:, 1], "--", color="tab:blue", lw=1, alpha=alpha)
    if getattr(result, "control_points", None) is not None:
        cp = np.asarray(result.control_points)
        ax.plot(cp[:, 0], cp[:, 1], ":", color="tab:gray", lw=1, alpha=alpha)
        ax.plot(cp[1, 0], cp[1, 1], "s", color="tab:gray", markersize=4, alpha=alpha)
    _draw_pose(ax, np.asarray(result.joints), color=color, lw=2.2, alpha=alpha)


def _frame(ax: Any, joints: np.ndarray) -> None:
    total = float(link_lengths(joints).sum())
    ax.set_xlim(joints[0, 0] - 0.5 * total, joints[0, 0] + 1.05 * total)
    ax.set_ylim(joints[0, 1] - 0.1 * total, joints[0, 1] + 1.15 * total)
    ax.set_aspect("equal")
    ax.grid(True, lw=0.3)


def figure8(
    path: str | os.PathLike[str],
    results: Sequence[tuple[np.ndarray, IKResult]],
    solver: str,
    *,
    joints: np.ndarray = PAPER_JOINTS,
) -> Path:
    """Fig. 8: one panel per target (3x3 for the paper's nine): start, final pose, curve.

    Returns:
        The PNG written.
    """
    chain = np.asarray(joints, dtype=float)
    cols = 3
    rows = math.ceil(len(results) / cols)
    fig = figure(figsize=(3.2 * cols, 3.2 * rows), layout="constrained")
    for i, (target, result) in enumerate(results):
        ax = fig.add_subplot(rows, cols, i + 1)
        _draw_pose(ax, chain, color="0.6", lw=1.2)
        _draw_result(ax, result)
        ax.plot(*target, "o", color="tab:orange", markersize=8, mfc="none", mew=2)
        ax.set_title(
            f"({chr(97 + i)}) T=({target[0]:g}, {target[1]:g})  err {result.error:.1e}", fontsize=8
        )
        _frame(ax, chain)
    fig.suptitle(f"Fig. 8 reproduced: solver {solver!r}", fontsize=10)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    return out


_ATTEMPT_COLOURS = ("tab:purple", "tab:blue", "tab:cyan", "tab:green", "tab:olive")


def figure10(
    path: str | os.PathLike[str], results: Sequence[tuple[Scene, IKResult]], solver: str
) -> Path:
    """Fig. 10: the obstacle scenes, rejected attempts faint, the final pose bold.

    Returns:
        The PNG written.
    """
    fig = figure(figsize=(4.2 * len(results), 4.4), layout="constrained")
    for i, (scene, result) in enumerate(results):
        ax = fig.add_subplot(1, len(results), i + 1)
        for obstacle in scene.obstacles:
            if obstacle.is_disc:
                ax.add_patch(Circle(tuple(obstacle.a), obstacle.radius, color="tab:red"))
            else:
                ax.plot(
                    *np.column_stack([obstacle.a, obstacle.b]),
                    color="tab:red",
                    lw=2 * obstacle.radius * 72,
                )
        _draw_pose(ax, np.asarray(scene.joints), color="0.6", lw=1.2)
        attempts = tuple(result.info.get("attempts", ()) or ())
        for j, attempt in enumerate(attempts):
            colour = _ATTEMPT_COLOURS[j % len(_ATTEMPT_COLOURS)]
            _draw_pose(ax, np.asarray(attempt["joints"]), color=colour, lw=1.5, alpha=0.45)
            if attempt.get("control_points") is not None:
                cp = np.asarray(attempt["control_points"])
                ax.add_patch(Polygon(cp, closed=False, fill=False, ls=":", ec=colour, alpha=0.45))
        _draw_result(ax, result)
        ax.plot(*scene.target, "o", color="tab:orange", markersize=8, mfc="none", mew=2)
        ax.set_title(
            f"({chr(97 + i)}) {scene.name}: {len(attempts)} rejected, {result.status.value}, "
            f"clearance {result.clearance:.3f}",
            fontsize=8,
        )
        _frame(ax, np.asarray(scene.joints))
    fig.suptitle(f"Fig. 10 reproduced: solver {solver!r}", fontsize=10)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    return out


def _fmt(value: float) -> str:
    return f"{value:.4g}" if abs(value) >= 1e-3 or value == 0 else f"{value:.3e}"


def _mode_kind(mode: str) -> str:
    return "exact" if mode == "bezier" else "baseline"


def _time_sentence(mode: str, mean_time: float) -> str:
    ratio = mean_time / PAPER_MEAN_TIME
    side = "faster" if ratio < 1 else "slower"
    factor = 1 / ratio if ratio < 1 else ratio
    return (
        f"`{mode}` averages {_fmt(mean_time)} s, {factor:.3g}x {side} than the paper's "
        f"{PAPER_MEAN_TIME} s; the paper timed Matlab on an unstated machine and did not say which "
        "search or targets its 100 tests used, so only the order of magnitude compares."
    )


def _error_sentence(
    mode: str, stats: Mapping[str, float], options: Mapping[str, Any], total: float
) -> str:
    mean_error = stats["mean_error_reached"]
    if math.isnan(mean_error):
        return f"`{mode}` reached none of the targets, so its error does not compare."
    relation = "below" if mean_error < PAPER_MEAN_ERROR else "above"
    if mode != "bezier" and "n" not in options:
        why = "a baseline, it stops at its own tolerance, not on a curve"
    elif "n" in options:
        why = (
            f"in the paper's search the joints sit on {options['n']} discrete curve points "
            f"(spacing about {total / options['n']:.1e}) and P1 on {options['k']} heights, which "
            "bounds how close the last link can fit"
        )
    else:
        why = (
            "exact mode solves each joint and P1 by root finding on the continuous curve, so "
            "only floating-point rounding remains"
        )
    missed = 1.0 - stats["reached"]
    tail = (
        f"; it missed {missed:.0%} of the targets (mean error over all "
        f"{_fmt(stats['mean_error'])}), all with x in [{stats['missed_x_min']:.2f}, "
        f"{stats['missed_x_max']:.2f}] and y in [{stats['missed_y_min']:.2f}, "
        f"{stats['missed_y_max']:.2f}], while the paper reports no failure"
        if missed > 0
        else ""
    )
    return (
        f"`{mode}` has mean error {_fmt(mean_error)} on the targets it reached, {relation} the "
        f"paper's {PAPER_MEAN_ERROR:.4e} (which the paper states in mm for unit links): {why}"
        f"{tail}."
    )


def _iteration_sentence(mode: str, mean_iter: float, m: int, options: Mapping[str, Any]) -> str:
    if mode != "bezier" and "n" not in options:
        return (
            f"`{mode}` takes {mean_iter:.3g} iterations on average, counted its own way; the "
            "paper's formulas cover only its two searches."
        )
    if "n" not in options:
        return (
            f"`{mode}` uses {mean_iter:.3g} residual evaluations on average (each a full joint "
            "placement); the paper gives no formula for an exact mode."
        )
    formula = formula_iterations(mode, m, options["n"], options["k"])
    relation = "fewer" if mean_iter < formula else "more"
    return (
        f"`{mode}` counts {mean_iter:.4g} iterations on average against the paper's formula "
        f"{formula:.4g} at n={options['n']}, k={options['k']}, m={m} ({relation}); the formula "
        "is a bound for a full search, while the solver counts the steps it actually took."
    )


_M = len(PAPER_JOINTS)
_TOTAL = float(link_lengths(PAPER_JOINTS).sum())


def _figures_section(study: PaperStudy, folder: Path) -> list[str]:
    """Fig. 8 (both modes) and Fig. 10, drawn to PNG files beside the report."""
    solver = study.settings.figure_solver
    fig8 = figure8(folder / "fig8.png", study.fig8, solver)
    lines = [f"## Fig. 8 - the nine targets (`{solver}`)", "", f"![Fig. 8]({fig8.name})", ""]
    if study.fig8_paper:
        path = figure8(folder / "fig8-paper-binary.png", study.fig8_paper, "bezier-paper-binary")
        opts = study.settings.options.get("bezier-paper-binary", {})
        lines += [
            f"The paper's own binary search (n={opts.get('n')}, k={opts.get('k')}) on the same "
            "targets:",
            "",
            f"![Fig. 8, paper binary search]({path.name})",
            "",
        ]
    fig10 = figure10(folder / "fig10.png", study.fig10, solver)
    lines += [f"## Fig. 10 - the obstacle scenes (`{solver}`)", "", f"![Fig. 10]({fig10.name})", ""]
    for scene, result in study.fig10:
        attempts = len(result.info.get("attempts", ()) or ())
        lines.append(
            f"- {scene.name}: status {result.status.value}, {attempts} rejected attempt(s), "
            f"clearance {result.clearance:.4f}, error {_fmt(result.error)}."
        )
    return lines


def _random_section(study: PaperStudy) -> list[str]:
    """The random-target statistics beside the paper's abstract, and what differs."""
    settings = study.settings
    lines = [
        "",
        f"## {settings.tests} random reachable targets",
        "",
        f"Targets: seed {settings.seed}, uniform by area over the quarter annulus right of and "
        f"above the base, radius {0.4 * _TOTAL:g} to {_TOTAL:g} (the span of the paper's "
        "targets).",
        "",
        "| mode | n, k | repeats | mean time [s] | median time [s] | mean error (reached) | "
        "mean error (all) | max error | mean iterations | reached |",
        "|---|---|---|---|---|---|---|---|---|---|",
        f"| paper (abstract) | ? | ? | {PAPER_MEAN_TIME} | - | {PAPER_MEAN_ERROR:.4e} | - "
        "| - | - | - |",
    ]
    for mode, s in study.stats.items():
        opts = settings.options.get(mode, {})
        nk = f"{opts['n']}, {opts['k']}" if "n" in opts else _mode_kind(mode)
        lines.append(
            f"| {mode} | {nk} | {settings.repeats.get(mode, 1)} | {_fmt(s['mean_time'])} | "
            f"{_fmt(s['median_time'])} | {_fmt(s['mean_error_reached'])} | "
            f"{_fmt(s['mean_error'])} | {_fmt(s['max_error'])} | "
            f"{s['mean_iterations']:.4g} | {s['reached']:.0%} |"
        )
    lines += ["", "Differences:", ""]
    for mode, s in study.stats.items():
        opts = settings.options.get(mode, {})
        lines.append(f"- {_time_sentence(mode, s['mean_time'])}")
        lines.append(f"- {_error_sentence(mode, s, opts, _TOTAL)}")
        lines.append(f"- {_iteration_sentence(mode, s['mean_iterations'], _M, opts)}")
    return lines


def _table_section(study: PaperStudy) -> list[str]:
    """Table 1: per target and mode, iterations beside the paper's formula."""
    lines = [
        "",
        "## Table 1 - per target",
        "",
        "The paper's per-target values of Table 1 did not survive in our copy of its text; the "
        "paper column gives its iteration formula at the same n, k.",
        "",
        "| target | mode | n, k | iterations | paper formula | error | time [s] | status |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for target, mode, solve in study.table:
        opts = study.settings.options.get(mode, {})
        if "n" in opts:
            nk = f"{opts['n']}, {opts['k']}"
            formula = f"{formula_iterations(mode, _M, opts['n'], opts['k']):.4g}"
        else:
            nk, formula = _mode_kind(mode), "-"
        lines.append(
            f"| ({target[0]:g}, {target[1]:g}) | {mode} | {nk} | {solve.iterations} | {formula} "
            f"| {_fmt(solve.error)} | {_fmt(solve.seconds)} | {solve.status} |"
        )
    return lines


def _remedy_section(study: PaperStudy) -> list[str]:
    """The critical-zone target (2, 2) with and without the paper's P1 shift."""
    if not study.remedy:
        return []
    lines = [
        "",
        "## The critical zone: target (2, 2) with P1 shifted",
        "",
        "The paper: its lowest distance at (2, 2) 'is clearly not as satisfactory as the other "
        "results. By shifting the point P1 by 0.2 to the left, a much more precise distance "
        "can be obtained.' The paper's modes, with P1 at the end effector's x and shifted:",
        "",
        "| mode | P1 shift | error | iterations | status |",
        "|---|---|---|---|---|",
    ]
    for mode, shift, solve in study.remedy:
        lines.append(
            f"| {mode} | {shift:+g} | {_fmt(solve.error)} | {solve.iterations} | {solve.status} |"
        )
    return lines


def write(study: PaperStudy, out_dir: str | os.PathLike[str]) -> Path:
    """Write ``fig8.png`` (and ``fig8-paper-binary.png``), ``fig10.png`` and ``report.md``.

    Args:
        study: What :func:`sim.studies.paper.run_paper` measured.
        out_dir: Output folder, created if missing.

    Returns:
        The path of ``report.md``.
    """
    folder = Path(out_dir)
    folder.mkdir(parents=True, exist_ok=True)
    lines = [
        "# The paper's results beside ours",
        "",
        f"Arm: the paper's six joints, five unit links (m = {_M}). Timings: fastest of the stated "
        "repeats of one solver call, wall clock on this machine; the paper used Matlab on an "
        f"unstated machine. Generated in {study.elapsed:.1f} s.",
        "",
    ]
    if study.missing:
        lines += [f"Not measured (solver not registered): {', '.join(study.missing)}.", ""]
    lines += _figures_section(study, folder)
    lines += _random_section(study) + _table_section(study) + _remedy_section(study)
    report = folder / "report.md"
    report.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return report
