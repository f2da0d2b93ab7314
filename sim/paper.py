"""The paper's figures and tables, reproduced beside ours: Fig. 8, Fig. 10, 100 tests, Table 1.

Everything here is kinematic (no physics, no OpenGL): figures are drawn with matplotlib and
timings are wall-clock seconds of the solver call on this machine. The paper's own numbers
(Matlab, machine not stated) are quoted as constants with their source in the text.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon

from bezier_ik.chain import link_lengths
from bezier_ik.paper import PAPER_BINARY, PAPER_LINEAR
from bezier_ik.scenes import PAPER_JOINTS, PAPER_OBSTACLE_SCENES, PAPER_TARGETS, Scene
from bezier_ik.solvers import SOLVERS

from .overlay import ik_curve
from .reporting import PAPER_MEAN_ERROR, PAPER_MEAN_TIME

__all__ = [
    "MODES",
    "PAPER_MEAN_ERROR",
    "PAPER_MEAN_TIME",
    "PAPER_SETTINGS",
    "Settings",
    "Solve",
    "figure8",
    "figure10",
    "formula_iterations",
    "random_targets",
    "solve_timed",
    "summarize",
    "write_report",
]


MODES = ("bezier", "bezier-paper-binary", "bezier-paper-linear")
"""The Bezier solver's modes compared here: exact, and the paper's two searches."""

PAPER_SETTINGS: Mapping[str, Mapping[str, int]] = {
    "bezier-paper-linear": PAPER_LINEAR,
    "bezier-paper-binary": PAPER_BINARY,
}
"""The paper's n (points on the curve) and k (positions of P1) per search (section IV)."""

RANDOM_SEED = 20240601
"""Seed of the 100 random targets."""


@dataclass(frozen=True)
class Settings:
    """How much work the report does.

    Attributes:
        tests: Number of random targets for the statistics (the paper used 100).
        repeats: Timed calls per solve, per mode; the fastest is kept [count].
        options: Solver options per mode (the paper's n and k for its searches).
        seed: Seed of the random targets.
        table_targets: How many of the paper's nine targets Table 1 uses.
        modes: Solvers measured (those missing from ``SOLVERS`` are reported as missing).
        figure_solver: Solver drawn in Fig. 8 and Fig. 10.
    """

    tests: int = 100
    repeats: Mapping[str, int] = field(
        default_factory=lambda: {"bezier": 5, "bezier-paper-binary": 3, "bezier-paper-linear": 1}
    )
    options: Mapping[str, Mapping[str, Any]] = field(default_factory=lambda: dict(PAPER_SETTINGS))
    seed: int = RANDOM_SEED
    table_targets: int = 9
    modes: Sequence[str] = MODES
    figure_solver: str = "bezier"

    @classmethod
    def quick(cls, **changes: Any) -> Settings:
        """A reduced setting for smoke tests: 8 targets, one repeat, coarse paper searches."""
        settings = dict(
            tests=8,
            repeats=dict.fromkeys(MODES, 1),
            options={
                "bezier-paper-linear": {"n": 401, "k": 80},
                "bezier-paper-binary": {"n": 501, "k": 90},
            },
            table_targets=3,
        )
        settings.update(changes)
        return cls(**settings)


@dataclass(frozen=True)
class Solve:
    """One timed solve.

    Attributes:
        solver: Solver name.
        target: Target (2,) [link units].
        status: Status value of the result.
        error: |tip - target| [link units].
        iterations: Iterations the solver reported.
        seconds: Fastest wall-clock time of the repeats [s].
        result: The IKResult.
    """

    solver: str
    target: np.ndarray
    status: str
    error: float
    iterations: int
    seconds: float
    result: Any


def formula_iterations(mode: str, m: int, n: int, k: int) -> float:
    """The paper's iteration count: log2(k)*((m-2)*log2(n)) binary, k*(m-2)*n linear.

    Raises:
        ValueError: ``mode`` is not one of the paper's searches.
    """
    if mode == "bezier-paper-binary":
        return math.log2(k) * ((m - 2) * math.log2(n))
    if mode == "bezier-paper-linear":
        return float(k * (m - 2) * n)
    raise ValueError(f"mode: expected one of {tuple(PAPER_SETTINGS)}, got {mode!r}")


