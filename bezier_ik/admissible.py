"""What a pose must satisfy, besides reaching, to count as REACHED: the one acceptance rule.

A pose is *admissible* when

* its link capsules keep at least ``min_clearance`` from every obstacle (the floor's contact
  with the base joint excepted), and
* every relative joint angle lies within its limits (:mod:`bezier_ik.limits`, to
  :data:`~bezier_ik.limits.LIMIT_TOL`), when the problem has limits, and
* no two non-adjacent link capsules overlap: a positive self-clearance
  (:mod:`bezier_ik.self_collision`; with ``link_radius = 0`` the links neither cross nor touch),
  and on chains of three or more links the target lies more than two link radii from the base
  (the first and last links hold base and tip: closer, they touch whatever the pose).

:func:`bezier_ik.problem.finish` gives a reaching pose that is not admissible the status
``BLOCKED`` with the failed check in ``info["reason"]``, and the Bezier solver's pose search
(:mod:`bezier_ik.avoid`) accepts a candidate with the same :class:`Admissible`, so the search
can never accept what the status rule rejects. NaN measures fail every check (no proof of a
free pose).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from .limits import LIMIT_TOL, link_angles, wrap
from .obstacles import ClearanceFunction
from .self_collision import closest_pair

if TYPE_CHECKING:
    from .problem import Problem

__all__ = ["Admissible", "Measure"]


class Measure(NamedTuple):
    """How one pose fares against the acceptance rule (a named tuple: made for every candidate).

    Attributes:
        clearance: Smallest link-obstacle gap [link units]; ``inf`` without obstacles.
        self_clearance: Smallest gap between non-adjacent link capsules [link units]; ``inf``
            for chains of fewer than three links.
        self_pair: The two links attaining ``self_clearance`` (``(-1, -1)`` if none).
        limit_excess: Largest amount by which a joint angle leaves its limits [rad]; negative
            inside, ``-inf`` without limits.
        admissible: Whether every check passed.
        reason: The first failed check, in words; ``None`` when admissible.
    """

    clearance: float
    self_clearance: float
    self_pair: tuple[int, int]
    limit_excess: float
    admissible: bool
    reason: str | None

    @property
    def key(self) -> tuple[float, float]:
        """Ranking of admissible poses: the freer from obstacles, then from itself, first."""
        return (self.clearance, self.self_clearance)


class Admissible:
    """The acceptance rule for one problem (built once, applied to many poses).

    Args:
        problem: The validated problem (obstacles, link radius).
        min_clearance: Obstacle clearance an admissible pose keeps, >= 0 [link units].
    """

    def __init__(self, problem: Problem, min_clearance: float = 0.0) -> None:
        self.min_clearance = float(min_clearance)
        self.link_radius = problem.link_radius
        self.base = problem.base_xy
        self.limits = problem.limits
        self.base_angle = problem.base_angle
        self.field = (
            ClearanceFunction(problem.obstacles, problem.link_radius) if problem.obstacles else None
        )
        # A scale that makes the deficits of different checks comparable [link units].
        self.scale = problem.total / problem.n_links
        # The first link holds the base and the last the tip: on three or more links their gap
        # is at most the target's distance from the base, so a target within two link radii
        # of the base has no admissible pose (whatever rounding leaves of the touch).
        self.impossible = None
        distance = problem.distance
        if problem.n_links >= 3 and not distance > 2.0 * problem.link_radius:
            self.impossible = (
                f"self-collision: the target is {distance:.3g} from the base, not more "
                f"than two link radii ({2.0 * problem.link_radius:.3g}): the first and last "
                "links would touch or overlap"
            )

    def measure(self, joints: np.ndarray) -> Measure:
        """Measure a pose (m, 2) against every check."""
        rows = joints.tolist()
        gap = self.field(joints) if self.field is not None else math.inf
        excess, joint = -math.inf, -1
        if self.limits is not None:
            angles = link_angles(rows, self.base_angle)
            excess, joint = self.limits.excess(angles)
        distance, i, j = closest_pair(rows)
        self_gap = distance - 2.0 * self.link_radius
        reason = None
        if not gap >= self.min_clearance:
            reason = (
                f"collision: obstacle clearance {gap:.3g} below the required "
                f"{self.min_clearance:.3g}"
            )
        elif not excess <= LIMIT_TOL:
            low, high = self.limits.low[joint], self.limits.high[joint]
            reason = (
                f"joint limits: joint {joint} at {angles[joint]:.6g} rad, outside "
                f"[{low:.6g}, {high:.6g}]"
            )
        elif self.impossible is not None:
            reason = self.impossible
        elif not self_gap > 0.0:
            reason = (
                f"self-collision: links {i} and {j} "
                + ("cross or touch" if self.link_radius == 0.0 else "overlap")
                + f" (self-clearance {self_gap:.3g})"
            )
        return Measure(gap, self_gap, (i, j), excess, reason is None, reason)

    def first_link_ok(self, x: float, y: float) -> bool:
        """Whether the first link alone, from the base to joint 1 at ``(x, y)``, passes.

        A cheap necessary condition that lets a search skip hopeless first-link directions:
        the link's obstacle clearance and the first joint's limits.
        """
        if self.limits is not None:
            angle = wrap(math.atan2(y - self.base[1], x - self.base[0]) - self.base_angle)
            low, high = self.limits.low[0], self.limits.high[0]
            if not low - LIMIT_TOL <= angle <= high + LIMIT_TOL:
                return False
        if self.field is None:
            return True
        return self.field(np.array([self.base, (x, y)])) >= self.min_clearance

    def deficit(self, m: Measure) -> float:
        """How far a pose is from admissible [link units]; <= 0 when it is (within ties).

        The largest of the obstacle shortfall, the self-overlap and the limit excess (as an arc
        of one mean link length): the blocked search returns the pose of smallest deficit,
        the least-violating one found.
        """
        values = (self.min_clearance - m.clearance, -m.self_clearance, m.limit_excess * self.scale)
        if any(math.isnan(v) for v in values):
            return math.inf
        return max(values)
