"""mink's differential IK on the arm's MJCF, behind the project's solver signature.

What a MuJoCo user would pick: a :class:`mink.FrameTask` on the tip site ``tip`` with position
cost 1 and orientation cost 0 (the planar chain has no orientation to hold; the error is mink's
SE(3) log, whose translation part vanishes exactly when the tip is on the target), a
:class:`mink.ConfigurationLimit` from the model's joint ranges, and one QP per step
(:func:`mink.solve_ik`), integrated with ``dt = 1`` (the QP's unknown is the joint change
itself; no velocity limit is set, so ``dt`` only scales it back and forth). The new angles are
clipped into the ranges: the QP meets its constraints only to the backend's tolerance (1e-6
for daqp), which left 3 of 200 random targets up to 9e-7 rad past a range (``lm_damping=0``),
and a range of a single angle (a fixed joint) would never hold. The loop stops when
the tip is within ``tol``, after ``max_iter`` steps, or when a step changes no joint by more
than :data:`STALL_ANGLE` (a fixed point: a joint range or full stretch holds the tip).

Settings, measured on the paper's arm from its straight start pose, joint ranges on, 500 steps:

- ``lm_damping=1`` on the tip task (the value mink's examples use): its Levenberg-Marquardt
  term scales with the squared error, so it damps far from the target and vanishes on it.
  With mink's default 0 the steps near singular poses are wild: 179 of 200 random targets
  (90 %) reached, median 0.7 ms, p95 38 ms (the issue measured 93 %, 1.5 ms, 77 ms); with 1,
  200 of 200 in a median of 10 steps, 1.0 ms, p95 5.3 ms. The price: toward a target beyond
  reach the damping stays large and the arm crawls to full stretch (within 0.01 of it after
  500 steps, median).
- QP backend ``daqp`` (qpsolvers' dual active-set solver, the one mink itself depends on).
  100 random targets, ``lm_damping=0``: daqp 92 % reached, median 0.4-0.6 ms; quadprog 93 %,
  0.45 ms; proxqp 91 %, 0.75 ms; OSQP 90 %, 12 ms; Clarabel 72 %, 9.4 ms (their first-order
  and interior-point tolerances are looser than 1e-6 steps need). daqp is as good as the best
  and needs no further package.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable
from typing import Any

import mink
import numpy as np
import numpy.typing as npt
import qpsolvers

from bezier_ik.errors import InvalidOptionError
from bezier_ik.problem import BASELINE_TOL, make_problem, option, tolerance, unknown_options
from bezier_ik.result import IKResult

from ..pipeline.params import to_world
from .common import ChainKey, Limits, arm_model, as_limits, chain_key, start_angles, verdict

__all__ = ["MAX_ITER", "QP_SOLVER", "STALL_ANGLE", "mink_solve"]

MAX_ITER = 500
"""Default step budget (QP solves) of one call."""
QP_SOLVER = "daqp"
"""Default QP backend (see the module docstring for how it was chosen)."""
STALL_ANGLE = 1e-12
"""A step whose largest joint change is below this [rad] ends the loop: nothing moves."""
_OPTIONS = ("joint_limits", "lm_damping", "max_iter", "qp_solver", "tol")


@functools.lru_cache(maxsize=32)
def _setup(key: ChainKey, limits: Limits) -> tuple[mink.Configuration, mink.FrameTask, list, int]:
    """The mink configuration, tip task and limits of one chain (kept: building costs ~1 ms)."""
    model = arm_model(key, limits)
    configuration = mink.Configuration(model)
    task = mink.FrameTask("tip", "site", position_cost=1.0, orientation_cost=0.0)
    return configuration, task, [mink.ConfigurationLimit(model)], model.site("tip").id


def _backend(name: Any) -> str:
    installed = list(qpsolvers.available_solvers)
    if name not in installed:
        raise InvalidOptionError(
            f"mink: qp_solver expected an installed qpsolvers backend "
            f"({', '.join(installed) or 'none'}), got {name!r}",
            "qp_solver",
            name,
            installed,
        )
    return str(name)


def mink_solve(
    joints: npt.ArrayLike,
    target: npt.ArrayLike,
    *,
    obstacles: Iterable[object] | None = (),
    link_radius: float = 0.0,
    tol: float | None = None,
    max_iter: int = MAX_ITER,
    joint_limits: Any = "model",
    lm_damping: float = 1.0,
    qp_solver: str = QP_SOLVER,
    **options: Any,
) -> IKResult:
    """Solve with mink from ``joints`` toward ``target`` (see the module docstring).

    Not thread-safe: one mink configuration (MuJoCo data) is kept per chain.

    Args:
        joints: Start pose (m, 2) [link units]; row 0 is the fixed base.
        target: Target (2,) [link units].
        obstacles: Capsules/floor; mink does not see them, the result measures them (a
            reaching pose that collides is ``BLOCKED``).
        link_radius: Radius of the link capsules for the clearance [link units].
        tol: Tip-to-target tolerance [link units]; default 2e-7 times the chain's length
            (1e-6 on the paper's arm), as the library's baselines.
        max_iter: Most QP steps.
        joint_limits: ``"model"`` (the MJCF's ranges), ``None`` or one ``(low, high)`` pair per
            link [rad] (:mod:`sim.external.common`).
        lm_damping: The tip task's Levenberg-Marquardt damping (unitless, >= 0).
        qp_solver: qpsolvers backend name.
        **options: None other; unknown names raise.

    Returns:
        The result; ``iterations`` counts QP steps; ``info`` has ``stalled`` (the steps stopped
        moving before ``tol`` was met), ``qp_solver``, ``start_clipped``, ``within_limits`` and,
        when the QP failed, ``qp_failed``.

    Raises:
        BezierIKError: Bad joints, target, obstacles or options (an unknown QP backend lists
            the installed ones).
        ImportError: mink is not installed (extra ``baselines``).
    """
    name = "mink"
    unknown_options(name, options, _OPTIONS)
    max_iter = option(name, "max_iter", max_iter, int, low=1)
    lm_damping = option(name, "lm_damping", lm_damping, float, low=0.0)
    problem = make_problem(joints, target, obstacles, link_radius)
    tol = tolerance(name, tol, problem, BASELINE_TOL)
    limits = as_limits(name, joint_limits, problem)
    qp_solver = _backend(qp_solver)
    configuration, task, mink_limits, tip = _setup(chain_key(problem), limits)
    task.lm_damping = lm_damping
    q, clipped = start_angles(problem, limits)
    low, high = (-np.inf, np.inf) if limits is None else np.asarray(limits).T
    configuration.update(q)
    goal = to_world(problem.target)
    task.set_target(mink.SE3.from_translation(goal))
    steps, stalled, failed = 0, False, ""
    while True:
        x, _, z = configuration.data.site_xpos[tip]
        if math.hypot(x - goal[0], z - goal[2]) <= tol or steps >= max_iter or stalled:
            break
        try:
            velocity = mink.solve_ik(
                configuration, [task], 1.0, qp_solver, limits=mink_limits, safety_break=False
            )
        except mink.NoSolutionFound as exc:  # a failed QP ends the solve with the pose so far
            failed = str(exc)
            break
        if not np.all(np.isfinite(velocity)):
            failed = f"{qp_solver} returned a non-finite step"
            break
        # Every joint is a hinge: integrating is adding (mj_integratePos), then the ranges.
        configuration.update(np.clip(configuration.q + velocity, low, high))
        steps += 1
        stalled = float(np.abs(velocity).max()) < STALL_ANGLE
    info: dict[str, Any] = {"stalled": stalled, "qp_solver": qp_solver, "start_clipped": clipped}
    if failed:
        info["qp_failed"] = failed
    angles = np.array(configuration.q, dtype=float)
    return verdict(problem, angles, limits, solver=name, iterations=steps, tol=tol, info=info)