def random_targets(
    count: int, seed: int = RANDOM_SEED, joints: npt.ArrayLike = PAPER_JOINTS
) -> np.ndarray:
    """Seeded random reachable targets (count, 2), uniform by area over the paper's test region.

    The region is the quarter annulus right of and above the base, between 0.4 and 1 times the
    chain's length: the span of the paper's nine targets, from (2, 0) to (4, 3).
    """
    chain = np.asarray(joints, dtype=float)
    total = float(link_lengths(chain).sum())
    rng = np.random.default_rng(seed)
    inner, outer = 0.4 * total, (1.0 - 1e-6) * total
    radius = np.sqrt(rng.uniform(inner**2, outer**2, count))
    angle = rng.uniform(0.0, 0.5 * math.pi, count)
    return chain[0] + np.column_stack([radius * np.cos(angle), radius * np.sin(angle)])


def solve_timed(
    solver: str,
    joints: npt.ArrayLike,
    target: npt.ArrayLike,
    *,
    repeats: int = 1,
    obstacles: Sequence[Any] = (),
    link_radius: float = 0.0,
    **options: Any,
) -> Solve:
    """Solve ``repeats`` times and keep the fastest wall-clock time [s].

    Raises:
        ValueError: ``repeats`` < 1.
    """
    if repeats < 1:
        raise ValueError(f"repeats: expected an integer >= 1, got {repeats!r}")
    fn = SOLVERS[solver]
    best = math.inf
    result = None
    for _ in range(repeats):
        start = time.perf_counter()
        result = fn(joints, target, obstacles=obstacles, link_radius=link_radius, **options)
        best = min(best, time.perf_counter() - start)
    assert result is not None
    return Solve(
        solver,
        np.asarray(target, dtype=float),
        result.status.value,
        result.error,
        result.iterations,
        best,
        result,
    )


def summarize(solves: Sequence[Solve]) -> dict[str, float]:
    """Mean and median time [s], error (all, and over reached targets), iterations, reached."""
    seconds = [s.seconds for s in solves]
    errors = [s.error for s in solves]
    reached = [s.error for s in solves if s.status == "reached"]
    missed = np.array([s.target for s in solves if s.status != "reached"]).reshape(-1, 2)
    extent = {}
    if len(missed):
        extent = {
            "missed_x_min": float(missed[:, 0].min()),
            "missed_x_max": float(missed[:, 0].max()),
            "missed_y_min": float(missed[:, 1].min()),
            "missed_y_max": float(missed[:, 1].max()),
        }
    return {
        **extent,
        "count": len(solves),
        "mean_time": statistics.fmean(seconds),
        "median_time": statistics.median(seconds),
        "mean_error": statistics.fmean(errors),
        "median_error": statistics.median(errors),
        "max_error": max(errors),
        "mean_error_reached": statistics.fmean(reached) if reached else math.nan,
        "mean_iterations": statistics.fmean(s.iterations for s in solves),
        "reached": sum(s.status == "reached" for s in solves) / len(solves),
    }


