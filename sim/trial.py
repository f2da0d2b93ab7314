"""Reach trials in MuJoCo: solve, drive the position servos along a motion, measure what happened.

A trial starts the arm at rest at its start pose, solves the IK problem with a solver from
:data:`bezier_ik.SOLVERS`, and drives the actuators along a motion:

- ``"interpolate"`` (default): a quintic (minimum-jerk) ramp along a joint-space path from the
  start angles to the solved setpoints, lasting ``max(MIN_MOVE_TIME, 1.875 * length /
  MAX_JOINT_SPEED)`` so that no joint's peak speed exceeds :data:`MAX_JOINT_SPEED`. The path is
  the straight joint-space line when that keeps :data:`PLAN_MARGIN` from every obstacle, the
  floor and the arm itself; otherwise a collision-free path searched by :func:`sim.plan.plan_path`
  (an IK solver says where to end, not how to get there).
- ``"track"``: the target moves from the start tip to the goal along a straight line (same
  quintic timing, peak speed :data:`TRACK_SPEED`); the solver re-solves every control step,
  warm-started from the arm's current pose as MuJoCo measures it (how games and animation use IK).
- ``"step"``: the setpoints jump to the solution at once (the servos saturate at their force
  limits).

Then it simulates until settled or a timeout. **Settled** means, after the motion has ended,
every joint slower than :data:`SETTLE_JOINT_SPEED` and the tip slower than
:data:`SETTLE_TIP_SPEED`, continuously for :data:`SETTLE_HOLD`; the trial gives up
:data:`SETTLE_TIMEOUT` after the motion ended. Control runs every :data:`CONTROL_DT`; contacts are
followed at every physics step (:mod:`sim.arm`).

The solver sees the floor as an obstacle (``avoid_floor=True``), as the arm in MuJoCo does.

A solver result that is not REACHED (UNREACHABLE, BLOCKED, NOT_CONVERGED) is not an error: the
trial still drives the arm to that pose, and the result records the status.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, fields
from types import MappingProxyType
from typing import Any

import numpy as np
import numpy.typing as npt
from tqdm import tqdm

from bezier_ik.chain import as_joints, as_point, link_lengths
from bezier_ik.obstacles import Capsule, Floor
from bezier_ik.result import IKResult
from bezier_ik.scenes import PAPER_JOINTS
from bezier_ik.solvers import get_solver

from . import _checks
from .arm import Arm, Contact
from .model import (
    LINK_RADIUS,
    as_capsules,
    build_scene,
    floor_height,
    joint_ranges,
    set_obstacles,
    set_target,
)
from .plan import JointPath, PathChecker, end_margin, plan_path
from .report import PAPER_IK_ERROR, PAPER_IK_TIME, write_report
from .setpoints import joint_angles

__all__ = [
    "CONTROL_DT",
    "MAX_JOINT_SPEED",
    "MIN_MOVE_TIME",
    "MOTIONS",
    "PLAN_MARGIN",
    "RECORD_HZ",
    "SETTLE_HOLD",
    "SETTLE_JOINT_SPEED",
    "SETTLE_TIMEOUT",
    "SETTLE_TIP_SPEED",
    "TRACK_SPEED",
    "PAPER_IK_ERROR",
    "PAPER_IK_TIME",
    "TrialResult",
    "run_trial",
    "run_trials",
    "write_report",
]

MOTIONS = ("interpolate", "track", "step")
"""How a trial moves the arm from its start pose to the solution."""
CONTROL_DT = 0.01
"""Control period [s] (100 Hz): setpoints, track re-solves and settle checks run this often."""
RECORD_HZ = 30.0
"""Default rate of the recorded trajectory [Hz]."""
MAX_JOINT_SPEED = 4.0
"""Peak joint speed of the interpolating ramp [rad/s]."""
TRACK_SPEED = 4.0
"""Peak speed of the moving target in ``track`` motion [link units/s]."""
MIN_MOVE_TIME = 0.2
"""Shortest motion [s]."""
SETTLE_JOINT_SPEED = 1e-4
"""Settled: every joint slower than this [rad/s] ..."""
SETTLE_TIP_SPEED = 1e-4
"""... and the tip slower than this [link units/s] ..."""
SETTLE_HOLD = 0.05
"""... for this long without a break [s]."""
SETTLE_TIMEOUT = 5.0
"""Simulated time allowed after the motion ends before a trial counts as not settled [s]."""
PLAN_MARGIN = 0.01
"""Clearance the interpolating path keeps from obstacles, floor and the arm itself [link units]
(the near-miss gap: servo lag while moving stays well below it)."""

SolverArg = str | Callable[..., IKResult]

_QUINTIC_PEAK = 1.875
"""Peak slope of the minimum-jerk profile :func:`_smooth` (at s = 1/2): a ramp over a distance
``d`` in time ``T`` peaks at ``1.875 d / T``."""


def _frozen(value: Any, dtype: type = float) -> np.ndarray:
    array = np.array(value, dtype=dtype, copy=True)
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class TrialResult:
    """What MuJoCo says happened in one reach trial. Owns read-only copies of its arrays.

    Attributes:
        name: Label of the trial (for reports and clip file names).
        target: Target in the paper plane (2,) [link units].
        obstacles: Capsule obstacles.
        start: Start pose (m, 2) [link units]; :func:`sim.model.build_scene` of ``start``,
            ``obstacles``, ``link_radius`` and ``target`` rebuilds the trial's scene.
        link_radius: Link capsule radius [link units].
        solver: Solver name.
        motion: ``"interpolate"``, ``"track"`` or ``"step"``.
        ik: IKResult of the final solve.
        setpoints: Final joint-angle setpoints sent to the actuators (m-1,) [rad].
        reach_error: Final |tip - target| in the plane, measured in MuJoCo [link units].
        collided: Whether any contact was deeper than the collision tolerance.
        contacts: Collision events over the whole trial (:class:`sim.arm.Contact`).
        near_misses: Events that came within the near-miss gap without colliding.
        settled: Whether the settling criteria held before the timeout.
        settle_time: Simulated time from the trial's start to the start of the settled hold
            window [s]; NaN if it never settled.
        motion_time: Duration of the commanded motion [s].
        out_of_range: Indices of setpoints outside their actuator's range (MuJoCo clamps them);
            for ``track``, of any setpoint sent during the motion.
        sim_time: Simulated time [s].
        wall_time: Wall-clock time of the whole trial [s].
        ik_time: Wall-clock time spent in the solver (all solves) [s].
        ik_solves: Number of solver calls.
        times: Times of the recorded frames (T,) [s].
        qpos: Joint angles of the recorded frames (T, m-1) [rad] (MuJoCo's qpos).
        ik_frames: For ``track``, the IKResult in effect at each recorded frame; else just
            ``(ik,)``.
        path: Joint-space waypoints (k, m-1) of the commanded path [rad] (``interpolate``).
        planned: Whether the straight joint-space ramp collided and a path was searched.
        path_clearance: Smallest clearance along the commanded path, from the solver
            library's geometry [link units] (``nan`` for ``track`` and ``step``).
    """

    name: str
    target: np.ndarray
    obstacles: tuple[Capsule, ...]
    start: np.ndarray
    link_radius: float
    solver: str
    motion: str
    ik: IKResult
    setpoints: np.ndarray
    reach_error: float
    collided: bool
    contacts: tuple[Contact, ...]
    near_misses: tuple[Contact, ...]
    settled: bool
    settle_time: float
    motion_time: float
    out_of_range: tuple[int, ...]
    sim_time: float
    wall_time: float
    ik_time: float
    ik_solves: int
    times: np.ndarray
    qpos: np.ndarray
    ik_frames: tuple[IKResult, ...] = field(default=())
    path: np.ndarray = field(default_factory=lambda: np.empty((0, 0)))
    planned: bool = False
    path_clearance: float = float("nan")

    def __post_init__(self) -> None:
        for name in ("target", "start", "setpoints", "times", "qpos", "path"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))

    @property
    def status(self) -> str:
        """The final solve's status, as a string (``"reached"``, ``"blocked"``, ...)."""
        return self.ik.status.value

    def __reduce__(self) -> tuple[Any, tuple[dict[str, Any]]]:
        # IKResult keeps its info in a read-only mapping proxy, which pickle refuses; pack
        # the results as plain data so that trials cross process boundaries.
        state = {f.name: getattr(self, f.name) for f in fields(self)}
        state["ik"] = _pack_ik(self.ik)
        state["ik_frames"] = tuple(_pack_ik(r) for r in self.ik_frames)
        return _unpack_trial, (state,)


def _plain(value: Any) -> Any:
    if isinstance(value, Mapping | MappingProxyType):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, tuple):
        return tuple(_plain(v) for v in value)
    if isinstance(value, list):
        return [_plain(v) for v in value]
    return value


