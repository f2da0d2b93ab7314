"""Any IK solver as a gymnasium policy: observation and info in, joint-angle setpoints out."""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from typing import Any

import numpy as np
import numpy.typing as npt

from bezier_ik.chain import link_lengths
from bezier_ik.obstacles import Floor
from bezier_ik.result import IKResult

from ..external import get_solver
from ..pipeline.limits import clip_pose, model_limits
from ..pipeline.motion import MAX_JOINT_ACCEL, RestToRest
from ..pipeline.params import joint_ranges
from ..pipeline.plan import PLAN_MARGIN, JointPath, PathChecker, end_margin, plan_path
from ..pipeline.servo import Feedforward
from ..pipeline.setpoints import joint_angles

__all__ = ["MODES", "SolverPolicy"]

MODES = ("once", "track", "plan")
"""How a :class:`SolverPolicy` acts: solve once and jump there, solve at every step, or solve
once and follow a collision-free joint-space path there."""


class SolverPolicy:
    """Drive :class:`sim.gym.env.PlanarArmReachEnv` with a solver from ``bezier_ik.SOLVERS``.

    ``mode="once"`` solves from the pose the episode starts in (the first call, or whenever the
    target or the obstacles change) and then returns the same setpoints: the servos carry the
    arm there. ``mode="track"`` solves again at every step from the arm's *current* joint
    positions toward the target, the way games and animation use IK, so the setpoints follow
    the arm as it moves. ``mode="plan"`` solves once like ``"once"``, then plans a joint-space
    path to the solution that keeps :data:`sim.pipeline.plan.PLAN_MARGIN` from the obstacles,
    the floor and the arm itself (:func:`sim.pipeline.plan.plan_path`; the straight path when
    that is free) and returns setpoints moving along it, at most ``max_step`` per call and
    coming to rest at each waypoint: how a trial's ``interpolate`` motion reaches poses behind
    obstacles.

    The solver sees what the environment's ``info`` carries: ``chain``, ``target``,
    ``obstacles`` and ``link_radius``, plus the floor (``info["floor_height"]``) as a
    :class:`bezier_ik.Floor` unless ``avoid_floor=False``, and the arm's joint limits as
    ``joint_limits`` (read from the env's model, see ``joint_limits`` below), so that its
    setpoints stay within the actuators' ranges; it starts from ``info["chain"]`` with its
    angles clipped into those limits (the measured pose of a joint held at its end may
    overshoot it by a hair). A target with no pose within the limits gives the solver's
    status (``result.status``, ``result.info["reason"]``), not a clamped setpoint.

    Example::

        policy = SolverPolicy("fabrik")
        obs, info = env.reset(seed=0)
        while True:
            obs, reward, terminated, truncated, info = env.step(policy(obs, info))
            if terminated or truncated:
                break

    Attributes:
        name: Solver name.
        mode: ``"once"``, ``"track"`` or ``"plan"``.
        path: The planned :class:`sim.pipeline.plan.JointPath` (``"plan"`` mode), else ``None``.
        result: The latest :class:`bezier_ik.IKResult`, ``None`` before the first solve.
        solves: Solves since the last :meth:`reset`.
        ik_time: Wall time spent in the solver since the last :meth:`reset` [s].
    """

    def __init__(
        self,
        name: str = "bezier",
        mode: str = "once",
        *,
        avoid_floor: bool = True,
        max_step: float = 0.08,
        env: Any = None,
        joint_limits: Any = "model",
        **solver_options: Any,
    ) -> None:
        """Look the solver up and check the mode.

        Args:
            name: A key of ``bezier_ik.SOLVERS``, or an external solver of
                :data:`sim.external.EXTERNAL` (``"mink"``, ``"ikpy"``).
            mode: ``"once"`` or ``"track"``.
            avoid_floor: Pass the scene's floor to the solver as an obstacle.
            max_step: ``"plan"`` mode: how far the setpoints move along the path per call, in
                the max-norm of joint changes [rad] (0.08 is 4 rad/s at the env's 0.02 s step).
            env: ``"plan"`` mode: the environment the policy drives (wrapped or not). With it
                the setpoints carry the planned motion's dynamics forward
                (:mod:`sim.pipeline.servo`) at the env's step ``dt``, and the path's segments
                accelerate at most :data:`sim.pipeline.motion.MAX_JOINT_ACCEL`, as a trial's
                ``interpolate`` motion does: the servos then stay on the certified path. Without
                it the setpoints step along the path as they are.
            joint_limits: The solver's ``joint_limits`` (one ``(low, high)`` pair per link
                [rad]): ``"model"`` (default) reads them from ``env``'s model
                (:func:`sim.pipeline.limits.model_limits`), or without ``env`` takes the ranges
                every arm model of the harness has (:func:`sim.pipeline.params.joint_ranges`,
                base +-100 deg, the others +-170 deg); ``None`` gives the solver none; pairs of
                your own are passed as they are.
            **solver_options: Passed to the solver at every solve.

        Raises:
            bezier_ik.InvalidOptionError: Unknown solver name (lists the valid ones).
            ImportError: An external solver that is not installed (names the extra).
            ValueError: Unknown mode, ``max_step`` not > 0, or ``joint_limits`` not
                ``"model"``, ``None`` or pairs.
        """
        if mode not in MODES:
            raise ValueError(f"mode: expected one of {', '.join(MODES)}, got {mode!r}")
        if not (isinstance(max_step, int | float) and math.isfinite(max_step) and max_step > 0):
            raise ValueError(f"max_step: expected a number > 0 [rad], got {max_step!r}")
        self.max_step = float(max_step)
        self._feedforward, self._dt = None, 1.0
        self._limits = _limits(joint_limits, env)
        if env is not None:
            unwrapped = getattr(env, "unwrapped", env)
            self._feedforward = Feedforward(unwrapped.model)
            self._dt = float(unwrapped.dt)
        self.path: JointPath | None = None
        self._schedule: RestToRest | None = None
        self._calls = 0
        self._solver = get_solver(name)
        self.name = name
        self.mode = mode
        self.avoid_floor = bool(avoid_floor)
        self.solver_options = dict(solver_options)
        self.result: IKResult | None = None
        self._action: np.ndarray | None = None
        self._key: tuple[Any, ...] | None = None
        self.solves = 0
        self.ik_time = 0.0

    def reset(self) -> None:
        """Forget the plan and the counters: the next call solves again."""
        self.result = None
        self._action = None
        self._key = None
        self.path = None
        self._schedule = None
        self._calls = 0
        self.solves = 0
        self.ik_time = 0.0

    def __call__(self, obs: npt.ArrayLike, info: Mapping[str, Any]) -> np.ndarray:
        """Setpoints for the next step.

        Args:
            obs: The observation (unused: the solver works from ``info``).
            info: The environment's latest info (from ``reset`` or ``step``).

        Returns:
            Joint-angle setpoints (n,) float32 [rad]: within the joint limits given to the
            solver for a pose it says is REACHED; outside the action space only with
            ``joint_limits=None`` or a solver that ignores them (the env then reports
            ``out_of_range``).

        Raises:
            KeyError: ``info`` lacks ``chain`` or ``target``.
        """
        del obs
        obstacles = tuple(info.get("obstacles", ()))
        target = np.asarray(info["target"], dtype=float)
        key = (tuple(target), obstacles)
        if self.mode != "track" and self._action is not None and key == self._key:
            return self._next()
        floor = float(info.get("floor_height", -math.inf))
        scene = obstacles + ((Floor(floor),) if self.avoid_floor and math.isfinite(floor) else ())
        chain = np.asarray(info["chain"], dtype=float)
        limits = self._limits_for(len(chain) - 1)
        options = self.solver_options
        if limits is not None:
            chain = clip_pose(chain, limits)
            options = {**options, "joint_limits": limits.tolist()}
        start = time.perf_counter()
        result = self._solver(
            chain, target, obstacles=scene, link_radius=float(info.get("link_radius", 0.0)),
            **options,
        )  # fmt: skip
        self.ik_time += time.perf_counter() - start
        self.solves += 1
        self.result = result
        self._key = key
        self._action = joint_angles(result.joints).astype(np.float32)
        if self.mode == "plan":
            checker = PathChecker(
                link_lengths(chain),
                chain[0],
                scene,
                float(info.get("link_radius", 0.0)),
                limits=joint_ranges(len(chain) - 1),
            )
            start, goal = joint_angles(chain), self._action.astype(float)
            margin = end_margin(checker, start, goal, PLAN_MARGIN)
            self.path = plan_path(start, goal, checker, margin=margin)
            # Every segment lasts a whole number of steps, peaking at max_step per step.
            dt = self._dt
            accel = MAX_JOINT_ACCEL if self._feedforward is not None else None
            self._schedule = RestToRest.along(
                self.path.waypoints, self.max_step / dt, max_accel=accel, quantum=dt
            )
            self._calls = 0
        return self._next()

    def _limits_for(self, n_links: int) -> np.ndarray | None:
        """The solver's limits for a chain of ``n_links`` links."""
        if isinstance(self._limits, str):
            return joint_ranges(n_links)  # "model" without an env: the harness's arm ranges
        return self._limits

    def _next(self) -> np.ndarray:
        """The next setpoints: along the plan, else the solution's."""
        assert self._action is not None
        if self._schedule is None:
            return self._action.copy()
        self._calls += 1
        if self._feedforward is None:
            return self._schedule.at(self._calls * self._dt).astype(np.float32)
        # The env holds the setpoints for one step: aim at the step's middle, forces included.
        state = self._schedule.state((self._calls - 0.5) * self._dt)
        return self._feedforward.setpoint(*state).astype(np.float32)

    def __repr__(self) -> str:
        options = "".join(f", {k}={v!r}" for k, v in self.solver_options.items())
        return f"SolverPolicy({self.name!r}, mode={self.mode!r}{options})"


def _limits(value: Any, env: Any) -> np.ndarray | str | None:
    """``joint_limits`` of a policy: pairs, ``None``, or ``"model"`` still to be sized."""
    if value is None:
        return None
    if isinstance(value, str):
        if value != "model":
            raise ValueError(
                f"joint_limits: expected 'model', None or (low, high) pairs [rad], got {value!r}"
            )
        return value if env is None else model_limits(getattr(env, "unwrapped", env).model)
    try:
        pairs = np.array(value, dtype=float)
    except (TypeError, ValueError):
        pairs = np.empty(0)
    if pairs.ndim != 2 or pairs.shape[1] != 2:
        raise ValueError(f"joint_limits: expected (low, high) pairs [rad], got {value!r}")
    return pairs
