"""Reach trials in MuJoCo: solve, schedule a motion, simulate, record what happened.

A trial starts the arm at rest at its start pose, solves the IK problem with a solver from
:data:`bezier_ik.SOLVERS`, and drives the actuators along a motion (:mod:`sim.pipeline.motion`):

- ``"interpolate"`` (default): a rest-to-rest quintic ramp along a joint-space path from the
  start angles to the solved setpoints, no joint faster than :data:`MAX_JOINT_SPEED`, the whole
  motion at least :data:`MIN_MOVE_TIME`. The path is the straight joint-space line when that
  keeps :data:`sim.pipeline.plan.PLAN_MARGIN` from every obstacle, the floor and the arm itself;
  otherwise a collision-free path searched by :func:`sim.pipeline.plan.plan_path` (an IK solver
  says where to end, not how to get there).
- ``"track"``: the target moves from the start tip to the goal along a straight line (quintic
  timing, peak speed :data:`TRACK_SPEED`); the solver re-solves every control step,
  warm-started from the arm's current pose as MuJoCo measures it (how games and animation use
  IK). A step is taken only when it is small and its swept segment is certified clear; the
  first that is not stops tracking, and the arm finishes on a certified path to the goal's pose
  (:mod:`sim.pipeline.track`; the stop's time and reason in ``plan_reason``).
- ``"step"``: the setpoints jump to the solution at once (the servos saturate at their force
  limits).

Then it simulates until settled or a timeout. **Settled** means, after the motion has ended,
every joint slower than :data:`SETTLE_JOINT_SPEED` and the tip slower than
:data:`SETTLE_TIP_SPEED`, continuously for :data:`SETTLE_HOLD`; the trial gives up
:data:`SETTLE_TIMEOUT` after the motion ended. Control runs every :data:`CONTROL_DT`; contacts are
followed at every physics step (:mod:`sim.pipeline.contacts`).

The solver sees the floor as an obstacle (``avoid_floor=True``), as the arm in MuJoCo does, and
the arm model's joint ranges as ``joint_limits`` (:mod:`sim.pipeline.limits`), so that its pose
needs no setpoint the actuators would clamp. A solver result that is not REACHED (UNREACHABLE,
BLOCKED, NOT_CONVERGED, or no pose within the limits) is not an error: the trial still drives
the arm to that pose, and the result records the status and the solver's reason (outcome
``no_valid_pose``).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from bezier_ik.chain import as_joints, as_point, link_lengths
from bezier_ik.obstacles import Capsule, Floor, Obstacle
from bezier_ik.result import IKResult
from bezier_ik.scenes import PAPER_JOINTS
from bezier_ik.solvers import get_solver

from .. import _checks
from .arm import Arm
from .arms import arm_for, start_angles_of
from .index import as_capsules, set_obstacles, set_target
from .loop import (
    CONTROL_DT,
    SETTLE_HOLD,
    SETTLE_JOINT_SPEED,
    SETTLE_TIMEOUT,
    SETTLE_TIP_SPEED,
    STEP_LOOKAHEAD,
    Motion,
    simulate,
)
from .motion import MAX_JOINT_ACCEL, RestToRest, TipLine
from .params import LINK_RADIUS, floor_height
from .plan import PLAN_MARGIN, JointPath, PathChecker, end_margin, plan_path
from .result import TrialResult
from .servo import Feedforward
from .setpoints import joint_angles
from .track import MAX_JOINT_SPEED, BoundSolver, Track

__all__ = [
    "CONTROL_DT",
    "MAX_JOINT_SPEED",
    "MIN_MOVE_TIME",
    "MOTIONS",
    "RECORD_HZ",
    "SETTLE_HOLD",
    "SETTLE_JOINT_SPEED",
    "SETTLE_TIMEOUT",
    "SETTLE_TIP_SPEED",
    "TRACK_SPEED",
    "arm_for",
    "run_trial",
]

MOTIONS = ("interpolate", "track", "step")
"""How a trial moves the arm from its start pose to the solution."""
RECORD_HZ = 30.0
"""Default rate of the recorded trajectory [Hz]."""
TRACK_SPEED = 4.0
"""Peak speed of the moving target in ``track`` motion [link units/s]."""
MIN_MOVE_TIME = 0.2
"""Shortest motion [s]."""

SolverArg = str | Callable[..., IKResult]

def _resolve_solver(solver: SolverArg) -> tuple[str, Callable[..., IKResult]]:
    if callable(solver):
        return getattr(solver, "__name__", type(solver).__name__), solver
    if not isinstance(solver, str):
        raise TypeError(f"solver: expected a solver name or callable, got {solver!r}")
    return solver, get_solver(solver)


@dataclass
class _Hold:
    """``step``: the solution's setpoints at once (and the end of every other motion)."""

    goal: np.ndarray
    ik: IKResult
    duration: float = 0.0
    out_of_range: set[int] = field(default_factory=set)
    moving: bool = False
    lookahead: float = STEP_LOOKAHEAD  # the arm moves after the motion "ends"

    def setpoint(self, t: float, arm: Arm) -> np.ndarray:
        return self.goal

    def setpoints(self, times: np.ndarray, arm: Arm) -> np.ndarray:
        return np.tile(self.goal, (len(times), 1))