def _pack_ik(result: IKResult) -> dict[str, Any]:
    return {f.name: _plain(getattr(result, f.name)) for f in fields(result)}


def _unpack_trial(state: dict[str, Any]) -> TrialResult:
    state = dict(state)
    state["ik"] = IKResult(**state["ik"])
    state["ik_frames"] = tuple(IKResult(**r) for r in state["ik_frames"])
    return TrialResult(**state)


# Compiled scenes, per chain and link radius, reused across trials in one process: building a
# scene costs about as much as simulating a short trial.
_ARMS: dict[tuple[Any, ...], Arm] = {}
_MAX_CACHED = 16


def _arm_for(chain: np.ndarray, link_radius: float, n_obstacles: int) -> Arm:
    slots = max(4, 4 * math.ceil(n_obstacles / 4))
    key = (
        tuple(np.round(chain[0], 12)),
        tuple(np.round(link_lengths(chain), 12)),
        float(link_radius),
        slots,
    )
    arm = _ARMS.get(key)
    if arm is None:
        if len(_ARMS) >= _MAX_CACHED:
            _ARMS.pop(next(iter(_ARMS)))
        arm = Arm(build_scene(chain, link_radius=link_radius, obstacle_slots=slots))
        _ARMS[key] = arm
    return arm


def _smooth(s: float) -> float:
    """Quintic minimum-jerk profile on [0, 1]."""
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


