"""The paper's Fig. 5: the final pose smoothed by shifting P1,1 in +x, in its mode and exact.

Section III.D: "the pose can be improved by shifting the position of P1,1 in positive x axis
direction". The paper names neither the target of its Fig. 5 nor the shift. We use its first
Fig. 8 target, (4, 0), and the shift of a sweep whose pose is smoothest. On that target the
base->target line is the x axis, so the exact mode's ``p1_along`` (P1's position along the line,
as a fraction of the distance) is P1's x over 4: the two modes place P1 alike and differ only
in how exactly the joints sit on the curve.

Smoothness: the relative angles of the interior joints (the bends between consecutive links,
:func:`bezier_ik.relative_angles` without the first, which is the first link's tilt from the
vertical start): the largest bend and the spread (largest minus smallest). A circular arc has
equal bends, spread 0.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from bezier_ik.chain import relative_angles
from bezier_ik.result import IKResult, Status
from bezier_ik.scenes import PAPER_JOINTS
from bezier_ik.solvers import SOLVERS

__all__ = [
    "FIG5_SHIFTS",
    "FIG5_TARGET",
    "SmoothPose",
    "SmoothingStudy",
    "run_smoothing",
    "smoothness",
]

FIG5_TARGET = (4.0, 0.0)
"""Target of our Fig. 5: the first of the paper's Fig. 8 targets [link units]."""

FIG5_SHIFTS = tuple(0.25 * i for i in range(13))
"""Shifts of P1,1 in +x swept for the smoothest pose, 0 to 3 [link units]."""


def smoothness(joints: npt.ArrayLike) -> tuple[float, float]:
    """Largest |bend| and spread (max - min) of the interior joints' bends [deg]."""
    bends = np.degrees(relative_angles(joints)[1:])
    if bends.size == 0:
        return 0.0, 0.0
    return float(np.abs(bends).max()), float(bends.max() - bends.min())


@dataclass(frozen=True)
class SmoothPose:
    """One pose of Fig. 5 with its smoothness.

    Attributes:
        mode: Solver name.
        shift: Shift of P1,1 in x (the paper's mode) [link units].
        along: P1's position along the base->target line, fraction of the distance.
        result: The result.
        max_bend: Largest |bend| of the interior joints [deg].
        spread: Largest minus smallest bend [deg].
    """

    mode: str
    shift: float
    along: float
    result: IKResult
    max_bend: float
    spread: float


def _pose(mode: str, shift: float, along: float, result: IKResult) -> SmoothPose:
    return SmoothPose(mode, shift, along, result, *smoothness(result.joints))


def _along(result: IKResult) -> float:
    """Position of the result's P1 along its base->target line, fraction of the distance."""
    p0, p1, p2 = np.asarray(result.control_points, dtype=float)
    line = p2 - p0
    return float(np.dot(p1 - p0, line) / np.dot(line, line))


@dataclass(frozen=True)
class SmoothingStudy:
    """Fig. 5: the sweep of the shift, and the two poses in both modes.

    Attributes:
        joints: The start pose (m, 2) [link units].
        target: The target (2,) [link units].
        sweep: The paper mode's pose at every shift of the sweep.
        shift: The shift drawn: the reached pose with the smallest spread [link units].
        paper: The paper mode's poses, (unshifted, shifted).
        exact: The exact mode's poses at the same positions of P1 along the line.
    """

    joints: np.ndarray
    target: np.ndarray
    sweep: tuple[SmoothPose, ...]
    shift: float
    paper: tuple[SmoothPose, SmoothPose]
    exact: tuple[SmoothPose, SmoothPose]


def run_smoothing(
    options: Mapping[str, Any],
    *,
    target: Sequence[float] = FIG5_TARGET,
    shifts: Sequence[float] = FIG5_SHIFTS,
) -> SmoothingStudy:
    """Sweep P1,1's +x shift in the paper's mode (``options``: its n, k) and solve exact.

    Raises:
        ValueError: ``shifts`` does not start at 0 (the unshifted pose), or no shifted pose of
            the sweep reaches the target.
    """
    if not shifts or shifts[0] != 0.0:
        raise ValueError(f"shifts: expected a sweep starting at 0.0, got {tuple(shifts)!r}")
    goal = np.asarray(target, dtype=float)
    paper = SOLVERS["bezier-paper-linear"]
    sweep = []
    for shift in shifts:
        result = paper(PAPER_JOINTS, goal, p1_shift=float(shift), **options)
        along = _along(result) if result.control_points is not None else math.nan
        sweep.append(_pose("bezier-paper-linear", float(shift), along, result))
    reached = [p for p in sweep[1:] if p.result.status is Status.REACHED]
    if not reached:
        raise ValueError(f"target {tuple(goal)}: no shifted pose of the sweep reaches it")
    best = min(reached, key=lambda p: p.spread)
    exact = tuple(
        _pose("bezier", p.shift, p.along, SOLVERS["bezier"](PAPER_JOINTS, goal, p1_along=p.along))
        for p in (sweep[0], best)
    )
    return SmoothingStudy(
        np.asarray(PAPER_JOINTS), goal, tuple(sweep), best.shift, (sweep[0], best), exact
    )