# --------------------------------------------------------------------------- figures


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
    path: str | Path,
    solver: str = "bezier",
    *,
    joints: npt.ArrayLike = PAPER_JOINTS,
    targets: npt.ArrayLike = PAPER_TARGETS,
    options: Mapping[str, Any] | None = None,
) -> Path:
    """Fig. 8: one panel per target (3x3 for the paper's nine): start, final pose, curve.

    Returns:
        The PNG written.
    """
    chain = np.asarray(joints, dtype=float)
    points = np.asarray(targets, dtype=float).reshape(-1, 2)
    cols = 3
    rows = math.ceil(len(points) / cols)
    fig = Figure(figsize=(3.2 * cols, 3.2 * rows), layout="constrained")
    for i, target in enumerate(points):
        ax = fig.add_subplot(rows, cols, i + 1)
        result = SOLVERS[solver](chain, target, **dict(options or {}))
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
    path: str | Path,
    solver: str = "bezier",
    *,
    scenes: Sequence[Scene] = PAPER_OBSTACLE_SCENES,
    options: Mapping[str, Any] | None = None,
) -> tuple[Path, list[Any]]:
    """Fig. 10: the obstacle scenes, rejected attempts faint, the final pose bold.

    Returns:
        The PNG written and the results, one per scene.
    """
    fig = Figure(figsize=(4.2 * len(scenes), 4.4), layout="constrained")
    results = []
    for i, scene in enumerate(scenes):
        ax = fig.add_subplot(1, len(scenes), i + 1)
        result = SOLVERS[solver](
            scene.joints,
            scene.target,
            obstacles=scene.obstacles,
            link_radius=scene.link_radius,
            **dict(options or {}),
        )
        results.append(result)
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
    return out, results


# --------------------------------------------------------------------------- report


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