def _resolve_solver(solver: SolverArg) -> tuple[str, Callable[..., IKResult]]:
    if callable(solver):
        return getattr(solver, "__name__", type(solver).__name__), solver
    if not isinstance(solver, str):
        raise TypeError(f"solver: expected a solver name or callable, got {solver!r}")
    return solver, get_solver(solver)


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
        **options: Passed to the solver unchanged (for example ``tol``).

    Returns:
        The :class:`TrialResult`.

    Raises:
        TypeError: A rate, timeout or radius that is not a number.
        ValueError: Bad target, chain, obstacles, motion, rates, or solver options (solver
            errors are ``bezier_ik.BezierIKError``, a ``ValueError``).
        RuntimeError: MuJoCo raised a warning (the simulation went unstable).
    """
    wall0 = time.perf_counter()
    goal_point = as_point(target)
    chain = as_joints(PAPER_JOINTS if joints is None else joints)
    items = as_capsules(obstacles)
    if motion not in MOTIONS:
        raise ValueError(f"motion: expected one of {', '.join(MOTIONS)}, got {motion!r}")
    record_hz = _checks.number("record_hz", record_hz, low=0.0, open_low=True)
    timeout = _checks.number("timeout", timeout, low=0.0, open_low=True)
    radius = _checks.number("link_radius", link_radius, low=0.0, open_low=True)
    solver_name, solve = _resolve_solver(solver)

    arm = _arm_for(chain, radius, len(items))
    set_obstacles(arm.model, items)
    start_angles = joint_angles(chain)
    arm.reset(start_angles)
    set_target(arm.model, arm.data, goal_point)
    t0 = arm.time

    ik_time = 0.0
    solves = 0
    scene = (*items, Floor(floor_height(radius)))  # the arm in MuJoCo always has the floor
    seen = scene if avoid_floor else items

    def timed_solve(pose: np.ndarray, point: np.ndarray) -> IKResult:
        nonlocal ik_time, solves
        tic = time.perf_counter()
        result = solve(pose, point, obstacles=seen, link_radius=radius, **options)
        ik_time += time.perf_counter() - tic
        solves += 1
        return result

    start_tip = chain[-1].copy()
    path: JointPath | None = None
    if motion == "track":
        distance = float(np.hypot(*(goal_point - start_tip)))
        duration = max(MIN_MOVE_TIME, _QUINTIC_PEAK * distance / TRACK_SPEED)
        ik = timed_solve(chain, start_tip)  # the moving target starts at the tip
        goal = joint_angles(ik.joints)
    else:
        ik = timed_solve(chain, goal_point)
        goal = joint_angles(ik.joints)
        if motion == "step":
            duration = 0.0
        else:
            checker = PathChecker(
                link_lengths(chain), chain[0], scene, radius, limits=joint_ranges(len(start_angles))
            )
            if plan:
                margin = end_margin(checker, start_angles, goal, PLAN_MARGIN)
                path = plan_path(start_angles, goal, checker, margin=margin)
            else:
                clear = checker.segment(start_angles, goal, -math.inf)
                path = JointPath(np.array([start_angles, goal]), clear, False, clear)
            # Rest to rest on every segment: the servos lag a moving setpoint (by about
            # 2 zeta / omega times its speed), and at a waypoint a lagging arm would cut the
            # corner, off the checked path.
            seg_lengths = np.diff(path.knots)
            seg_times = np.maximum(
                _QUINTIC_PEAK * seg_lengths / MAX_JOINT_SPEED, MIN_MOVE_TIME / len(seg_lengths)
            )
            seg_starts = np.concatenate([[0.0], np.cumsum(seg_times)])
            duration = float(seg_starts[-1])
    out_of_range = set(arm.out_of_range(goal))

    steps = max(1, round(CONTROL_DT / arm.model.opt.timestep))
    control_dt = steps * arm.model.opt.timestep
    record_dt = 1.0 / record_hz
    times, frames, ik_frames = [0.0], [arm.qpos], [ik]
    next_record = record_dt
    hold_start: float | None = None
    settled = False
    tip_before = arm.tip()
    tracking = motion == "track"

    while True:
        t = arm.time - t0
        if motion == "interpolate":
            k = min(int(np.searchsorted(seg_starts, t, side="right")) - 1, len(seg_times) - 1)
            s = _smooth((t - seg_starts[k]) / seg_times[k])
            ctrl = path.waypoints[k] + s * (path.waypoints[k + 1] - path.waypoints[k])
        elif tracking:
            if t < duration:
                point = start_tip + _smooth(t / duration) * (goal_point - start_tip)
            else:
                point, tracking = goal_point, False
            ik = timed_solve(arm.joint_positions(), point)
            goal = joint_angles(ik.joints)
            out_of_range.update(arm.out_of_range(goal))
            ctrl = goal
        else:
            ctrl = goal
        arm.set_setpoints(ctrl)
        arm.step(steps)
        t = arm.time - t0
        if t + 1e-9 >= next_record:
            times.append(t)
            frames.append(arm.qpos)
            ik_frames.append(ik)
            next_record += record_dt
        tip_now = arm.tip()
        if t >= duration and not tracking:
            slow = (
                float(np.abs(arm.data.qvel).max()) < SETTLE_JOINT_SPEED
                and float(np.hypot(*(tip_now - tip_before))) / control_dt < SETTLE_TIP_SPEED
            )
            if not slow:
                hold_start = None
            elif hold_start is None:
                hold_start = t
            elif t - hold_start >= SETTLE_HOLD - 1e-9:
                settled = True
                break
            if t - duration >= timeout:
                break
        tip_before = tip_now

    if times[-1] < arm.time - t0 - 1e-9:
        times.append(arm.time - t0)
        frames.append(arm.qpos)
        ik_frames.append(ik)
    reach_error = float(np.hypot(*(arm.tip() - goal_point)))
    contacts = arm.contacts()
    return TrialResult(
        name=name,
        target=goal_point,
        obstacles=tuple(items),
        start=chain,
        link_radius=radius,
        solver=solver_name,
        motion=motion,
        ik=ik,
        setpoints=goal,
        reach_error=reach_error,
        collided=bool(contacts),
        contacts=contacts,
        near_misses=arm.near_misses(),
        settled=settled,
        settle_time=hold_start if settled and hold_start is not None else float("nan"),
        motion_time=duration,
        out_of_range=tuple(sorted(out_of_range)),
        sim_time=arm.time - t0,
        wall_time=time.perf_counter() - wall0,
        ik_time=ik_time,
        ik_solves=solves,
        times=np.array(times),
        qpos=np.array(frames),
        ik_frames=tuple(ik_frames) if motion == "track" else (ik,),
        path=path.waypoints if path is not None else np.empty((0, len(start_angles))),
        planned=path.planned if path is not None else False,
        path_clearance=path.clearance if path is not None else float("nan"),
    )


def _run_spec(spec: Mapping[str, Any]) -> TrialResult:
    options = dict(spec)
    target = options.pop("target")
    return run_trial(target, **options)


def run_trials(
    specs: Sequence[Mapping[str, Any]],
    *,
    processes: int | None = None,
    progress: bool = True,
) -> list[TrialResult]:
    """Run many trials, across processes, with a progress bar.

    Args:
        specs: One mapping per trial: ``target`` plus any keyword of :func:`run_trial`
            (solver names, not callables, when ``processes`` > 1: they cross processes).
        processes: Worker processes ("spawn" context); default: one per CPU, at most one per
            trial. 1 runs in this process.
        progress: Show a tqdm progress bar on stderr.

    Returns:
        The results, in the order of ``specs``.

    Raises:
        ValueError: A spec without ``target``, or ``processes`` < 1.
    """
    items = [dict(spec) for spec in specs]
    for k, spec in enumerate(items):
        if "target" not in spec:
            raise ValueError(f"specs[{k}]: expected a mapping with a 'target', got {spec!r}")
    if processes is not None and (isinstance(processes, bool) or processes < 1):
        raise ValueError(f"processes: expected an integer >= 1, got {processes!r}")
    workers = min(len(items), processes or os.cpu_count() or 1)
    bar = tqdm(total=len(items), desc="trials", unit="trial", disable=not progress)
    try:
        if workers <= 1:
            results = []
            for spec in items:
                results.append(_run_spec(spec))
                bar.update()
            return results
        # "spawn": a forked child would inherit MuJoCo and OpenGL state from the parent.
        context = multiprocessing.get_context("spawn")
        with context.Pool(workers) as pool:
            results = []
            chunk = max(1, len(items) // (4 * workers))
            for result in pool.imap(_run_spec, items, chunksize=chunk):
                results.append(result)
                bar.update()
            return results
    finally:
        bar.close()
