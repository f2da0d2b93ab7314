"""The paper's experiments, measured: Figs. 5, 7, 8, 9/10, the 100 random tests, Table 1.

Everything here is kinematic (no physics, no OpenGL): :func:`run_paper` solves what the paper
solved and returns the results (Fig. 9/10 in the paper's own mode and its radii:
:mod:`sim.studies.paper_obstacles`; Fig. 7: :mod:`sim.studies.paper_reflection`; Fig. 5:
:mod:`sim.studies.paper_smoothing`); :mod:`sim.reports.paper` draws the figures and writes the
report beside the paper's numbers. Timings are wall-clock seconds of the solver call on this
machine; the paper's own numbers (Matlab, machine not stated) are quoted as constants in
:mod:`sim.reports.common` with their source.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from bezier_ik.paper import PAPER_BINARY, PAPER_LINEAR
from bezier_ik.result import IKResult
from bezier_ik.scenes import PAPER_JOINTS, PAPER_OBSTACLE_SCENES, PAPER_TARGETS, Scene
from bezier_ik.solvers import SOLVERS

from ..problems import paper_targets
from .paper_obstacles import ObstacleStudy, run_obstacles
from .paper_reflection import Reflection, run_reflection
from .paper_smoothing import SmoothingStudy, run_smoothing

__all__ = [
    "MODES",
    "PAPER_MEAN_ERROR",
    "PAPER_MEAN_TIME",
    "PAPER_SETTINGS",
    "PaperStudy",
    "Settings",
    "Solve",
    "formula_iterations",
    "run_paper",
    "solve_timed",
    "summarize",
]


MODES = ("bezier", "bezier-paper-binary", "bezier-paper-linear")
"""The Bezier solver's modes compared here: exact, and the paper's two searches."""

PAPER_SETTINGS: Mapping[str, Mapping[str, int]] = {
    "bezier-paper-linear": PAPER_LINEAR,
    "bezier-paper-binary": PAPER_BINARY,
}
"""The paper's n (points on the curve) and k (positions of P1) per search (section IV)."""

