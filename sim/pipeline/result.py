"""What one reach trial returns: :class:`TrialResult`, plain data that MuJoCo measured."""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from bezier_ik.obstacles import Capsule
from bezier_ik.result import IKResult

from .contacts import Contact

__all__ = ["OUTCOMES", "REACH_TOLERANCE", "TrialResult"]

OUTCOMES = (
    "success",
    "no_valid_pose",
    "out_of_range",
    "no_free_path",
    "collided",
    "not_settled",
    "missed",
)
"""A trial's verdict: success, or the first thing that failed, in this order: the solver found
no valid pose (its status is not REACHED), a setpoint lay outside its actuator's range, the
commanded path could not be certified collision-free (:mod:`sim.pipeline.plan`), MuJoCo saw a
collision, the arm did not settle, or it settled farther than :data:`REACH_TOLERANCE` from the
target."""

REACH_TOLERANCE = 1e-5
"""Largest final reach error of a successful trial, measured in MuJoCo [link units]."""


def _frozen(value: Any) -> np.ndarray:
    array = np.array(value, dtype=float, copy=True)
    array.setflags(write=False)
    return array


@dataclass(frozen=True)
class TrialResult:
    """What MuJoCo says happened in one reach trial. Owns read-only copies of its arrays.

    Attributes:
        name: Label of the trial (for reports and clip file names).
        target: Target in the paper plane (2,) [link units].
        obstacles: Capsule obstacles.
        start: Start pose (m, 2) [link units]; :func:`sim.pipeline.scene.build_scene` of
            ``start``, ``obstacles``, ``link_radius`` and ``target`` rebuilds the trial's scene.
        link_radius: Link capsule radius [link units].
        solver: Solver name.
        motion: ``"interpolate"``, ``"track"`` or ``"step"``.
        ik: IKResult of the final solve.
        setpoints: Final joint-angle setpoints sent to the actuators (m-1,) [rad].
        reach_error: Final |tip - target| in the plane, measured in MuJoCo [link units].
        collided: Whether any contact was deeper than the collision tolerance.
        contacts: Collision events over the whole trial (:class:`sim.pipeline.contacts.Contact`).
        near_misses: Events that came within the near-miss gap without colliding.
        settled: Whether the settling criteria held before the timeout.
        settle_time: Simulated time from the trial's start to the start of the settled hold
            window [s]; NaN if it never settled.
        motion_time: Duration of the commanded motion [s].
        out_of_range: Indices of setpoints outside their actuator's range (MuJoCo clamps them);
            for ``track``, of any setpoint sent during the motion.
        sim_time: Simulated time [s].
        wall_time: Wall-clock time of the whole trial [s].
        cpu_time: CPU time of the trial's process over the same span [s]
            (``time.process_time``): on a shared machine the wall time also counts other
            programs' turns, the CPU time only what the trial cost.
        ik_time: Wall-clock time spent in the solver (all solves) [s].
        ik_solves: Number of solver calls.
        times: Times of the recorded frames (T,) [s].
        qpos: Joint angles of the recorded frames (T, m-1) [rad] (MuJoCo's qpos).
        ik_frames: For ``track``, the IKResult in effect at each recorded frame; else just
            ``(ik,)``.
        path: Joint-space waypoints (k, m-1) of the commanded path [rad] (``interpolate``).
        planned: Whether the straight joint-space ramp collided and a path was searched.
        path_clearance: Smallest clearance sampled along the commanded path, from the solver
            library's geometry [link units] (``nan`` for ``track`` and ``step``).
        path_certified: Clearance every configuration of the commanded path is proven to keep
            (:mod:`sim.pipeline.plan`) [link units]; ``-inf`` when the path is not certified,
            ``nan`` for ``track`` and ``step``.
        plan_checks: Clearance evaluations the path's certificate and search spent.
        plan_time: Wall-clock time of the path's certificate and search [s].
        plan_reason: Why no certified path was found (``""`` when one was).
        tracking_error: Largest distance any point of the arm strayed from where the nearest
            configuration of the commanded path puts it, sampled every control period of the
            motion (:meth:`sim.pipeline.plan.JointPath.nearest`; links are rigid, so it is the
            farthest joint's distance) [link units]. At those samples the executed clearance is
            at least ``path_certified - 2 * tracking_error``. ``nan`` for ``track`` and
            ``step``.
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
    path_certified: float = float("nan")
    plan_checks: int = 0
    plan_time: float = 0.0
    plan_reason: str = ""
    tracking_error: float = float("nan")
    cpu_time: float = float("nan")

    def __post_init__(self) -> None:
        for name in ("target", "start", "setpoints", "times", "qpos", "path"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))

    @property
    def status(self) -> str:
        """The final solve's status, as a string (``"reached"``, ``"blocked"``, ...)."""
        return self.ik.status.value

    @property
    def outcome(self) -> str:
        """The trial's verdict: ``"success"`` or the first failure (see :data:`OUTCOMES`)."""
        if not self.ik.reached:
            return "no_valid_pose"
        if self.out_of_range:
            return "out_of_range"
        if self.path_certified < 0.0:  # NaN (no path: track, step) passes
            return "no_free_path"
        if self.collided:
            return "collided"
        if not self.settled:
            return "not_settled"
        if not self.reach_error <= REACH_TOLERANCE:
            return "missed"
        return "success"

    def __reduce__(self) -> tuple[Any, tuple[dict[str, Any]]]:
        # Through the constructor, so that an unpickled result owns read-only arrays too.
        return _rebuild, ({f.name: getattr(self, f.name) for f in fields(self)},)


def _rebuild(state: dict[str, Any]) -> TrialResult:
    return TrialResult(**state)
