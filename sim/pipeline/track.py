"""``track`` motion: re-solve toward a moving target every control period, certified step by step.

The target moves from the start tip to the goal on a straight line (:class:`TipLine`). Every
control period the solver is warm-started from the arm's measured pose (its angles clipped into
the joint limits, :func:`sim.pipeline.limits.clip_pose`) toward the target's current point,
with the obstacles and the floor, and its pose becomes the next setpoints **only when the step
is safe** (whatever the solver's status on the way: a target line may cross an obstacle, and a
pose short of such a target is a fine place to pass):

- no joint moves more than :data:`MAX_TRACK_STEP` since the last accepted setpoints (a larger
  change is a jump of the pose, not a motion the servos can follow);
- the straight joint-space segment from the last accepted setpoints to the new ones is
  certified (:meth:`sim.pipeline.clearance.PathChecker.certify`) to keep
  :data:`sim.pipeline.plan.PLAN_MARGIN` (or half the start pose's clearance, when less) from
  every obstacle, the floor and the arm itself, within the joint limits.

The first step that fails any of these **stops tracking** at that period; the reason and the
time are recorded (:attr:`Track.reason`). The arm then finishes the way an ``interpolate`` trial
does: the solver's pose for the goal, from the last accepted pose, reached along a certified
joint-space path (:func:`sim.pipeline.plan.plan_path`, a rest-to-rest ramp from the held
setpoints). When no certified path exists the arm holds the last accepted setpoints and the
path is reported uncertified (the trial's outcome ``no_free_path``), rather than dragging links
across an obstacle.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bezier_ik.obstacles import Obstacle
from bezier_ik.result import IKResult, Status

from .arm import Arm
from .clearance import PathChecker
from .limits import clip_pose
from .loop import CONTROL_DT
from .motion import MAX_JOINT_ACCEL, RestToRest, TipLine
from .plan import PLAN_MARGIN, JointPath, end_margin, plan_path
from .servo import Feedforward
from .setpoints import joint_angles

__all__ = ["MAX_JOINT_SPEED", "MAX_TRACK_STEP", "BoundSolver", "Track"]

MAX_JOINT_SPEED = 4.0
"""Peak joint speed of a rest-to-rest ramp (``interpolate``, and a track's detour) [rad/s]."""
MAX_TRACK_STEP = 0.2
"""Largest change of any joint angle between two accepted track setpoints, one control period
apart [rad] (20 rad/s: five times the ramps' peak joint speed; the warm-started exact solver
moves ~0.01 rad per period at the target's peak speed, a jump between solution branches
0.5-3 rad)."""


@dataclass
class BoundSolver:
    """A solver bound to one trial's scene and limits, counting its calls and wall time.

    Attributes:
        limits: The ``joint_limits`` given to the solver (n, 2) [rad], or ``None``.
    """

    name: str
    solve: Callable[..., IKResult]
    obstacles: tuple[Obstacle, ...]
    link_radius: float
    options: dict[str, Any]
    limits: np.ndarray | None = None
    seconds: float = 0.0
    calls: int = 0

    def __post_init__(self) -> None:
        if self.limits is not None:
            self.options = {**self.options, "joint_limits": self.limits.tolist()}

    def __call__(self, pose: np.ndarray, point: np.ndarray) -> IKResult:
        """Solve from ``pose`` (m, 2) toward ``point`` (2,) [link units] in the bound scene."""
        tic = time.perf_counter()
        result = self.solve(
            pose, point, obstacles=self.obstacles, link_radius=self.link_radius, **self.options
        )
        self.seconds += time.perf_counter() - tic
        self.calls += 1
        return result


@dataclass
class _Detour:
    """The rest-to-rest ramp along a certified path that finishes a stopped track."""

    start: float
    schedule: RestToRest
    feedforward: Feedforward

    @property
    def end(self) -> float:
        """When the detour ends [s] from the trial's start."""
        return self.start + self.schedule.duration

    def setpoint(self, t: float) -> np.ndarray:
        # The servo holds a setpoint for one control period: aim at the period's middle.
        state = self.schedule.state(t - self.start + 0.5 * CONTROL_DT)
        return self.feedforward.setpoint(*state)


@dataclass
class Track:
    """``track``: certified re-solves toward the moving target, then a certified detour if needed.

    Attributes:
        reason: Why tracking stopped and how the motion finished (``""`` when it tracked to
            the goal).
        stopped_at: When tracking stopped [s] from the trial's start (NaN: it did not).
        path: The detour's :class:`JointPath` after a stop, else ``None``.
    """

    line: TipLine
    solver: BoundSolver
    checker: PathChecker
    ik: IKResult
    goal: np.ndarray
    feedforward: Feedforward
    out_of_range: set[int] = field(default_factory=set)
    moving: bool = True
    reason: str = ""
    stopped_at: float = math.nan
    path: JointPath | None = None
    _detour: _Detour | None = None
    _floor: float = math.nan

    def __post_init__(self) -> None:
        # One floor for every step: PLAN_MARGIN, or half the start's clearance when the arm
        # starts closer than that. A floor taken from each step's own ends would let the arm
        # creep toward an obstacle, halving its room at every period.
        start = self.checker.clearance(self.goal)
        self._floor = min(PLAN_MARGIN, 0.5 * start) if start > 0 else PLAN_MARGIN

    @property
    def duration(self) -> float:
        """When the motion ends [s]: the line's end, or the detour's after a stop."""
        return self._detour.end if self._detour is not None else self.line.duration

    def setpoint(self, t: float, arm: Arm) -> np.ndarray:
        """The setpoints at ``t`` [s]: a certified re-solve, the detour's, or the held ones."""
        if not self.moving:
            return self.goal
        if self._detour is not None:
            self.moving = t < self._detour.end
            return self._detour.setpoint(t) if self.moving else self.goal
        at_goal = t >= self.line.duration  # the last solve is at the goal itself
        point = self.line.at(t)
        ik = self.solver(clip_pose(arm.joint_positions(), self.solver.limits), point)
        angles = joint_angles(ik.joints)
        why = self._refusal(ik, angles)
        if why:
            self._stop(t, point, why, arm)
            return self.setpoint(t, arm) if self.moving else self.goal
        self.ik, self.goal, self.moving = ik, angles, not at_goal
        # ``out_of_range`` stays empty: every step taken is certified within the model's joint
        # limits, which lie within the actuators' ctrlrange (sim.pipeline.limits.model_limits).
        return self.goal

    def setpoints(self, times: np.ndarray, arm: Arm) -> np.ndarray:
        """The held setpoints at each of ``times`` (K, n), once the motion has ended."""
        if self.moving:
            raise RuntimeError("track: setpoints ahead are known only once the target stops")
        return np.tile(self.goal, (len(times), 1))

    def _refusal(self, ik: IKResult, angles: np.ndarray) -> str:
        """Why the step to ``angles`` is not taken (``""``: it is)."""
        jump = np.abs(angles - self.goal)
        k = int(np.argmax(jump))
        if jump[k] > MAX_TRACK_STEP:
            return (
                f"joint {k + 1} would jump {jump[k]:.3g} rad in one period "
                f"(more than {MAX_TRACK_STEP:g})"
            )
        floor = self._floor
        if not self.checker.certify(self.goal, angles, floor):
            detail = ik.info.get("reason", "")
            return (
                f"the step to the solver's pose ({ik.status.value}"
                + (f": {detail}" if detail else "")
                + f") is not certified to keep {floor:.3g} from obstacles, floor and arm"
            )
        return ""

    def _stop(self, t: float, point: np.ndarray, why: str, arm: Arm) -> None:
        """Stop tracking at ``t``: finish along a certified path to the goal's pose, or hold."""
        self.stopped_at = t
        where = f"tracking stopped at t={t:.2f} s, target ({point[0]:.3f}, {point[1]:.3f}): {why}"
        held = self.goal
        final = self.solver(clip_pose(arm.joint_positions(), self.solver.limits), self.line.goal)
        if final.status is not Status.REACHED:
            self.ik, self.moving = final, False
            self.reason = f"{where}; no valid pose at the goal from there"
            self.path = _held(held, "no valid pose at the goal")
            return
        goal = joint_angles(final.joints)
        margin = end_margin(self.checker, held, goal, PLAN_MARGIN)
        path = plan_path(held, goal, self.checker, margin=margin)
        self.path = path
        if path.certified <= 0:
            self.moving = False  # hold the last certified setpoints
            self.reason = f"{where}; no certified path to the goal's pose ({path.reason}): held"
            return
        scale = min(1.0, max(0.25, path.certified / PLAN_MARGIN))
        schedule = RestToRest.along(
            path.waypoints,
            scale * MAX_JOINT_SPEED,
            max_accel=scale**2 * MAX_JOINT_ACCEL,
            min_time=CONTROL_DT,
        )
        self.ik, self.goal = final, goal
        self._detour = _Detour(t, schedule, self.feedforward)
        self.reason = f"{where}; finished along a certified path ({len(path.waypoints)} waypoints)"


def _held(angles: np.ndarray, reason: str) -> JointPath:
    """The uncertified one-point path of a track that held its last setpoints."""
    return JointPath(
        angles[None].copy(), math.nan, False, math.nan, certified=-math.inf, reason=reason
    )
