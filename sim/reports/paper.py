"""The paper report: Figs. 5, 7, 8, 9/10, the random tests and Table 1 beside the paper's numbers.

The data is the :class:`sim.studies.paper.PaperStudy` that ``run_paper`` returns. Figures are
drawn with matplotlib in the paper's plane [link units] (:mod:`sim.reports.paper_draw`); the
method figures' sections are :mod:`sim.reports.paper_obstacles` (Fig. 9/10 in the paper's mode,
the radii) and :mod:`sim.reports.paper_method` (Figs. 5 and 7).
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from bezier_ik.chain import link_lengths
from bezier_ik.result import IKResult
from bezier_ik.scenes import PAPER_JOINTS, Scene

from ..studies.paper import PAPER_MEAN_ERROR, PAPER_MEAN_TIME, PaperStudy, formula_iterations
from .common import figure
from .paper_draw import (
    attempt_colour,
    draw_curve,
    draw_obstacles,
    draw_pose,
    draw_start,
    draw_target,
    frame,
    legend,
    save,
)
from .paper_method import reflection_section, smoothing_section
from .paper_obstacles import obstacle_sections

__all__ = ["figure8", "figure10", "write"]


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
    fig = figure(figsize=(3.4 * cols, 3.4 * rows + 0.6), layout="constrained")
    axes = []
    for i, (target, result) in enumerate(results):
        ax = fig.add_subplot(rows, cols, i + 1)
        draw_start(ax, chain)
        draw_curve(ax, result)
        draw_pose(ax, result.joints, color="black", label="final pose")
        draw_target(ax, target)
        frame(
            ax,
            chain,
            title=f"({chr(97 + i)}) T=({target[0]:g}, {target[1]:g}): {result.status.value}, "
            f"err {result.error:.1e}",
        )
        axes.append(ax)
    legend(fig, *axes, loc="outside lower center", ncols=6)
    fig.suptitle(f"Fig. 8 reproduced: solver {solver!r}", fontsize=10)
    return save(fig, path)


def figure10(
    path: str | os.PathLike[str], results: Sequence[tuple[Scene, IKResult]], solver: str
) -> Path:
    """Fig. 10: the obstacle scenes, the search's rejected attempts faint, the final pose bold.

    Returns:
        The PNG written.
    """
    fig = figure(figsize=(5.0 * len(results), 5.2), layout="constrained")
    for i, (scene, result) in enumerate(results):
        ax = fig.add_subplot(1, len(results), i + 1)
        draw_obstacles(ax, scene.obstacles)
        draw_start(ax, scene.joints)
        attempts = tuple(result.info.get("attempts", ()) or ())
        for j, attempt in enumerate(attempts):
            colour = attempt_colour(j)
            label = f"rejected {j + 1}: {attempt.get('label', '')}"
            draw_pose(ax, attempt["joints"], color=colour, lw=1.2, alpha=0.5, label=label)
        draw_curve(ax, result)
        draw_pose(ax, result.joints, color="black", lw=2.4, label="final pose")
        draw_target(ax, scene.target)
        frame(
            ax,
            scene.joints,
            title=f"({chr(97 + i)}) {scene.name}: {len(attempts)} rejected, "
            f"{result.status.value}, clearance {result.clearance:.3f}",
        )
        legend(ax, loc="lower right")
    fig.suptitle(f"Fig. 10 reproduced: solver {solver!r}, automatic search", fontsize=10)
    return save(fig, path)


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


def _fig8_sentence(solver: str, results: Any) -> str:
    reached = [(t, r) for t, r in results if r.status.value == "reached"]
    missed = [
        f"({t[0]:g}, {t[1]:g}): {r.status.value}, error {_fmt(r.error)}"
        for t, r in results
        if r.status.value != "reached"
    ]
    worst = max((r.error for _, r in reached), default=math.nan)
    return (
        f"`{solver}` reaches {len(reached)} of {len(results)} targets (largest error there "
        f"{_fmt(worst)})" + (f"; not reached: {'; '.join(missed)}" if missed else "") + "."
    )


def _figures_section(study: PaperStudy, folder: Path) -> list[str]:
    """Fig. 8 (both modes) and Fig. 10 (the figure solver's search), beside the report."""
    solver = study.settings.figure_solver
    fig8 = figure8(folder / "fig8.png", study.fig8, solver)
    lines = [f"## Fig. 8 - the nine targets (`{solver}`)", "", f"![Fig. 8]({fig8.name})", ""]
    sentences = [_fig8_sentence(solver, study.fig8)]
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
        sentences.append(_fig8_sentence("bezier-paper-binary", study.fig8_paper))
    lines += [
        "The paper draws all nine poses reached and calls (2, 2), in its critical zone, 'not as "
        "satisfactory' (see the remedy at the end). " + " ".join(sentences),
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
    lines += [
        "",
        "The paper rejects one attempt in scene (a) and two in scene (b), with shifts chosen by "
        "hand. This search is automatic, with its own order (shifts along the base-target "
        "line, both ways, growing), so its rejected attempts are its own, not the paper's; the "
        "paper's attempt sequence in its own mode follows below.",
        "",
    ]
    return lines


def _method_sections(study: PaperStudy, folder: Path) -> list[str]:
    """Figs. 5, 7 and 9/10 in the paper's mode, when they were measured."""
    lines: list[str] = []
    if study.smoothing is not None:
        lines += smoothing_section(study.smoothing, folder)
    if study.reflection is not None:
        lines += reflection_section(study.reflection, folder)
    if study.obstacles is not None:
        lines += obstacle_sections(study.obstacles, study.remedy, folder)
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
    """Write the figures and ``report.md``, which embeds them all; files are replaced atomically.

    Figures, each when measured: ``fig5.png``, ``fig7.png``, ``fig8.png``,
    ``fig8-paper-binary.png``, ``fig10.png``, ``fig10-paper-linear.png``, ``fig10-radius.png``.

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
    lines += _figures_section(study, folder) + _method_sections(study, folder)
    lines += _random_section(study) + _table_section(study) + _remedy_section(study)
    report = folder / "report.md"
    partial = folder / ".report.md.partial"
    partial.write_text("\n".join(lines) + "\n", encoding="utf-8")
    os.replace(partial, report)
    return report