@dataclass
class _Interpolate:
    """``interpolate``: a rest-to-rest ramp along a certified joint-space path.

    The setpoints carry the motion's dynamics forward (:mod:`sim.pipeline.servo`), and every
    control period measures how far the arm strays from the certified path.
    """

    schedule: RestToRest
    path: JointPath
    ik: IKResult
    feedforward: Feedforward
    checker: PathChecker
    out_of_range: set[int] = field(default_factory=set)
    moving: bool = False
    tracking_error: float = 0.0

    @property
    def duration(self) -> float:
        return self.schedule.duration

    def setpoint(self, t: float, arm: Arm) -> np.ndarray:
        self.observe(np.array([t]), arm.qpos[None])
        return self.setpoints(np.array([t]), arm)[0]

    def setpoints(self, times: np.ndarray, arm: Arm) -> np.ndarray:
        # The servo holds a setpoint for one control period: aim at the period's middle.
        state = self.schedule.state_many(np.asarray(times) + 0.5 * CONTROL_DT)
        return self.feedforward.setpoints(*state)

    def observe(self, times: np.ndarray, qpos: np.ndarray) -> None:
        """Measure how far the executed angles (K, n) at ``times`` strayed from the path.

        Links are rigid segments, so no point of the arm is farther from its place at the
        nearest path configuration than the farthest joint is.
        """
        if not len(times) or times[0] > self.duration:
            return
        here = qpos[times <= self.duration]
        there = self.path.nearest(here, self.checker.reach)
        joints = self.checker.positions(np.stack([here, there]))  # one call for both
        gap = joints[0] - joints[1]
        strayed = float(np.hypot(gap[..., 0], gap[..., 1]).max())
        self.tracking_error = max(self.tracking_error, strayed)


