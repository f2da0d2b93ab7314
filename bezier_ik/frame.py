"""What every curve family of the exact solver shares: the base->target frame and the candidate.

A family turns (problem, side, P1 position) into a :class:`Candidate` pose; see
:mod:`bezier_ik.bezier` for the method.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any, NamedTuple

import numpy as np

from .problem import Problem

__all__ = ["EPS", "Candidate", "Frame", "bend_side", "control_polygon", "frame"]

EPS = 2.220446049250313e-16
"""Machine epsilon of float64."""


class Candidate(NamedTuple):
    """One exact pose on one curve, before it is measured against obstacles.

    A named tuple: every family makes a few per solve, and a frozen dataclass costs a
    microsecond or two more to build.

    Attributes:
        joints: Joint positions (m, 2), or ``None`` when the family cannot hold the chain.
        curve: ``"quadratic"``, ``"blend"``, ``"arc"``, ``"bridge"``, ``"fold"``, ``"straight"``
            or ``"folded"``.
        control_points: (3, 2) control points of the (rational) quadratic Bezier, or ``None``.
        weight: Weight of P1 (1 for the polynomial quadratic).
        evaluations: Residual evaluations spent.
        converged: Whether the root finder met its tolerance within the budget.
        info: Curve parameters (P1 height and position, side, arc geometry).
    """

    joints: np.ndarray | None
    curve: str
    control_points: np.ndarray | None = None
    weight: float = 1.0
    evaluations: int = 0
    converged: bool = True
    info: dict[str, Any] | None = None


class Frame(NamedTuple):
    """The base->target frame in Python floats: origin, unit ``u`` to the target, normal ``n``.

    ``n`` is the left normal of ``u`` times ``side``, so local ``(x, y)`` maps to the world as
    ``origin + x u + y n`` and the curve bulges toward local +y. A named tuple: a solve makes
    several.
    """

    ox: float
    oy: float
    ux: float
    uy: float
    nx: float
    ny: float
    dist: float
    side: int

    def world(self, x: float, y: float) -> tuple[float, float]:
        """Local coordinates to world coordinates."""
        return (self.ox + x * self.ux + y * self.nx, self.oy + x * self.uy + y * self.ny)

    def homogeneous(self, qx: float, qy: float, w: float) -> np.ndarray:
        """World numerator control ``w * P1`` of a rational quadratic whose local one is ``q``.

        ``w * P1_world = w * origin + qx u + qy n``: defined for every weight, ``w = 0``
        included, where P1 itself is at infinity.
        """
        return np.array(
            [w * self.ox + qx * self.ux + qy * self.nx, w * self.oy + qx * self.uy + qy * self.ny]
        )

    def points(self, local: Iterable[tuple[float, float]]) -> np.ndarray:
        """Local points to a world (k, 2) array, k >= 1 (:meth:`world` of each, inlined).

        The coordinates go to numpy as one flat list (a list of pairs costs more to convert).
        """
        ox, oy, ux, uy, nx, ny = self[:6]
        flat: list[float] = []
        for x, y in local:
            flat += (ox + x * ux + y * nx, oy + x * uy + y * ny)
        return np.array(flat).reshape(-1, 2)


def frame(problem: Problem, side: int) -> Frame:
    """The base->target frame bending to ``side`` (+1 left, -1 right)."""
    # The problem's Python floats (set once per problem): this runs a few times per solve.
    (ox, oy), (tx, ty), dist = problem.base_xy, problem.target_xy, problem.distance
    if dist > 0.0:
        ux, uy = (tx - ox) / dist, (ty - oy) / dist
    else:
        ux, uy = _fallback_direction(problem)
    return Frame(ox, oy, ux, uy, -side * uy, side * ux, dist, side)


def _fallback_direction(problem: Problem) -> tuple[float, float]:
    """Direction used when the target is on the base: toward the current tip, else up."""
    ox, oy = problem.base.tolist()
    for x, y in problem.joints.tolist()[:0:-1]:
        norm = math.hypot(x - ox, y - oy)
        if norm > 1e-12 * problem.total:
            return (x - ox) / norm, (y - oy) / norm
    return 0.0, 1.0


def bend_side(problem: Problem) -> int:
    """The side (+1 left, -1 right of base->target) on which the arm bends.

    The side on which the current arm lies: the sign of the sum of every joint's signed
    distance from the base->target line. For the paper's start (an arm off the line only
    through its end effector) that is the end effector's side, where the paper puts P1; for a
    bent arm it is the side of its bulge, which stays put while the target moves along the
    arm's tip (tracking), where the tip's own side would flicker. A chain lying entirely on the
    line bends to the left (counter-clockwise of the base->target direction).
    """
    f = frame(problem, 1)
    ux, uy, ox, oy = f.ux, f.uy, f.ox, f.oy
    total = 0.0
    for x, y in problem.joints.tolist()[1:]:
        total += ux * (y - oy) - uy * (x - ox)
    if abs(total) <= 1e-12 * problem.total * problem.n_links:
        return 1
    return 1 if total > 0 else -1


def control_polygon(problem: Problem, f: Frame, px: float, py: float) -> np.ndarray:
    """The control points (3, 2) P0, P1, P2 with P1 at local ``(px, py)``."""
    (bx, by), (tx, ty) = problem.base_xy, problem.target_xy
    return np.array([bx, by, *f.world(px, py), tx, ty]).reshape(3, 2)  # one flat list: cheaper
