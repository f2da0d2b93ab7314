"""The Jacobian family of IK baselines: transpose, pseudo-inverse, damped least squares.

After Buss (2004, "Introduction to inverse kinematics with Jacobian transpose, pseudoinverse
and damped least squares methods"). The unknowns are the relative joint angles; each step
runs forward kinematics, builds the 2 x n Jacobian of the tip (column j is
``z x (tip - joint_j)``), clamps the tip's error vector to ``max_step`` (Buss's target
clamping, which keeps the linearisation valid far from the target), computes the joint
change with the method's inverse, and scales it down so that no joint turns more than
``max_angle`` in one step (Buss's joint-change clamp; his defaults, 30 / 5 / 45 degrees).

All 2 x 2 algebra (J J^T, its damped inverse, its eigen-decomposition for the pseudo-inverse)
is done in closed form on Python floats: for a planar tip task numpy's calls cost more than
the arithmetic (:mod:`bezier_ik.jacobian_steps`). With ``joint_limits`` every step is
clamped: a joint whose change would leave its limits stops at the limit and drops out of the
Jacobian while the other joints re-solve the rest (the clamping loop), so every pose the steps
visit is within the limits. Obstacles are not avoided, only measured.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import numpy.typing as npt

from .chain import stretched_pose
from .jacobian_steps import DLS, PINV, TRANSPOSE, Method, run
from .problem import (
    BASELINE_TOL,
    LIMIT_OPTIONS,
    Problem,
    finish,
    limit_options,
    make_problem,
    option,
    tolerance,
    unknown_options,
)
from .result import IKResult

__all__ = ["jacobian_dls", "jacobian_pinv", "jacobian_transpose"]


def _prepare(
    solver: str,
    joints: npt.ArrayLike,
    target: npt.ArrayLike,
    *,
    obstacles: Iterable[object] | None,
    link_radius: float,
    options: dict[str, Any],
    extra: tuple[str, ...],
    tol: Any,
    max_iter: Any,
    max_step: Any,
    max_angle: Any,
) -> tuple[Problem, float, int, float, float, IKResult | None]:
    valid = ("max_angle", "max_iter", "max_step", "tol", *LIMIT_OPTIONS, *extra)
    unknown_options(solver, options, valid)
    max_iter = option(solver, "max_iter", max_iter, int, low=1)
    max_step = option(solver, "max_step", max_step, float, low=0.0, low_open=True)
    max_angle = option(solver, "max_angle", max_angle, float, low=0.0, high=math.pi, low_open=True)
    problem = make_problem(joints, target, obstacles, link_radius, **limit_options(options))
    tol = tolerance(solver, tol, problem, BASELINE_TOL)
    early = None
    if problem.distance >= problem.total:
        # Full stretch is the exact answer on the boundary, where the Jacobian is singular and
        # every method here crawls, and the closest pose beyond it.
        direction = (problem.target - problem.base) / problem.distance
        pose = stretched_pose(problem.base, problem.lengths, direction)
        early = finish(
            problem,
            pose,
            solver=solver,
            iterations=0,
            tol=tol,
            unreachable=problem.beyond_reach(tol),
        )
    mean_link = problem.total / problem.n_links
    return problem, tol, max_iter, max_step * mean_link, max_angle, early


def jacobian_transpose(
    joints: npt.ArrayLike,
    target: npt.ArrayLike,
    *,
    obstacles: Iterable[object] | None = (),
    link_radius: float = 0.0,
    tol: float | None = None,
    max_iter: int = 10000,
    max_step: float = 1.0,
    max_angle: float = math.radians(30.0),
    **options: Any,
) -> IKResult:
    """Jacobian transpose: ``dtheta = alpha J^T e`` with Buss's optimal ``alpha``.

    Args:
        joints: Start pose (m, 2) [link units]; row 0 is the fixed base.
        target: Target (2,) [link units].
        obstacles: Capsules/floor; ignored by the solve but reported in ``clearance`` (a
            reached pose that collides, with them or with itself, is ``BLOCKED``).
        link_radius: Radius of the link capsules for the clearance [link units].
        tol: Tip-to-target tolerance [link units]; default 2e-7 times the chain's length
            (1e-6 on the paper's arm).
        max_iter: Most steps (one Jacobian update each). The transpose method converges
            linearly and badly where J J^T is ill-conditioned: on the paper's arm random
            targets take ~40-300 steps for 1e-6, targets within 3 % of full reach a median of
            ~2700, and about 1 in 10 of those needs more than 20000.
        max_step: Longest tip error vector used in one step [mean link lengths] (Buss's
            target clamping). Measured on the paper's arm, 0.2 / 0.4 / 1 / 2 need about
            130 / 75 / 42 / 26 steps (median, random targets); 1 keeps the step within the
            range where the linearisation holds.
        max_angle: Largest joint change in one step [rad]; Buss's 30 degrees.
        **options: ``joint_limits`` (``[(low, high), ...]`` per link on the relative angles
            [rad]: clamped steps) and ``base_angle`` (the first link's direction at angle 0
            [rad], default pi/2); unknown names raise.

    Returns:
        The result; ``UNREACHABLE`` with the arm stretched toward a target beyond reach (no
        step), or with the best pose found for a target inside the inner disc of a
        dominant-link chain. ``info["stalled"]`` says the steps stopped changing the joints
        (a singular pose, such as a straight arm asked to shorten) before ``tol`` was met.

    Raises:
        BezierIKError: Bad joints, target, obstacles, limits or options.
    """
    name = "jacobian-transpose"
    problem, tol, max_iter, step, angle, early = _prepare(
        name,
        joints,
        target,
        obstacles=obstacles,
        link_radius=link_radius,
        options=options,
        extra=(),
        tol=tol,
        max_iter=max_iter,
        max_step=max_step,
        max_angle=max_angle,
    )
    if early is not None:
        return early
    method = Method(TRANSPOSE, 0.0, step, angle)
    return run(problem, solver=name, method=method, tol=tol, max_iter=max_iter)


def jacobian_pinv(
    joints: npt.ArrayLike,
    target: npt.ArrayLike,
    *,
    obstacles: Iterable[object] | None = (),
    link_radius: float = 0.0,
    tol: float | None = None,
    max_iter: int = 1000,
    max_step: float = 1.0,
    max_angle: float = math.radians(5.0),
    cutoff: float = 0.01,
    **options: Any,
) -> IKResult:
    """Jacobian pseudo-inverse: ``dtheta = J^+ e``, small singular values cut off.

    Args:
        joints: Start pose (m, 2) [link units]; row 0 is the fixed base.
        target: Target (2,) [link units].
        obstacles: Capsules/floor; ignored by the solve but reported in ``clearance`` (a
            reached pose that collides, with them or with itself, is ``BLOCKED``).
        link_radius: Radius of the link capsules for the clearance [link units].
        tol: Tip-to-target tolerance [link units]; default 2e-7 times the chain's length
            (1e-6 on the paper's arm).
        max_iter: Most steps (one Jacobian update each). With the 5-degree joint clamp the
            paper's arm needs ~25-40 steps (median) for 1e-6; 1000 only binds when the cut-off
            leaves no useful direction.
        max_step: Longest tip error vector used in one step [mean link lengths] (Buss's
            target clamping); 1 measured as fast as 2 and ~1.5x faster than 0.4.
        max_angle: Largest joint change in one step [rad]; Buss's 5 degrees.
        cutoff: Singular values of J below ``cutoff`` times the largest are treated as zero
            (Buss's threshold, 0.01). Near full stretch this removes the only direction that
            lengthens the arm, so the solve stalls there (``info["stalled"]``).
        **options: ``joint_limits`` (``[(low, high), ...]`` per link on the relative angles
            [rad]: clamped steps) and ``base_angle`` (the first link's direction at angle 0
            [rad], default pi/2); unknown names raise.

    Returns:
        The result; ``UNREACHABLE`` with the arm stretched toward a target beyond reach (no
        step), or with the best pose found for a target inside the inner disc of a
        dominant-link chain. ``info["stalled"]`` says the steps stopped changing the joints
        before ``tol`` was met.

    Raises:
        BezierIKError: Bad joints, target, obstacles, limits or options.
    """
    name = "jacobian-pinv"
    problem, tol, max_iter, step, angle, early = _prepare(
        name,
        joints,
        target,
        obstacles=obstacles,
        link_radius=link_radius,
        options=options,
        extra=("cutoff",),
        tol=tol,
        max_iter=max_iter,
        max_step=max_step,
        max_angle=max_angle,
    )
    cutoff = option(name, "cutoff", cutoff, float, low=0.0, high=1.0)
    if early is not None:
        return early
    method = Method(PINV, cutoff, step, angle)
    return run(problem, solver=name, method=method, tol=tol, max_iter=max_iter)


def jacobian_dls(
    joints: npt.ArrayLike,
    target: npt.ArrayLike,
    *,
    obstacles: Iterable[object] | None = (),
    link_radius: float = 0.0,
    tol: float | None = None,
    max_iter: int = 1000,
    max_step: float = 1.0,
    max_angle: float = math.radians(45.0),
    damping: float = 0.05,
    **options: Any,
) -> IKResult:
    """Damped least squares: ``dtheta = J^T (J J^T + lambda^2 I)^-1 e``.

    The damping ``lambda = damping * mean link length`` was chosen by measurement on the
    paper's arm (300 seeded targets per set, ``max_step`` 1). Every value from 0.02 to 0.6
    reached every random, near-base and near-boundary target; the median / largest step
    counts near full reach were 13 / 22 (0.02), 14 / 26 (0.05), 16 / 45 (0.1), 28 / 245
    (0.3) and 63 / 894 (0.6). Buss's 0.6-1.1 stops the jitter of one step per frame; this
    solver iterates each frame to ``tol``, and the moving-target test's largest joint jump
    per frame did not change with lambda (within 0.5 degree from 0.05 to 1.1), so the
    damping only buys speed away from singular poses. 0.05 keeps the damped 2 x 2 system
    well conditioned at a singular pose while staying within 10 % of the fastest.

    Args:
        joints: Start pose (m, 2) [link units]; row 0 is the fixed base.
        target: Target (2,) [link units].
        obstacles: Capsules/floor; ignored by the solve but reported in ``clearance`` (a
            reached pose that collides, with them or with itself, is ``BLOCKED``).
        link_radius: Radius of the link capsules for the clearance [link units].
        tol: Tip-to-target tolerance [link units]; default 2e-7 times the chain's length
            (1e-6 on the paper's arm).
        max_iter: Most steps (one Jacobian update each); with the default damping the
            paper's arm needs ~10-30 for 1e-6, so 1000 binds only on stalled solves.
        max_step: Longest tip error vector used in one step [mean link lengths] (Buss's
            target clamping); 1 measured ~1.7x faster than Buss's 0.4 and as fast as 2.
        max_angle: Largest joint change in one step [rad]; Buss's 45 degrees.
        damping: lambda in mean link lengths (> 0).
        **options: ``joint_limits`` (``[(low, high), ...]`` per link on the relative angles
            [rad]: clamped steps) and ``base_angle`` (the first link's direction at angle 0
            [rad], default pi/2); unknown names raise.

    Returns:
        The result; ``UNREACHABLE`` with the arm stretched toward a target beyond reach (no
        step), or with the best pose found for a target inside the inner disc of a
        dominant-link chain. ``info["stalled"]`` says the steps stopped changing the joints
        (a singular pose, such as a straight arm asked to shorten) before ``tol`` was met.

    Raises:
        BezierIKError: Bad joints, target, obstacles, limits or options.
    """
    name = "jacobian-dls"
    problem, tol, max_iter, step, angle, early = _prepare(
        name,
        joints,
        target,
        obstacles=obstacles,
        link_radius=link_radius,
        options=options,
        extra=("damping",),
        tol=tol,
        max_iter=max_iter,
        max_step=max_step,
        max_angle=max_angle,
    )
    damping = option(name, "damping", damping, float, low=0.0, low_open=True)
    if early is not None:
        return early
    lam = damping * problem.total / problem.n_links
    method = Method(DLS, lam * lam, step, angle)
    return run(problem, solver=name, method=method, tol=tol, max_iter=max_iter)