PAPER_MEAN_TIME = 0.0019
"""The paper's average convergence time over its 100 tests [s] (abstract)."""
PAPER_MEAN_ERROR = 5.0180e-4
"""The paper's average end-effector to target distance over its 100 tests (abstract; it says
mm, for unit links) [link units]."""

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
        figure_options: n and k of the paper's linear mode in Figs. 5, 7 and 9/10 (the paper's
            obstacle test used 4101 and 800).
        method_figures: Whether to measure Figs. 5, 7 and 9/10 in the paper's mode at all.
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
    figure_options: Mapping[str, Any] = field(default_factory=lambda: dict(PAPER_LINEAR))
    method_figures: bool = True

    @classmethod
    def quick(cls, **changes: Any) -> Settings:
        """A reduced setting for smoke tests: 8 targets, one repeat, coarse paper searches.

        Figs. 5, 7 and 9/10 use n = 1001, k = 200: on the paper's obstacle scenes that gives
        the statuses and clearance signs of n = 4101, k = 800 at 1/16 of the cost.
        """
        settings = dict(
            tests=8,
            repeats=dict.fromkeys(MODES, 1),
            options={
                "bezier-paper-linear": {"n": 401, "k": 80},
                "bezier-paper-binary": {"n": 501, "k": 90},
            },
            table_targets=3,
            figure_options={"n": 1001, "k": 200},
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


@dataclass(frozen=True)
class PaperStudy:
    """Everything :func:`run_paper` measured, for :mod:`sim.reports.paper`.

    Attributes:
        settings: The settings it ran with.
        modes: Modes measured (registered in ``SOLVERS``).
        missing: Modes asked for but not registered.
        fig8: ``(target, result)`` of the figure solver on each of the paper's nine targets.
        fig8_paper: The same with the paper's binary search, or ``()`` when it is not measured.
        fig10: ``(scene, result)`` of the figure solver on each obstacle scene.
        targets: The random targets (tests, 2) [link units].
        stats: Mode -> :func:`summarize` of its solves of the random targets.
        table: ``(target, mode, solve)`` per Table 1 row.
        remedy: ``(mode, P1 shift, solve)`` at the critical-zone target (2, 2), with the
            paper's shift and its opposite.
        elapsed: Wall time of the whole study [s].
        obstacles: Fig. 9/10 in the paper's own mode and the radius sweep (None when not
            measured: ``settings.method_figures`` off, or the paper's linear mode missing).
        reflection: Fig. 7 (None when not measured).
        smoothing: Fig. 5 (None when not measured).
    """

    settings: Settings
    modes: tuple[str, ...]
    missing: tuple[str, ...]
    fig8: tuple[tuple[np.ndarray, IKResult], ...]
    fig8_paper: tuple[tuple[np.ndarray, IKResult], ...]
    fig10: tuple[tuple[Scene, IKResult], ...]
    targets: np.ndarray
    stats: Mapping[str, Mapping[str, float]]
    table: tuple[tuple[np.ndarray, str, Solve], ...]
    remedy: tuple[tuple[str, float, Solve], ...]
    elapsed: float
    obstacles: ObstacleStudy | None = None
    reflection: Reflection | None = None
    smoothing: SmoothingStudy | None = None


CRITICAL_TARGET = (2.0, 2.0)
"""The paper's critical-zone target (Fig. 8h)."""
CRITICAL_SHIFT = -0.2
"""The paper's remedy there: "By shifting the point P1 by 0.2 to the left, a much more precise
distance can be obtained"."""


def _solve_targets(
    solver: str, targets: Any, options: Mapping[str, Any] | None = None
) -> tuple[tuple[np.ndarray, IKResult], ...]:
    fn = SOLVERS[solver]
    chain = np.asarray(PAPER_JOINTS, dtype=float)
    return tuple(
        (np.asarray(t, dtype=float), fn(chain, t, **dict(options or {})))
        for t in np.asarray(targets, dtype=float).reshape(-1, 2)
    )


def run_paper(settings: Settings | None = None) -> PaperStudy:
    """Solve the paper's experiments: Figs. 5, 7, 8, 9/10, the random tests, Table 1, the remedy.

    Modes missing from ``SOLVERS`` are listed as missing rather than measured.

    Raises:
        ValueError: ``settings.figure_solver`` is not registered.
    """
    settings = settings or Settings()
    started = time.perf_counter()
    chain = np.asarray(PAPER_JOINTS, dtype=float)
    modes = tuple(mode for mode in settings.modes if mode in SOLVERS)
    missing = tuple(mode for mode in settings.modes if mode not in SOLVERS)
    if settings.figure_solver not in SOLVERS:
        raise ValueError(
            f"figure_solver: expected one of {', '.join(SOLVERS)}, got {settings.figure_solver!r}"
        )
    fig8 = _solve_targets(settings.figure_solver, PAPER_TARGETS)
    fig8_paper: tuple[tuple[np.ndarray, IKResult], ...] = ()
    if "bezier-paper-binary" in modes:
        options = settings.options.get("bezier-paper-binary", {})
        fig8_paper = _solve_targets("bezier-paper-binary", PAPER_TARGETS, options)
    fig10 = tuple(
        (
            scene,
            SOLVERS[settings.figure_solver](
                scene.joints, scene.target, obstacles=scene.obstacles, link_radius=scene.link_radius
            ),
        )
        for scene in PAPER_OBSTACLE_SCENES
    )

    def timed(mode: str, target: Any, **extra: Any) -> Solve:
        options = {**settings.options.get(mode, {}), **extra}
        repeats = int(settings.repeats.get(mode, 1)) if not extra else 1
        return solve_timed(mode, chain, target, repeats=repeats, **options)

    targets = paper_targets(settings.tests, settings.seed, chain)
    stats = {mode: summarize([timed(mode, t) for t in targets]) for mode in modes}
    table = tuple(
        (target, mode, timed(mode, target))
        for target in PAPER_TARGETS[: settings.table_targets]
        for mode in modes
    )
    remedy = tuple(
        (mode, shift, timed(mode, CRITICAL_TARGET, p1_shift=shift))
        for mode in modes
        if mode.startswith("bezier-paper")
        for shift in (0.0, CRITICAL_SHIFT, -CRITICAL_SHIFT)
    )
    method: dict[str, Any] = {}
    if settings.method_figures and {"bezier-paper-linear", "bezier"} <= set(SOLVERS):
        options = settings.figure_options
        method = {
            "obstacles": run_obstacles(options),
            "reflection": run_reflection(options),
            "smoothing": run_smoothing(options),
        }
    return PaperStudy(
        settings, modes, missing, fig8, fig8_paper, fig10, targets, stats, table, remedy,
        time.perf_counter() - started, **method,
    )  # fmt: skip
