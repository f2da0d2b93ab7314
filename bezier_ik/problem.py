"""The boundary every solver shares: input validation, options, and the honest result.

Solvers validate once here, run their inner loops on clean arrays, and build their
:class:`~bezier_ik.IKResult` with :func:`finish`, so that every solver measures error,
link drift, clearance and self-clearance the same way and assigns statuses by the same rule
(the acceptance checks themselves live in :mod:`bezier_ik.admissible`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from .admissible import Admissible
from .chain import as_point, chain_and_lengths, max_link_error
from .errors import InvalidObstacleError, InvalidOptionError
from .obstacles import Obstacle, as_obstacles
from .result import IKResult, Status

__all__ = [
    "BASELINE_TOL",
    "Problem",
    "finish",
    "make_problem",
    "option",
    "tolerance",
    "unknown_options",
]

BASELINE_TOL = 2e-7
"""Default tip tolerance of the iterative baselines, as a fraction of the chain's length (1e-6
link units on the paper's arm): relative, so that scaling a problem scales its tolerance."""


@dataclass(frozen=True)
class Problem:
    """A validated IK problem.

    Attributes:
        joints: Start pose (m, 2) [link units].
        target: Target (2,) [link units].
        lengths: Link lengths (m-1,) [link units].
        total: Chain length [link units].
        r_min: Inner radius of the reachable annulus [link units].
        obstacles: Validated obstacles.
        link_radius: Radius of the link capsules [link units].
    """

    joints: np.ndarray
    target: np.ndarray
    lengths: np.ndarray
    total: float
    r_min: float
    obstacles: tuple[Obstacle, ...]
    link_radius: float

    @property
    def base(self) -> np.ndarray:
        """The fixed base joint (2,)."""
        return self.joints[0]

    @property
    def distance(self) -> float:
        """Base-to-target distance [link units]."""
        return math.hypot(*(self.target - self.joints[0]))

    @property
    def n_links(self) -> int:
        """Number of links (m - 1)."""
        return len(self.lengths)

    def beyond_reach(self, tol: float) -> bool:
        """Whether the target is more than ``tol`` beyond the chain's length."""
        return self.distance - self.total > tol

    def inside_inner_disc(self, tol: float) -> bool:
        """Whether the target is more than ``tol`` inside the inner unreachable disc."""
        return self.r_min - self.distance > tol


def make_problem(
    joints: npt.ArrayLike,
    target: npt.ArrayLike,
    obstacles: Iterable[object] | None = (),
    link_radius: float = 0.0,
) -> Problem:
    """Validate a solver's inputs.

    Raises:
        InvalidChainError: Bad joint positions.
        InvalidTargetError: Bad target.
        InvalidObstacleError: Bad obstacle or negative/non-finite ``link_radius``.
    """
    chain, values = chain_and_lengths(joints)
    point = as_point(target)
    items = as_obstacles(obstacles)
    try:
        radius = float(link_radius)
    except (TypeError, ValueError) as exc:
        raise InvalidObstacleError(
            f"link_radius: expected a number >= 0, got {link_radius!r}", link_radius
        ) from exc
    if not math.isfinite(radius) or radius < 0:
        raise InvalidObstacleError(
            f"link_radius: expected a finite number >= 0, got {link_radius!r}", link_radius
        )
    lengths = np.array(values)
    for array in (chain, point, lengths):
        array.setflags(write=False)
    total = math.fsum(values)
    r_min = max(0.0, 2.0 * max(values) - total)
    return Problem(chain, point, lengths, total, r_min, items, radius)


def unknown_options(solver: str, options: Mapping[str, Any], valid: Iterable[str]) -> None:
    """Reject options a solver does not know.

    Raises:
        InvalidOptionError: Naming the unknown option and listing the valid ones.
    """
    valid = sorted(valid)
    for name in options:
        if name not in valid:
            raise InvalidOptionError(
                f"{solver}: unknown option {name!r}; valid options: {', '.join(valid)}",
                name,
                options[name],
                valid,
            )