def write_report(out: str | Path, settings: Settings | None = None) -> Path:
    """Write Fig. 8, Fig. 10, the random-target statistics and Table 1 to ``out``.

    Files: ``fig8.png`` (and ``fig8-paper-binary.png``), ``fig10.png``, ``report.md``. Modes
    missing from ``SOLVERS`` are listed as missing rather than measured.

    Returns:
        The path of ``report.md``.
    """
    settings = settings or Settings()
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()
    chain = np.asarray(PAPER_JOINTS, dtype=float)
    m = len(chain)
    total = float(link_lengths(chain).sum())
    modes = [mode for mode in settings.modes if mode in SOLVERS]
    missing = [mode for mode in settings.modes if mode not in SOLVERS]
    figure_solver = settings.figure_solver
    if figure_solver not in SOLVERS:
        raise ValueError(
            f"figure_solver: expected one of {', '.join(SOLVERS)}, got {figure_solver!r}"
        )
    fig8 = figure8(folder / "fig8.png", figure_solver)
    fig8_paper = None
    if "bezier-paper-binary" in modes:
        fig8_paper = figure8(
            folder / "fig8-paper-binary.png",
            "bezier-paper-binary",
            options=settings.options.get("bezier-paper-binary", {}),
        )
    fig10, obstacle_results = figure10(folder / "fig10.png", figure_solver)

    targets = random_targets(settings.tests, settings.seed, chain)
    stats: dict[str, dict[str, float]] = {}
    for mode in modes:
        options = dict(settings.options.get(mode, {}))
        repeats = int(settings.repeats.get(mode, 1))
        solves = [solve_timed(mode, chain, t, repeats=repeats, **options) for t in targets]
        stats[mode] = summarize(solves)

    table: list[tuple[np.ndarray, str, Solve]] = []
    for target in PAPER_TARGETS[: settings.table_targets]:
        for mode in modes:
            options = dict(settings.options.get(mode, {}))
            repeats = int(settings.repeats.get(mode, 1))
            table.append(
                (target, mode, solve_timed(mode, chain, target, repeats=repeats, **options))
            )
    # The paper's remedy in its critical zone: "By shifting the point P1 by 0.2 to the left, a
    # much more precise distance can be obtained" (target (2, 2), Fig. 8h).
    critical = np.array([2.0, 2.0])
    remedy = [
        (
            mode,
            shift,
            solve_timed(mode, chain, critical, **settings.options.get(mode, {}), p1_shift=shift),
        )
        for mode in modes
        if mode.startswith("bezier-paper")
        for shift in (0.0, -0.2)
    ]
    elapsed = time.perf_counter() - started

    lines = [
        "# The paper's results beside ours",
        "",
        f"Arm: the paper's six joints, five unit links (m = {m}). Timings: fastest of the stated "
        "repeats of one solver call, wall clock on this machine; the paper used Matlab on an "
        f"unstated machine. Generated in {elapsed:.1f} s.",
        "",
    ]
    if missing:
        lines += [f"Not measured (solver not registered): {', '.join(missing)}.", ""]
    lines += [
        f"## Fig. 8 - the nine targets (`{figure_solver}`)",
        "",
        f"![Fig. 8]({fig8.name})",
        "",
    ]
    if fig8_paper is not None:
        opts = settings.options.get("bezier-paper-binary", {})
        lines += [
            f"The paper's own binary search (n={opts.get('n')}, k={opts.get('k')}) on the same "
            "targets:",
            "",
            f"![Fig. 8, paper binary search]({fig8_paper.name})",
            "",
        ]
    lines += [
        f"## Fig. 10 - the obstacle scenes (`{figure_solver}`)",
        "",
        f"![Fig. 10]({fig10.name})",
        "",
    ]
    for scene, result in zip(PAPER_OBSTACLE_SCENES, obstacle_results, strict=True):
        attempts = len(result.info.get("attempts", ()) or ())
        lines.append(
            f"- {scene.name}: status {result.status.value}, {attempts} rejected attempt(s), "
            f"clearance {result.clearance:.4f}, error {_fmt(result.error)}."
        )
    lines += [
        "",
        f"## {settings.tests} random reachable targets",
        "",
        f"Targets: seed {settings.seed}, uniform by area over the quarter annulus right of and "
        f"above the base, radius {0.4 * total:g} to {total:g} (the span of the paper's targets).",
        "",
        "| mode | n, k | repeats | mean time [s] | median time [s] | mean error (reached) | "
        "mean error (all) | max error | mean iterations | reached |",
        "|---|---|---|---|---|---|---|---|---|---|",
        f"| paper (abstract) | ? | ? | {PAPER_MEAN_TIME} | - | {PAPER_MEAN_ERROR:.4e} | - "
        "| - | - | - |",
    ]
    for mode, s in stats.items():
        opts = settings.options.get(mode, {})
        nk = f"{opts['n']}, {opts['k']}" if "n" in opts else _mode_kind(mode)
        lines.append(
            f"| {mode} | {nk} | {settings.repeats.get(mode, 1)} | {_fmt(s['mean_time'])} | "
            f"{_fmt(s['median_time'])} | {_fmt(s['mean_error_reached'])} | "
            f"{_fmt(s['mean_error'])} | {_fmt(s['max_error'])} | "
            f"{s['mean_iterations']:.4g} | {s['reached']:.0%} |"
        )
    lines += ["", "Differences:", ""]
    for mode, s in stats.items():
        opts = settings.options.get(mode, {})
        lines.append(f"- {_time_sentence(mode, s['mean_time'])}")
        lines.append(f"- {_error_sentence(mode, s, opts, total)}")
        lines.append(f"- {_iteration_sentence(mode, s['mean_iterations'], m, opts)}")
    lines += [
        "",
        "## Table 1 - per target",
        "",
        "The paper's per-target values of Table 1 did not survive in our copy of its text; the "
        "paper column gives its iteration formula at the same n, k.",
        "",
        "| target | mode | n, k | iterations | paper formula | error | time [s] | status |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for target, mode, solve in table:
        opts = settings.options.get(mode, {})
        if "n" in opts:
            nk = f"{opts['n']}, {opts['k']}"
            formula = f"{formula_iterations(mode, m, opts['n'], opts['k']):.4g}"
        else:
            nk, formula = _mode_kind(mode), "-"
        lines.append(
            f"| ({target[0]:g}, {target[1]:g}) | {mode} | {nk} | {solve.iterations} | {formula} "
            f"| {_fmt(solve.error)} | {_fmt(solve.seconds)} | {solve.status} |"
        )
    if remedy:
        lines += [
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
        for mode, shift, solve in remedy:
            lines.append(
                f"| {mode} | {shift:+g} | {_fmt(solve.error)} | {solve.iterations} | "
                f"{solve.status} |"
            )
    report = folder / "report.md"
    report.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return report