def _schedule(
    arm: Arm,
    motion: str,
    solver: BoundSolver,
    chain: np.ndarray,
    start_angles: np.ndarray,
    goal_point: np.ndarray,
    scene: tuple[Obstacle, ...],
    plan: bool,
) -> tuple[Motion, np.ndarray]:
    """Solve, then turn the solution into the motion that drives the arm there.

    ``start_angles`` are ``chain``'s (:func:`sim.pipeline.setpoints.joint_angles`), computed
    once per trial.

    Returns:
        The motion, and the angles of its first solution [rad] (computed once: each
        :func:`sim.pipeline.setpoints.joint_angles` validates the chain again, ~40 us).
    """
    # Paths keep within the model's ranges whatever limits the solver was given.
    checker = PathChecker(
        link_lengths(chain), chain[0], scene, solver.link_radius, limits=arm.joint_limits
    )
    if motion == "track":
        ik = solver(chain, chain[-1].copy())  # the moving target starts at the tip
        line = TipLine.at_speed(chain[-1], goal_point, TRACK_SPEED, MIN_MOVE_TIME)
        first = joint_angles(ik.joints)
        return Track(line, solver, checker, ik, start_angles, arm.feedforward), first
    ik = solver(chain, goal_point)
    goal = joint_angles(ik.joints)
    if motion == "step":
        return _Hold(goal, ik), goal
    margin = end_margin(checker, start_angles, goal, PLAN_MARGIN)
    if plan:
        path = plan_path(start_angles, goal, checker, margin=margin)
    else:
        clear = checker.sampled(start_angles, goal)
        certified = margin if checker.certify(start_angles, goal, margin) else -math.inf
        waypoints = np.array([start_angles, goal])
        path = JointPath(waypoints, clear, False, clear, certified=certified, checks=checker.checks)
    # The servos stray up to ~0.005 from the path at full speed (less at rest, and in
    # proportion to speed and acceleration): a path certified with less room than the margin
    # is driven slower, down to a quarter of full speed.
    scale = min(1.0, max(0.25, path.certified / PLAN_MARGIN)) if path.certified > 0 else 1.0
    schedule = RestToRest.along(
        path.waypoints,
        scale * MAX_JOINT_SPEED,
        max_accel=scale**2 * MAX_JOINT_ACCEL,
        min_time=MIN_MOVE_TIME,
    )
    return _Interpolate(schedule, path, ik, arm.feedforward, checker), goal


def _solver_limits(value: Any, named: bool, arm: Arm) -> np.ndarray | None:
    """The ``joint_limits`` a trial gives its solver (see :func:`run_trial`)."""
    if isinstance(value, str):
        if value not in ("auto", "model"):
            raise ValueError(
                "joint_limits: expected 'auto', 'model', None or one (low, high) pair per link "
                f"[rad], got {value!r}"
            )
        return arm.joint_limits if value == "model" or named else None
    if value is None:
        return None
    try:
        pairs = np.array(value, dtype=float)
    except (TypeError, ValueError):
        pairs = np.empty(0)
    if pairs.ndim != 2 or pairs.shape[1] != 2:
        raise ValueError(
            f"joint_limits: expected one (low, high) pair per link [rad], got {value!r}"
        )
    return pairs  # the solver checks the count, the order and NaN


