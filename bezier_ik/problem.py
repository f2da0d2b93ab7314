"""The boundary every solver shares: input validation, options, and the honest result.

Solvers validate once here, run their inner loops on clean arrays, and build their
:class:`~bezier_ik.IKResult` with :func:`finish`, so that every solver measures error,
link drift, clearance and self-clearance the same way and assigns statuses by the same rule
(the acceptance checks themselves live in :mod:`bezier_ik.admissible`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from .admissible import Admissible, Measure
from .chain import checked_chain, checked_point, max_link_error
from .limits import JointLimits, as_base_angle, as_joint_limits
from .obstacles import Obstacle, as_link_radius, as_obstacles
from .options import option, unknown_options
from .result import IKResult, Status

__all__ = [
    "BASELINE_TOL",
    "LIMIT_OPTIONS",
    "Problem",
    "finish",
    "limit_options",
    "make_problem",
    "option",
    "tolerance",
    "unknown_options",
]

LIMIT_OPTIONS = ("base_angle", "joint_limits")
"""Options every solver takes and passes to :func:`make_problem`."""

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
        limits: Joint limits on the relative angles, or ``None`` (no limits).
        base_angle: Direction of the first link at relative angle 0 [rad].
    """

    joints: np.ndarray
    target: np.ndarray
    lengths: np.ndarray
    total: float
    r_min: float
    obstacles: tuple[Obstacle, ...]
    link_radius: float
    limits: JointLimits | None = None
    base_angle: float = math.pi / 2

    @property
    def base(self) -> np.ndarray:
        """The fixed base joint (2,)."""
        return self.joints[0]

    # Python floats the solvers' inner loops read, made once per problem (a cached property
    # costs a lock on its first read, and every solve reads these).
    base_xy: tuple[float, float] = field(init=False, repr=False, compare=False)
    """The base as Python floats."""
    target_xy: tuple[float, float] = field(init=False, repr=False, compare=False)
    """The target as Python floats."""
    lengths_list: list[float] = field(init=False, repr=False, compare=False)
    """The link lengths as Python floats [link units] (do not modify)."""
    distance: float = field(init=False, repr=False, compare=False)
    """Base-to-target distance [link units]."""

    def __post_init__(self) -> None:
        (bx, by), (tx, ty) = self.joints[0].tolist(), self.target.tolist()
        # Frozen: the derived fields are set once, here, in one update of the instance dict.
        self.__dict__.update(_derived((bx, by), (tx, ty), self.lengths.tolist()))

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


def _derived(
    base_xy: tuple[float, float], target_xy: tuple[float, float], lengths_list: list[float]
) -> dict[str, Any]:
    """The :class:`Problem` fields derived from the others, from their Python floats."""
    (bx, by), (tx, ty) = base_xy, target_xy
    return {
        "base_xy": base_xy,
        "target_xy": target_xy,
        "lengths_list": lengths_list,
        "distance": math.hypot(tx - bx, ty - by),
    }


def make_problem(
    joints: npt.ArrayLike,
    target: npt.ArrayLike,
    obstacles: Iterable[object] | None = (),
    link_radius: float = 0.0,
    *,
    joint_limits: Any = None,
    base_angle: Any = math.pi / 2,
) -> Problem:
    """Validate a solver's inputs.

    Args:
        joints: Start pose (m, 2) [link units].
        target: Target (2,) [link units].
        obstacles: Capsules and floors.
        link_radius: Radius of the link capsules, >= 0 [link units].
        joint_limits: ``[(low, high), ...]``, one pair per link on the relative angles
            [rad], or ``None``; see :mod:`bezier_ik.limits` for the rules.
        base_angle: Direction of the first link at relative angle 0 [rad].

    Raises:
        InvalidChainError: Bad joint positions.
        InvalidTargetError: Bad target.
        InvalidObstacleError: Bad obstacle or negative/non-finite ``link_radius``.
        InvalidOptionError: Bad ``joint_limits`` or ``base_angle``, or a start pose outside
            its limits.
    """
    chain, rows, values, total = checked_chain(joints)
    point, target_xy = checked_point(target)
    items = as_obstacles(obstacles)
    radius = as_link_radius(link_radius)
    lengths = np.array(values)
    chain.setflags(write=False)
    point.setflags(write=False)
    lengths.setflags(write=False)
    r_min = max(0.0, 2.0 * max(values) - total)
    angle = base_angle if type(base_angle) is float else as_base_angle(base_angle)
    if not math.isfinite(angle):
        angle = as_base_angle(angle)  # raises, naming the option
    limits = None
    if joint_limits is not None:
        limits = as_joint_limits(joint_limits, len(values), rows, angle)
    # Built without Problem's __init__: the checks above have every derived value already
    # (the same floats: rows[0] and target_xy are the arrays' tolist(), values the lengths').
    problem = object.__new__(Problem)
    problem.__dict__.update(
        joints=chain, target=point, lengths=lengths, total=total, r_min=r_min, obstacles=items,
        link_radius=radius, limits=limits, base_angle=angle,
        **_derived((rows[0][0], rows[0][1]), target_xy, values),
    )  # fmt: skip
    return problem


def limit_options(options: Mapping[str, Any]) -> dict[str, Any]:
    """The :data:`LIMIT_OPTIONS` among a solver's options, for :func:`make_problem`."""
    return {name: options[name] for name in LIMIT_OPTIONS if name in options}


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
    measure: Measure | None = None,
) -> IKResult:
    """Measure a pose and give it its honest status: the one status rule of every solver.

    In order: an ``unreachable`` target is ``UNREACHABLE``; a pose the caller declares
    ``blocked`` is ``BLOCKED``; a pose that is not ``converged``, or whose tip or any link is
    more than ``tol`` off, is ``NOT_CONVERGED``; a reaching pose that is not admissible
    (:class:`~bezier_ik.admissible.Admissible`: obstacle clearance below ``min_clearance``,
    two non-adjacent links overlapping, or a joint angle outside its limits) is ``BLOCKED``
    with the failed check in
    ``info["reason"]``; every other pose is ``REACHED``.

    ``check`` is the acceptance rule if the caller already built it for this problem (its own
    ``min_clearance`` then applies); otherwise it is built here from ``min_clearance``.
    ``measure`` is ``check``'s measure of these very joints, if the caller has it already.
    """
    rows = joints.tolist()
    tx, ty = problem.target_xy
    error = math.hypot(rows[-1][0] - tx, rows[-1][1] - ty)
    drift = max_link_error(rows, problem.lengths_list)
    if measure is None:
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