def option(
    solver: str,
    name: str,
    value: Any,
    kind: type,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
) -> Any:
    """Check one numeric option's type and range and return it converted.

    Raises:
        InvalidOptionError: Wrong type, NaN, or out of range.
    """
    expected = "an integer" if kind is int else "a number"
    bounds = []
    if low is not None:
        bounds.append(f"{'>' if low_open else '>='} {low}")
    if high is not None:
        bounds.append(f"<= {high}")
    wanted = expected + (" " + " and ".join(bounds) if bounds else "")
    if isinstance(value, bool) or (kind is int and not isinstance(value, int | np.integer)):
        raise InvalidOptionError(f"{solver}: {name} expected {wanted}, got {value!r}", name, value)
    try:
        converted = kind(value)
    except (TypeError, ValueError) as exc:
        raise InvalidOptionError(
            f"{solver}: {name} expected {wanted}, got {value!r}", name, value
        ) from exc
    bad = (
        (kind is float and not math.isfinite(converted))
        or (low is not None and (converted <= low if low_open else converted < low))
        or (high is not None and converted > high)
    )
    if bad:
        raise InvalidOptionError(f"{solver}: {name} expected {wanted}, got {value!r}", name, value)
    return converted


def tolerance(solver: str, tol: Any, problem: Problem, fraction: float) -> float:
    """A solver's tip tolerance: ``tol`` checked, or ``fraction`` of the chain's length if None.

    Raises:
        InvalidOptionError: ``tol`` is not a number > 0.
    """
    if tol is None:
        return fraction * problem.total
    return option(solver, "tol", tol, float, low=0.0, low_open=True)


def finish(
    problem: Problem,
    joints: np.ndarray,
    *,
    solver: str,
    iterations: int,
    tol: float,
    unreachable: bool = False,
    converged: bool = True,
    min_clearance: float = 0.0,
    blocked: bool = False,
    control_points: np.ndarray | None = None,
    curve: str | None = None,
    info: Mapping[str, Any] | None = None,
    check: Admissible | None = None,
) -> IKResult:
    """Measure a pose and give it its honest status: the one status rule of every solver.

    In order: an ``unreachable`` target is ``UNREACHABLE``; a pose the caller declares
    ``blocked`` is ``BLOCKED``; a pose that is not ``converged``, or whose tip or any link is
    more than ``tol`` off, is ``NOT_CONVERGED``; a reaching pose that is not admissible
    (:class:`~bezier_ik.admissible.Admissible`: obstacle clearance below ``min_clearance``, or
    two non-adjacent links overlapping) is ``BLOCKED`` with the failed check in
    ``info["reason"]``; every other pose is ``REACHED``.

    ``check`` is the acceptance rule if the caller already built it for this problem (its own
    ``min_clearance`` then applies); otherwise it is built here from ``min_clearance``.
    """
    tip = joints[-1].tolist()
    error = math.hypot(tip[0] - problem.target[0], tip[1] - problem.target[1])
    drift = max_link_error(joints, problem.lengths)
    if check is None:
        check = Admissible(problem, min_clearance)
    measure = check.measure(joints)
    extra = dict(info) if info else {}
    if unreachable:
        status = Status.UNREACHABLE
    elif blocked:
        status = Status.BLOCKED
    elif not (converged and error <= tol and drift <= tol):
        status = Status.NOT_CONVERGED
    elif not measure.admissible:
        status = Status.BLOCKED
        extra["reason"] = measure.reason
    else:
        status = Status.REACHED
    return IKResult(
        joints=joints,
        status=status,
        error=error,
        iterations=iterations,
        link_error=drift,
        clearance=measure.clearance,
        control_points=control_points,
        curve=curve,
        solver=solver,
        info=extra,
        self_clearance=measure.self_clearance,
    )