def run_trial(
    target: npt.ArrayLike,
    *,
    joints: npt.ArrayLike | None = None,
    obstacles: Sequence[Capsule] = (),
    solver: SolverArg = "bezier",
    motion: str = "interpolate",
    link_radius: float = LINK_RADIUS,
    record_hz: float = RECORD_HZ,
    timeout: float = SETTLE_TIMEOUT,
    name: str = "",
    avoid_floor: bool = True,
    plan: bool = True,
    joint_limits: Any = "auto",
    **options: Any,
) -> TrialResult:
    """Solve one reach problem and check the solution in MuJoCo.

    Args:
        target: Target (2,) in the paper plane [link units].
        joints: Start pose (m, 2) [link units]; default the paper's arm straight up. The arm
            starts at rest at this pose.
        obstacles: Capsule obstacles (given to the solver and placed in the scene).
        solver: Name in :data:`bezier_ik.SOLVERS`, or a callable with the solver signature.
        motion: One of :data:`MOTIONS`.
        link_radius: Link capsule radius, for the solver's clearance and MuJoCo [link units].
        record_hz: Rate of the recorded trajectory [Hz], > 0.
        timeout: Simulated time allowed after the motion to settle [s], > 0.
        name: Label for reports and clips.
        avoid_floor: Give the solver the floor as an obstacle.
        plan: For ``interpolate``, search a collision-free path when the straight ramp
            collides (else always ramp straight).
        joint_limits: The solver's ``joint_limits`` (one ``(low, high)`` pair per link [rad],
            on :func:`sim.joint_angles`): ``"model"`` reads them from the arm's MuJoCo model
            (:func:`sim.pipeline.limits.model_limits`: each hinge's range within its actuator's
            ``ctrlrange``), so that no pose the solver proposes needs a setpoint the servos
            would clamp; ``None`` gives the solver none (setpoints out of range are then
            recorded in ``out_of_range``); pairs of your own are passed as they are.
            ``"auto"`` (default): ``"model"`` for a solver named from
            :data:`bezier_ik.SOLVERS`, ``None`` for a callable (which may not take them).
            A target with no pose within the limits ends as the solver says (its status and
            ``info["reason"]``; the trial's outcome ``no_valid_pose``), never clamped.
        **options: Passed to the solver unchanged (for example ``tol``).

    Returns:
        The :class:`TrialResult`.

    Raises:
        TypeError: A rate, timeout or radius that is not a number.
        ValueError: Bad target, chain, obstacles, motion, rates, ``joint_limits``, or solver
            options (solver errors are ``bezier_ik.BezierIKError``, a ``ValueError``), or a
            start pose outside the limits given to the solver.
        RuntimeError: MuJoCo raised a warning (the simulation went unstable).
    """
    wall0, cpu0 = time.perf_counter(), time.process_time()
    goal_point = as_point(target)
    chain = as_joints(PAPER_JOINTS if joints is None else joints)
    items = as_capsules(obstacles)
    if motion not in MOTIONS:
        raise ValueError(f"motion: expected one of {', '.join(MOTIONS)}, got {motion!r}")
    record_hz = _checks.number("record_hz", record_hz, low=0.0, open_low=True)
    timeout = _checks.number("timeout", timeout, low=0.0, open_low=True)
    radius = _checks.number("link_radius", link_radius, low=0.0, open_low=True)
    solver_name, solve = _resolve_solver(solver)

    arm = arm_for(chain, radius, len(items))
    set_obstacles(arm.model, items, arm.index)
    start_angles = start_angles_of(chain)
    arm.reset(start_angles)
    set_target(arm.model, arm.data, goal_point, arm.index)
    scene = (*items, Floor(floor_height(radius)))  # the arm in MuJoCo always has the floor
    limits = _solver_limits(joint_limits, isinstance(solver, str), arm)
    bound = BoundSolver(
        solver_name, solve, scene if avoid_floor else items, radius, options, limits
    )
    tic = time.perf_counter()
    moving, first = _schedule(arm, motion, bound, chain, start_angles, goal_point, scene, plan)
    plan_time = time.perf_counter() - tic - bound.seconds
    first_ik = moving.ik  # track replaces it as it re-solves
    out_of_range = set(arm.out_of_range(first))
    rec = simulate(arm, moving, record_hz, timeout)
    out_of_range |= moving.out_of_range
    path = moving.path if isinstance(moving, _Interpolate | Track) else None
    reason = moving.reason if isinstance(moving, Track) else path.reason if path else ""
    contacts = arm.contacts()
    return TrialResult(
        name=name,
        target=goal_point,
        obstacles=items,
        start=chain,
        link_radius=radius,
        solver=solver_name,
        motion=motion,
        ik=moving.ik,
        setpoints=first if moving.ik is first_ik else joint_angles(moving.ik.joints),
        reach_error=float(np.hypot(*(arm.tip() - goal_point))),
        collided=bool(contacts),
        contacts=contacts,
        near_misses=arm.near_misses(),
        settled=rec.settled,
        settle_time=rec.settle_time,
        motion_time=moving.duration,
        out_of_range=tuple(sorted(out_of_range)),
        sim_time=rec.times[-1],
        wall_time=time.perf_counter() - wall0,
        ik_time=bound.seconds,
        ik_solves=bound.calls,
        times=rec.times,  # TrialResult makes its own arrays
        qpos=rec.frames,
        ik_frames=tuple(rec.iks) if motion == "track" else (moving.ik,),
        path=path.waypoints if path is not None else np.empty((0, len(chain) - 1)),
        planned=path.planned if path is not None else False,
        path_clearance=path.clearance if path is not None else math.nan,
        path_certified=path.certified if path is not None else math.nan,
        plan_checks=path.checks if path is not None else 0,
        plan_time=plan_time,
        plan_reason=reason,
        tracking_error=moving.tracking_error if isinstance(moving, _Interpolate) else math.nan,
        cpu_time=time.process_time() - cpu0,
    )
